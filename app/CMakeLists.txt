# The application: runs as library calls (scenario and model files, settings,
# results), sweeps, studies and the command line. Depends on systems/.
set(FCHPS_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(fchps_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${FCHPS_VERSION_CPP}
                          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${FCHPS_VERSION_CPP} COMMENT "code version (git describe)")

add_library(fchps_app input_file.cpp model_file.cpp run.cpp sweep.cpp studies.cpp tune.cpp sweep_mpi.cpp cli.cpp
            ${FCHPS_VERSION_CPP})
add_dependencies(fchps_app fchps_version)
# The bundled scenario and model files are found in the source tree.
target_compile_definitions(fchps_app PRIVATE FCHPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)  # the C API only
target_link_libraries(fchps_app PUBLIC fchps_systems nlohmann_json::nlohmann_json Pagmo::pagmo MPI::MPI_C
                      PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11)

add_executable(fchps main.cpp)
target_link_libraries(fchps PRIVATE fchps_app)
