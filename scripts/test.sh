#!/usr/bin/env bash
# All tests on a fresh Debian 12 machine: install, build with warnings as errors, ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
