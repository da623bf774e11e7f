find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(fchps_tests
  support.cpp
  library_instances.cpp
  framework/dual_test.cpp
  framework/serial_vector_ops_test.cpp
  framework/kept_pivot_lu_test.cpp
  framework/model_test.cpp
  framework/structure_test.cpp
  framework/jacobian_test.cpp
  framework/robertson_test.cpp
  framework/heat2d_test.cpp
  framework/events_test.cpp
  framework/initialization_test.cpp
  framework/output_warnings_test.cpp
  components/electrical/basic_test.cpp
  components/electrical/cycler_test.cpp
  components/control/blocks_test.cpp
  components/rotational/rotational_test.cpp
  systems/circuits_test.cpp
  systems/supercap_bus_test.cpp
  components/control/ekf_test.cpp
  components/control/ekf_block_test.cpp
  components/control/lqr_block_test.cpp
  components/control/care_test.cpp
  components/hybrid/power_split_test.cpp
  components/battery/p2d_cell_test.cpp
  components/battery/pack_test.cpp
  components/battery/spm_test.cpp
  components/battery/validation_test.cpp
  components/battery/observables_test.cpp
  components/battery/thevenin_cell_test.cpp
  components/battery/radial_grid_test.cpp
  components/battery/accuracy_test.cpp
  components/battery/spme_test.cpp
  components/gas/gas_test.cpp
  components/fuelcell/fuel_cell_test.cpp
  components/fuelcell/linearization_test.cpp
  systems/cli_test.cpp
  systems/fchps_test.cpp
  systems/tune_test.cpp
  systems/sweep_test.cpp
  systems/topologies_test.cpp
  app/input_file_test.cpp
  app/model_file_test.cpp
  app/reliability_test.cpp
  app/run_warnings_test.cpp
)
target_link_libraries(fchps_tests PRIVATE fchps_parallel GTest::gtest_main)  # fchps_app and the tuner
fchps_link_parallel_verbs(fchps_tests)  # fchps_main's tune verb, in process
target_include_directories(fchps_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fchps_tests PRIVATE FCHPS_CLI="$<TARGET_FILE:fchps>" FCHPS_MPIEXEC="${MPIEXEC_EXECUTABLE}"
                           FCHPS_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(fchps_tests fchps)
gtest_discover_tests(fchps_tests DISCOVERY_TIMEOUT 60)

# The allocation counter replaces the global operator new, which would fight
# the sanitizers' own allocator: a separate program, left out of sanitizer builds.
if(NOT FCHPS_SANITIZE)
  add_executable(fchps_allocation_tests framework/allocation_test.cpp support.cpp)
  target_link_libraries(fchps_allocation_tests PRIVATE fchps_app GTest::gtest_main)
  target_include_directories(fchps_allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(fchps_allocation_tests DISCOVERY_TIMEOUT 60)
endif()

# Discharge curves of the P2D cell on any mesh (scripts/p2d_reference.sh makes
# the converged reference of tests/data/ with it; docs/battery-accuracy.md).
add_executable(fchps_p2d_curves tools/p2d_curves.cpp)
target_link_libraries(fchps_p2d_curves PRIVATE fchps_systems)
target_include_directories(fchps_p2d_curves PRIVATE ${PROJECT_SOURCE_DIR})
# The installed library as another project sees it: install into a prefix
# inside the build tree, build tests/install/consumer against it and run it,
# and check the installed program's and Python package's data paths.
set(FCHPS_TEST_PYTHON "")
if(FCHPS_BUILD_PYTHON AND NOT FCHPS_SANITIZE)  # python/CMakeLists.txt says why
  set(FCHPS_TEST_PYTHON ${Python_EXECUTABLE})
endif()
add_test(NAME fchps.install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-test/prefix
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPYTHON=${FCHPS_TEST_PYTHON} -DSANITIZE=${FCHPS_SANITIZE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
set_tests_properties(fchps.install PROPERTIES TIMEOUT 900)
# Mutation fuzzing of the shipped scenario and model files, in this process
# (docs/reliability.md): a fixed seed and a bounded number of mutants, so
# that a failure replays; a long campaign takes another seed and more files.
add_executable(fchps_fuzz fuzz/fuzz_inputs.cpp)
target_link_libraries(fchps_fuzz PRIVATE fchps_app)
target_include_directories(fchps_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME Fuzz.InputFiles COMMAND fchps_fuzz --seed 19 --files 2000)
set_tests_properties(Fuzz.InputFiles PROPERTIES TIMEOUT 1200)
