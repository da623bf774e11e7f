#include "fchps/components/control/lapack.hpp"

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace fchps::control {

namespace {

template <class F>
void bind(void* library, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(library, name));
  if (!f) throw std::runtime_error(std::string("the LAPACK library " FCHPS_LAPACKE_LIBRARY " has no ") + name);
}

Lapack open_lapack() {
  void* library = dlopen(FCHPS_LAPACKE_LIBRARY, RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    const char* why = dlerror();
    throw std::runtime_error(std::string("the Riccati solver needs LAPACK (" FCHPS_LAPACKE_LIBRARY
                                         ", Debian package liblapacke): ") + (why ? why : "not found"));
  }
  Lapack l{};
  bind(library, "LAPACKE_dsyev", l.dsyev);
  bind(library, "LAPACKE_dgesvd", l.dgesvd);
  bind(library, "LAPACKE_dgees", l.dgees);
  bind(library, "LAPACKE_dtrsyl", l.dtrsyl);
  bind(library, "LAPACKE_dgebal", l.dgebal);
  return l;  // the library stays open for the life of the process
}

}  // namespace

const Lapack& lapack() {
  static const Lapack functions = open_lapack();
  return functions;
}

}  // namespace fchps::control
