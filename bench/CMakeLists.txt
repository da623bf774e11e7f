# Benchmarks report figures; they never assert timings (see README).
# flat_p2d.cpp: the hand-written P2D baseline of the abstraction-cost
# benchmark (not part of the library).
add_library(fchps_flat_p2d STATIC flat_p2d.cpp)
target_include_directories(fchps_flat_p2d PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fchps_flat_p2d PUBLIC fchps_components)  # smith_cell.hpp's scalar.hpp, the radial grid, SUNDIALS/KLU

add_executable(fchps_bench framework_bench.cpp flat_p2d_bench.cpp)
target_link_libraries(fchps_bench PRIVATE fchps_app fchps_flat_p2d benchmark::benchmark)

# The flat baseline equals the assembled cell (residual and Jacobian by name):
# a correctness check, run by ctest when the tests are built.
add_executable(fchps_flat_p2d_check flat_p2d_check.cpp)
target_link_libraries(fchps_flat_p2d_check PRIVATE fchps_app fchps_flat_p2d)
if(FCHPS_BUILD_TESTS)
  add_test(NAME flat_p2d_check COMMAND fchps_flat_p2d_check)
endif()

# The initialisation's Newton method against KINSOL on the scenarios' hard
# starts: a printed table (docs/architecture.md), no assertions.
add_executable(fchps_init_solver_bench init_solver_bench.cpp)
target_link_libraries(fchps_init_solver_bench PRIVATE fchps_app SUNDIALS::kinsol_shared)
