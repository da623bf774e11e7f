# Component libraries: header-only components, one folder per domain, each
# registering its types in its own library.cpp (components/library.hpp).
add_library(fchps_components
  library.cpp
  electrical/library.cpp
  rotational/library.cpp
  control/library.cpp
  control/care.cpp
  control/lapack.cpp
  battery/radial_grid.cpp
  battery/library.cpp
  hybrid/library.cpp
  gas/library.cpp
  fuelcell/library.cpp
  reference/library.cpp
)
fchps_library(fchps_components components)
# LAPACK for the CARE: Schur form (dgees), Sylvester (dtrsyl), balancing (dgebal),
# dsyev, dgesvd. Opened on first use (control/lapack.hpp), not linked: loading
# it cost every command half of its start-up. The header gives the prototypes.
find_path(LAPACKE_INCLUDE_DIR lapacke.h PATH_SUFFIXES lapacke REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)  # checked here; the loader opens FCHPS_LAPACKE_SONAME
# Debian's run-time name; a LAPACKE elsewhere (outside the loader's path, or
# inside another library such as OpenBLAS) is named by its full path.
set(FCHPS_LAPACKE_SONAME liblapacke.so.3 CACHE STRING "the LAPACKE library the Riccati solver opens (name or path)")
target_include_directories(fchps_components PRIVATE ${LAPACKE_INCLUDE_DIR})
target_compile_definitions(fchps_components PRIVATE FCHPS_LAPACKE_LIBRARY="${FCHPS_LAPACKE_SONAME}")
target_link_libraries(fchps_components PUBLIC fchps_framework PRIVATE ${CMAKE_DL_LIBS})
