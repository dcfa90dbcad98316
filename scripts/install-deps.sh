#!/usr/bin/env bash
# System libraries tgq builds against (Debian 12 package names), as root.
# Without root: see docs/guide.md ("Without root"), e.g. conda-forge's cgal-cpp,
# eigen, gmp, mpfr, nlohmann_json, toml11 and catch2 packages.
set -euo pipefail
pkgs=(build-essential cmake libcgal-dev libeigen3-dev libgmp-dev libmpfr-dev libboost-dev
      nlohmann-json3-dev libtoml11-dev catch2 lrslib libcdd-dev)
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi
