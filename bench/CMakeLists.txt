# Benchmarks report figures; they never assert timings (see README).
add_executable(fchps_bench framework_bench.cpp)
target_link_libraries(fchps_bench PRIVATE fchps_systems benchmark::benchmark)
