#!/usr/bin/env bash
# Installs the Debian packages spatialchain needs, only when some are missing.
# Safe to run repeatedly; needs root (or sudo) only when something must be installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  liburdfdom-dev
  libyaml-cpp-dev
  nlohmann-json3-dev
  libcli11-dev
  libfmt-dev
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  liborocos-kdl-dev
  libceres-dev
  coinor-libipopt-dev
  libnlopt-cxx-dev
  libsdp-dev
  libdsdp-dev
  libcgal-dev
  libfcl-dev
  libompl-dev
  libembree-dev
  libnanoflann-dev
  libtbb-dev
  libjs-three
  libjs-chart.js
  chromium
  libdynamicedt3d-dev
  python3-dev
  pybind11-dev
  python3-pybind11
  python3-numpy
  python3-pytest
  python3-matplotlib
  clang
  libclang-rt-14-dev
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
