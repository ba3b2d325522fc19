#!/usr/bin/env bash
# Installs dibble's build and run dependencies from Debian 12 packages. Idempotent: packages
# already present are left alone, so both README commands can call it every time.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev          # small fixed-size vector algebra
  libhdf5-dev            # results files (HDF5 + XDMF for ParaView)
  libassimp-dev          # CAD mesh import (STL, OBJ, PLY, glTF)
  libbullet-dev libbullet-extras-dev  # multibody mechanism (float64 build)
  libtomlplusplus-dev    # scenario files
  libcli11-dev           # command line
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev       # micro benchmarks
  libomp-dev             # OpenMP runtime headers (GCC uses libgomp)
  libnlopt-cxx-dev libboost-math-dev  # calibration: optimisation, F distribution
  python3-matplotlib python3-h5py     # PNG plots from results files
  liggghts               # the peer code for side-by-side benchmarks
  clang                  # fuzzing (libFuzzer) and ThreadSanitizer with LLVM's libomp (scripts/sanitize.sh)
  munge slurmctld slurmd slurm-client  # the Slurm executor; the tests start a one-node cluster
  pybind11-dev python3-numpy python3-pytest  # the Python module (import dibble) and its tests
  python3-pandas         # tables as DataFrames in Python (optional at run time, used by the tests)
  paraview python3-paraview xvfb xauth libgl1-mesa-dri  # the ParaView check of results.xdmf (pvbatch on Xvfb, Mesa software GL)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
