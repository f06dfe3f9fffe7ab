#!/usr/bin/env bash
# Configures and builds ringsim into build/ (Release, warnings as errors when WERROR=1).
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${WERROR:-0}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DRINGSIM_WERROR=$([ "$werror" = 1 ] && echo ON || echo OFF)
cmake --build build -j"$(nproc)"
