add_library(fchps_systems scenarios.cpp fchps_system.cpp fchps_scenarios.cpp examples.cpp battery_systems.cpp battery_pack_systems.cpp fuelcell_systems.cpp battery_profile_systems.cpp)
# Default data files of scenarios (e.g. the bundled pulse profile) are found from the source tree.
target_compile_definitions(fchps_systems PRIVATE FCHPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fchps_systems PUBLIC fchps_components)
add_executable(fchps main.cpp)
target_link_libraries(fchps PRIVATE fchps_systems)
