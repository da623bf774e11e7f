# Component libraries: header-only atomic components, one folder per
# domain, plus the catalog that lists them all for generic tests.
add_library(fchps_components catalog.cpp control/care.cpp battery/radial_grid.cpp)
# LAPACK for the CARE: Schur form (dgees), Sylvester (dtrsyl), balancing (dgebal), dsyev, dgesvd.
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
find_library(LAPACK_LIBRARY lapack REQUIRED)
find_library(BLAS_LIBRARY blas REQUIRED)
target_link_libraries(fchps_components PUBLIC fchps_framework ${LAPACKE_LIBRARY} ${LAPACK_LIBRARY} ${BLAS_LIBRARY})
