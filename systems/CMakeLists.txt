add_library(fchps_systems scenarios.cpp examples.cpp battery_systems.cpp battery_pack_systems.cpp)
target_link_libraries(fchps_systems PUBLIC fchps_components)
add_executable(fchps main.cpp)
target_link_libraries(fchps PRIVATE fchps_systems)
