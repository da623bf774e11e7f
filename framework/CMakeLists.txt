add_library(fchps_framework
  model.cpp
  assembly.cpp
  structure.cpp
  serial_vector_ops.cpp
  solver.cpp
  solver_klu.cpp
  kept_pivot_lu.cpp
  solver_events.cpp
  initial_newton.cpp
  recorder.cpp
  text.cpp
  units.cpp
  settings.cpp
  solver_settings.cpp
  registry.cpp
  connectivity.cpp
  interrupt.cpp
  install_paths.cpp
)
fchps_library(fchps_framework framework)
# Bundled data files: beside an installed library (<libdir>/FCHPS_LIB_TO_DATA), else in the source tree.
target_compile_definitions(fchps_framework PRIVATE FCHPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           FCHPS_LIB_TO_DATA="${FCHPS_LIB_TO_DATA}")
target_include_directories(fchps_framework SYSTEM PUBLIC ${KLU_INCLUDE_DIR})
target_link_libraries(fchps_framework PUBLIC
  SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared
  ${KLU_LIBRARY}
  Eigen3::Eigen)

# The sparse solve's loops are short and run ~5 000 times a run: where they
# happen to fall in the code, sim1's solve took 2.1 or 2.8 us from one build to
# the next (BM_Sim1LinearAlgebra); aligned, it keeps the faster.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(kept_pivot_lu.cpp PROPERTIES COMPILE_OPTIONS "-falign-loops=32")
endif()
