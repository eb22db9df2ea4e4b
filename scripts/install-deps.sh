#!/usr/bin/env bash
# Installs the Debian 12 packages clunk needs (as root), skipping apt entirely when all are present.
set -euo pipefail
pkgs=(cmake g++ make libeigen3-dev libgsl-dev doctest-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
      libbenchmark-dev libopenblas0-pthread gnuplot-nox clang-14 libclang-rt-14-dev llvm-14 libhdf5-dev python3-h5py
      python3-dev python3-pybind11 pybind11-dev python3-numpy python3-pandas python3-distributed python3-pytest
      python3-mypy chromium)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
