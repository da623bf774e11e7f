// The LAPACK routines the Riccati solver uses, from a library opened on first
// use. Only the CARE needs LAPACK, and loading it at start-up (LAPACKE,
// LAPACK, BLAS, gfortran and their kin: six libraries) was about half of
// every command's start-up time, a 1C discharge's included.
#pragma once

#include <lapacke.h>

namespace fchps::control {

struct Lapack {
  decltype(&LAPACKE_dsyev) dsyev;
  decltype(&LAPACKE_dgesvd) dgesvd;
  decltype(&LAPACKE_dgees) dgees;
  decltype(&LAPACKE_dtrsyl) dtrsyl;
  decltype(&LAPACKE_dgebal) dgebal;
};

// Opens LAPACKE once (thread-safe); throws std::runtime_error naming the
// library and what the loader said if it or a routine is missing. Not a
// CareError on purpose: an LQ block keeps its previous gain on a CareError,
// and a missing library is no numerical failure to ride out. Private to
// libfchps_components (not installed).
// The library is FCHPS_LAPACKE_SONAME (CMake cache; liblapacke.so.3).
const Lapack& lapack();

}  // namespace fchps::control
