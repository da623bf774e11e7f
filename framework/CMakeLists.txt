add_library(fchps_framework
  model.cpp
  assembly.cpp
  structure.cpp
  serial_vector_ops.cpp
  solver.cpp
  solver_klu.cpp
  solver_events.cpp
  initial_newton.cpp
  recorder.cpp
  text.cpp
  units.cpp
  settings.cpp
  solver_settings.cpp
  registry.cpp
  connectivity.cpp
)
target_include_directories(fchps_framework PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(fchps_framework SYSTEM PUBLIC ${KLU_INCLUDE_DIR})
target_link_libraries(fchps_framework PUBLIC
  SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared
  ${KLU_LIBRARY}
  Eigen3::Eigen)

