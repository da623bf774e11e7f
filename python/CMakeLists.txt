# The Python package `fchps`: a pybind11 module (_fchps) over the app layer
# and a small pure-Python part (exceptions re-exported, model composition,
# the type stub). Built into <build>/python/fchps (PYTHONPATH=<build>/python)
# and installed into the prefix's site-packages.
#
# Debian's interpreter by absolute path: another python3 on PATH (a separate
# build) may lack numpy, and the module must match the interpreter that runs it.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(FCHPS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/fchps)
pybind11_add_module(fchps_python MODULE NO_EXTRAS module.cpp)
target_link_libraries(fchps_python PRIVATE fchps_parallel)  # fchps_app and the tuner
set_target_properties(fchps_python PROPERTIES OUTPUT_NAME _fchps LIBRARY_OUTPUT_DIRECTORY ${FCHPS_PYTHON_DIR}
                                              CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(fchps_python PRIVATE FCHPS_VERSION="${PROJECT_VERSION}")

# The pure-Python files beside the module (copied again whenever they change).
set(FCHPS_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f IN LISTS FCHPS_PYTHON_FILES)
  configure_file(fchps/${f} ${FCHPS_PYTHON_DIR}/${f} COPYONLY)
endforeach()

# site-packages under the prefix (lib/python3.11/site-packages).
execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '.', 'base': '.'}))"
                OUTPUT_VARIABLE FCHPS_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(NORMAL_PATH FCHPS_PYTHON_SITE)
set(FCHPS_PYTHON_INSTALL_DIR ${FCHPS_PYTHON_SITE} CACHE STRING "Where the package goes, relative to the prefix")
file(RELATIVE_PATH FCHPS_PYTHON_TO_LIB "${CMAKE_INSTALL_PREFIX}/${FCHPS_PYTHON_INSTALL_DIR}/fchps"
     "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(fchps_python PROPERTIES INSTALL_RPATH "$ORIGIN/${FCHPS_PYTHON_TO_LIB}")
install(TARGETS fchps_python LIBRARY DESTINATION ${FCHPS_PYTHON_INSTALL_DIR}/fchps)
foreach(f IN LISTS FCHPS_PYTHON_FILES)
  install(FILES fchps/${f} DESTINATION ${FCHPS_PYTHON_INSTALL_DIR}/fchps)
endforeach()

# The pytest tests, one ctest per file (they run in parallel under ctest -j).
# Not in sanitizer builds: the interpreter would have to load the sanitizer
# runtime first, and the C++ suite covers the same code there.
if(FCHPS_BUILD_TESTS AND NOT FCHPS_SANITIZE)
  file(GLOB FCHPS_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test IN LISTS FCHPS_PYTHON_TESTS)
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(python.${name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FCHPS_CLI=$<TARGET_FILE:fchps>;FCHPS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      TIMEOUT 600)
  endforeach()
endif()
