# The application: runs as library calls (scenario and model files, settings,
# results), sweeps, studies and the command line. Depends on systems/.
set(FCHPS_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(fchps_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${FCHPS_VERSION_CPP}
                          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${FCHPS_VERSION_CPP} COMMENT "code version (git describe)")

add_library(fchps_app files.cpp input_file.cpp model_file.cpp run.cpp sweep.cpp studies.cpp tune.cpp sweep_mpi.cpp cli.cpp
            ${FCHPS_VERSION_CPP})
add_dependencies(fchps_app fchps_version)
fchps_library(fchps_app app)
# The bundled scenario and model files and plot scripts: framework/install_paths.hpp.
target_compile_definitions(fchps_app PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)  # the C API only
# pagmo and MPI appear in no header of app/: users of the library need not find them.
target_link_libraries(fchps_app PUBLIC fchps_systems nlohmann_json::nlohmann_json
                      PRIVATE Pagmo::pagmo MPI::MPI_C tomlplusplus::tomlplusplus CLI11::CLI11)

add_executable(fchps main.cpp)
target_link_libraries(fchps PRIVATE fchps_app)
