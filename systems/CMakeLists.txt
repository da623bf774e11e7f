# The code version stamped into every result (sweep rows, summary.json).
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE FCHPS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FCHPS_GIT_DESCRIBE)
  set(FCHPS_GIT_DESCRIBE "nogit")
endif()

add_library(fchps_systems scenarios.cpp fchps_system.cpp fchps_scenarios.cpp examples.cpp battery_systems.cpp
            battery_pack_systems.cpp fuelcell_systems.cpp battery_profile_systems.cpp run.cpp sweep.cpp studies.cpp
            tune.cpp)
# Default data files of scenarios (e.g. the bundled pulse profile) are found from the source tree.
target_compile_definitions(fchps_systems PRIVATE FCHPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           FCHPS_VERSION="${PROJECT_VERSION}+${FCHPS_GIT_DESCRIBE}")
target_link_libraries(fchps_systems PUBLIC fchps_components nlohmann_json::nlohmann_json Pagmo::pagmo)

add_executable(fchps main.cpp sweep_mpi.cpp)
target_link_libraries(fchps PRIVATE fchps_systems MPI::MPI_C)
# The C API only: OpenMPI's deprecated C++ bindings would need libmpi_cxx.
target_compile_definitions(fchps PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
