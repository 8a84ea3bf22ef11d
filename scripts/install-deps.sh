#!/usr/bin/env bash
# Installs every Debian 12 package proca builds, tests or runs with.
# Idempotent and non-interactive: when everything is present it does nothing.
#   install-deps.sh [--sanitizers]   also Clang, its sanitizer and libFuzzer
#                                    runtimes (scripts/sanitize.sh, fuzz.sh)
set -euo pipefail

PACKAGES=(
  # toolchain
  cmake g++ make pkg-config git
  # core libraries
  libeigen3-dev libceres-dev libopengv-dev libopencv-dev libgeographiclib-dev
  libpcl-dev libtorch-dev libfaiss-dev libsqlite3-dev
  # command line, logging, configuration
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # external programs driven as subprocesses
  colmap
  # the 3D view: three.js copied beside the page, Chromium to test it in,
  # Python for the test's screenshot check
  libjs-three chromium python3
  # hloc's HDF5 global descriptors (proca pairs), and h5py with numpy to
  # read them back in a test
  libhdf5-dev python3-h5py python3-numpy
  # the Python module (import proca) and its tests
  pybind11-dev python3-dev python3-pytest
  # a one-machine Slurm cluster for scripts/slurm/ and its test
  slurmctld slurmd slurm-client munge
)
if [ "${1:-}" = "--sanitizers" ]; then
  # clang-14 and its runtimes (ASan, UBSan, libFuzzer), LLVM's OpenMP for
  # Clang's -fopenmp, llvm-symbolizer for readable reports.
  PACKAGES+=(clang-14 libclang-rt-14-dev libomp-14-dev llvm-14)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "install-deps: missing packages (${missing[*]}) and not root; re-run as root" >&2
    exit 1
  fi
else
  SUDO=
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps: done"
