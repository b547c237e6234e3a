#!/usr/bin/env bash
# Installs every Debian 12 package Relume needs to build, test and run. Idempotent: it asks
# apt only for what is missing, so a second run does nothing and needs no network.
# Usage: scripts/install-deps.sh [--with-blender]   (Blender only regenerates test fixtures)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config clang-format
  clang libclang-rt-14-dev llvm
  libglfw3-dev libglm-dev libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libgles-dev
  libimgui-dev libstb-dev
  libopencv-dev libopenexr-dev libimath-dev libjpeg-dev
  libopenmesh-dev libeigen3-dev libceres-dev libembree-dev libtbb-dev libtinyobjloader-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth xdotool x11-utils imagemagick pfstools
)
# The fixtures' Blender scripts import numpy, which Debian's blender does not bring.
if [[ "${1:-}" == "--with-blender" ]]; then packages+=(blender python3-numpy); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
