# Component libraries: header-only atomic components, one folder per
# domain, plus the catalog that lists them all for generic tests.
add_library(fchps_components catalog.cpp)
target_link_libraries(fchps_components PUBLIC fchps_framework)
