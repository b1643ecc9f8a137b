#!/usr/bin/env bash
# Installs every build, test and plot dependency of sbmpc from Debian 12 packages.
# Run as root (or with sudo). Nothing else is downloaded by the build.
set -euo pipefail
packages=(build-essential clang cmake libeigen3-dev libfcl-dev libccd-dev nlohmann-json3-dev libcli11-dev
          catch2 libbenchmark-dev python3-matplotlib
          pybind11-dev python3-dev python3-numpy python3-pytest
          libjs-three chromium python3-pil
          libnlopt-cxx-dev libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev)
# pybind11, the Python headers, numpy and pytest: the Python package (src/python) and its tests.
# libjs-three: three.js embedded into `sbmpc view` pages; chromium (headless) and python3-pil: the
# viewer's browser test (label `browser`).
# NLopt, OMPL and the boost libraries OMPL's CMake config links: the section 4.1 baselines in benchmarks/
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
