#!/usr/bin/env bash
# Installs the Debian 12 packages fchps builds with. Idempotent: does nothing
# when every package is already there, so CI and repeated runs stay fast.
set -euo pipefail
packages=(
  build-essential cmake
  libeigen3-dev            # small dense linear algebra (controllers, tests)
  libsundials-dev          # IDA 6.4.1 (+ KLU linear solver module)
  libsuitesparse-dev       # KLU, AMD, COLAMD
  liblapacke-dev           # LAPACK Schur form and Sylvester solver for the Riccati equation
  libgtest-dev             # unit tests
  libbenchmark-dev         # bench/
  libtomlplusplus-dev      # toml++ 3.3: scenario and model files (systems/scenarios, systems/models)
  libcli11-dev             # CLI11 2.1: the command line
  python3-matplotlib       # the figures of the main job (scripts/plot_fchps.py, Debian python)
  nlohmann-json3-dev       # JSON 3.11: sweep manifests and result rows
  libpagmo-dev             # pagmo 2.18: the genetic algorithm (sga) and CMA-ES of `fchps tune`
  libopenmpi-dev openmpi-bin  # `mpirun fchps sweep mpi` (SUNDIALS pulls OpenMPI in already)
  # The Python package (python/): pybind11 2.10 binds the app layer, the
  # headers of Debian's python3.11 build it, numpy carries the results as
  # arrays, pytest runs its tests under ctest. Debian's /usr/bin/python3 is
  # used by absolute path: another python3 on PATH may lack numpy.
  pybind11-dev python3-dev python3-numpy python3-pytest
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
