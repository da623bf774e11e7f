# The application: runs as library calls (scenario and model files, settings,
# results), sweeps, studies and the command line. Depends on systems/.
set(FCHPS_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(fchps_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${FCHPS_VERSION_CPP}
                          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${FCHPS_VERSION_CPP} COMMENT "code version (git describe)")

add_library(fchps_app files.cpp input_file.cpp model_file.cpp run.cpp sweep.cpp studies.cpp cli.cpp
            ${FCHPS_VERSION_CPP})
add_dependencies(fchps_app fchps_version)
fchps_library(fchps_app app)
target_link_libraries(fchps_app PUBLIC fchps_systems nlohmann_json::nlohmann_json
                      PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11 ${CMAKE_DL_LIBS})

# The verbs that need pagmo2 and MPI (tune, sweep mpi): the command line loads
# this library only when one of them runs (app/parallel_verbs.hpp), so that
# every other verb starts without pagmo2's and OpenMPI's start-up cost.
add_library(fchps_parallel tune.cpp sweep_mpi.cpp parallel_verbs.cpp)
fchps_library(fchps_parallel parallel)
target_compile_definitions(fchps_parallel PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)  # the C API only
# pagmo and MPI appear in no header of app/: users of the library need not find them.
target_link_libraries(fchps_parallel PUBLIC fchps_app PRIVATE Pagmo::pagmo MPI::MPI_C)
# The file the command line opens, beside libfchps_app in the build and the installed tree
# (a static build links the verbs into the program and never opens it).
if(BUILD_SHARED_LIBS)
  target_compile_definitions(fchps_app PRIVATE FCHPS_PARALLEL_LIBRARY="$<TARGET_SONAME_FILE_NAME:fchps_parallel>")
else()
  target_compile_definitions(fchps_app PRIVATE FCHPS_PARALLEL_LIBRARY="$<TARGET_FILE_NAME:fchps_parallel>")
endif()

# A program whose command line runs the parallel verbs: in a static build a
# library cannot be loaded, so the verbs are linked in (their entry points
# kept although nothing calls them by name) and exported, where
# app/cli.cpp finds them before it tries to open the library.
function(fchps_link_parallel_verbs target)
  if(BUILD_SHARED_LIBS)
    add_dependencies(${target} fchps_parallel)  # built with the program that loads it
  else()
    target_link_libraries(${target} PRIVATE fchps_parallel)
    target_link_options(${target} PRIVATE "LINKER:--undefined=fchps_parallel_tune"
                        "LINKER:--undefined=fchps_parallel_sweep_mpi")
    set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  endif()
endfunction()

add_executable(fchps main.cpp)
target_link_libraries(fchps PRIVATE fchps_app)
fchps_link_parallel_verbs(fchps)
