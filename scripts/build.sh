#!/usr/bin/env bash
# Configures and builds ringsim into build/ (Release). Warnings are errors unless WERROR=0:
# scripts/run_default.sh and scripts/test.sh both come here with the same flags, so running
# one after the other rebuilds nothing (a changed flag changes every compile command).
#
# CMake's configure runs only when it must: no build/ yet, or a flag that differs from the
# cached one. Otherwise the build alone runs, and ninja re-runs CMake by itself when a
# CMakeLists.txt (or another file CMake read) changed since.
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${WERROR:-1}"
want=$([ "$werror" = 1 ] && echo ON || echo OFF)
cached() { sed -n "s/^$1:[A-Z]*=//p" build/CMakeCache.txt 2>/dev/null; }
if [ ! -f build/build.ninja ] || [ "$(cached RINGSIM_WERROR)" != "$want" ] ||
   [ "$(cached CMAKE_BUILD_TYPE)" != Release ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRINGSIM_WERROR="$want"
fi
cmake --build build -j"$(nproc)"
