# A project of its own that uses an installed fchps: find_package, the
# namespaced targets and the prefixed headers (tests/install/install_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(fchps_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(fchps 0.2 REQUIRED CONFIG)
add_executable(rc_discharge rc_discharge.cpp)
target_link_libraries(rc_discharge PRIVATE fchps::app)
