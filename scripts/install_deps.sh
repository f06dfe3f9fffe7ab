#!/usr/bin/env bash
# Installs every Debian 12 package ringsim needs to build, test and run (clang and libFuzzer:
# the fuzz harnesses, scripts/fuzz.sh).
# Run as root (or with sudo). Safe to run again.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libembree-dev libopenexr-dev libglm-dev libpng-dev \
  libopencv-dev libopencv-contrib-dev \
  libeigen3-dev libceres-dev libtinygltf-dev libapriltag-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev \
  opencv-doc \
  clang libfuzzer-14-dev libclang-rt-14-dev
