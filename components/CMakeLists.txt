# Component libraries: header-only components, one folder per domain, each
# registering its types in its own library.cpp (components/library.hpp).
add_library(fchps_components
  library.cpp
  electrical/library.cpp
  rotational/library.cpp
  control/library.cpp
  control/care.cpp
  battery/radial_grid.cpp
  battery/library.cpp
  hybrid/library.cpp
  gas/library.cpp
  fuelcell/library.cpp
  reference/library.cpp
)
fchps_library(fchps_components components)
# LAPACK for the CARE: Schur form (dgees), Sylvester (dtrsyl), balancing (dgebal), dsyev, dgesvd.
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
find_library(LAPACK_LIBRARY lapack REQUIRED)
find_library(BLAS_LIBRARY blas REQUIRED)
target_link_libraries(fchps_components PUBLIC fchps_framework ${LAPACKE_LIBRARY} ${LAPACK_LIBRARY} ${BLAS_LIBRARY})
