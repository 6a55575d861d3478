#!/usr/bin/env bash
# Installs the Debian 12 packages lbmix builds and runs with, if any is missing. Idempotent:
# when everything is present it changes nothing and needs no network.
set -euo pipefail
packages=(
  cmake make g++                       # toolchain (C++20, OpenMP through libgomp)
  libeigen3-dev libhdf5-dev libfmt-dev # Eigen 3.4, HDF5 C API, fmt
  libtomlplusplus-dev libcli11-dev     # configuration (toml++), command line (CLI11)
  libgtest-dev                         # GoogleTest
  python3 python3-numpy python3-matplotlib python3-h5py # plots and reading run.h5
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
