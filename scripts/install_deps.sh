#!/usr/bin/env bash
# Installs every Debian 12 package ringsim needs to build, test and run.
# Run as root (or with sudo). Safe to run again: when every package is already installed it
# touches nothing (no `apt-get update`, which needs the network and takes a minute).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libopenexr-dev libglm-dev libpng-dev libjpeg62-turbo-dev
  libopencv-dev libopencv-contrib-dev
  libeigen3-dev libceres-dev libtinygltf-dev libapriltag-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  opencv-doc lomiri-wallpapers-16.04 python-matplotlib-data
  ccache jq
  pybind11-dev python3-dev python3-numpy python3-pytest python3-opencv
  chromium slurm-wlm munge
  clang libfuzzer-14-dev libclang-rt-14-dev
)
# opencv-doc, lomiri-wallpapers-16.04 and python-matplotlib-data install the photo set of
# tests/photos/manifest.yaml (tests/photos/README.md); ccache lets a second build folder reuse
# the first one's objects; clang and libFuzzer build the fuzz harnesses (scripts/fuzz.sh); jq
# reads the detection lines in bench/compare_detections.sh.
missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  if [ "$status" != "install ok installed" ]; then missing+=("$p"); fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages are installed; nothing to do"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
