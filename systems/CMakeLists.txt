# The code version stamped into every result (sweep rows, summary.json),
# regenerated at every build (cmake/version.cmake).
set(FCHPS_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(fchps_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${FCHPS_VERSION_CPP}
                          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${FCHPS_VERSION_CPP} COMMENT "code version (git describe)")

add_library(fchps_systems scenarios.cpp fchps_system.cpp fchps_scenarios.cpp examples.cpp battery_systems.cpp
            battery_pack_systems.cpp fuelcell_systems.cpp battery_profile_systems.cpp run.cpp sweep.cpp studies.cpp
            tune.cpp ${FCHPS_VERSION_CPP})
add_dependencies(fchps_systems fchps_version)
# Default data files of scenarios (e.g. the bundled pulse profile) are found from the source tree.
target_compile_definitions(fchps_systems PRIVATE FCHPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fchps_systems PUBLIC fchps_components nlohmann_json::nlohmann_json Pagmo::pagmo)

add_executable(fchps main.cpp sweep_mpi.cpp)
target_link_libraries(fchps PRIVATE fchps_systems MPI::MPI_C)
# The C API only: OpenMPI's deprecated C++ bindings would need libmpi_cxx.
target_compile_definitions(fchps PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
