cmake_minimum_required(VERSION 3.25)
project(fchps VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FCHPS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FCHPS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FCHPS_BUILD_BENCH "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)  # designated initializers omit fields on purpose
if(FCHPS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(SUNDIALS 6.4 REQUIRED CONFIG)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3.3 REQUIRED CONFIG)  # scenario files
find_package(nlohmann_json 3.11 REQUIRED CONFIG)  # sweep manifests and result rows
find_package(Pagmo 2.18 REQUIRED CONFIG)  # genetic algorithm / CMA-ES of `fchps tune`
find_package(MPI REQUIRED COMPONENTS C)  # `fchps sweep mpi` (OpenMPI, already pulled in by SUNDIALS)
find_package(CLI11 2.1 REQUIRED CONFIG)  # the command line
# Debian installs klu.h under suitesparse/; sunlinsol_klu.h includes <klu.h>.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)

add_subdirectory(framework)
add_subdirectory(components)
add_subdirectory(systems)
add_subdirectory(app)

if(FCHPS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FCHPS_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
