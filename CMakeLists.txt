cmake_minimum_required(VERSION 3.25)
project(fchps VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FCHPS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FCHPS_WERROR "Treat compiler warnings as errors (scripts/test.sh and CI turn it on)" OFF)
option(FCHPS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FCHPS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FCHPS_BUILD_PYTHON "Build the Python package (pybind11, Debian's /usr/bin/python3)" ON)
# Shared libraries: the program, the Python module and other projects use one
# copy, and an installed library finds its data files relative to itself
# (framework/install_paths.hpp).
option(BUILD_SHARED_LIBS "Build the fchps libraries as shared libraries" ON)

if(FCHPS_BUILD_TESTS)
  enable_testing()  # before any folder that adds tests (python/ does)
endif()

include(GNUInstallDirs)
# The installed program and libraries find their libraries relative to themselves.
file(RELATIVE_PATH FCHPS_BIN_TO_LIB "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}" "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${FCHPS_BIN_TO_LIB}")
# From the library folder to the data folder (<prefix>/share/fchps).
file(RELATIVE_PATH FCHPS_LIB_TO_DATA "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}" "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/fchps")

add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)  # designated initializers omit fields on purpose
if(FCHPS_WERROR)
  add_compile_options(-Werror)
endif()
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

# One header prefix: sources and users include <fchps/framework/model.hpp>.
# In the build tree that is a folder of links to the source folders; the
# source root stays on the build include path too, so that code written
# before the prefix still builds (scripts/prefix-includes.sh rewrites it).
set(FCHPS_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${FCHPS_INCLUDE_DIR}/fchps)
set(FCHPS_PARTS framework components systems app)
foreach(part IN LISTS FCHPS_PARTS)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${part} ${FCHPS_INCLUDE_DIR}/fchps/${part} SYMBOLIC)
endforeach()
# Sets a library's include path and its exported name (fchps::<name>).
function(fchps_library target name)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${FCHPS_INCLUDE_DIR}>
                                              $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # All in one folder of the build tree: a program's run path has one entry
  # to search for each library it loads, not one per part.
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                                             LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  add_library(fchps::${name} ALIAS ${target})
endfunction()

add_subdirectory(framework)
add_subdirectory(components)
add_subdirectory(systems)
add_subdirectory(app)
if(FCHPS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(FCHPS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FCHPS_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
