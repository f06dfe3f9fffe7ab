#!/usr/bin/env bash
# Configures and builds ringsim into build/ (Release). Warnings are errors unless WERROR=0:
# scripts/run_default.sh and scripts/test.sh both come here with the same flags, so running
# one after the other rebuilds nothing (a changed flag changes every compile command).
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${WERROR:-1}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DRINGSIM_WERROR=$([ "$werror" = 1 ] && echo ON || echo OFF)
cmake --build build -j"$(nproc)"
