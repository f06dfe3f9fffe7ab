#!/usr/bin/env bash
# Installs every Debian 12 package ringsim needs to build, test and run.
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
  opencv-doc lomiri-wallpapers-16.04 python-matplotlib-data
# opencv-doc, lomiri-wallpapers-16.04 and python-matplotlib-data install the photo set of
# tests/photos/manifest.yaml (tests/photos/README.md).
