#!/usr/bin/env bash
# All tests on a fresh Debian 12 machine: install, build with warnings as errors, ctest (the
# fuzz label there replays the seed corpora), then the libFuzzer harnesses (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
# The bounded fuzz runs first (a clang build of the libraries and harnesses in build-fuzz/),
# then the whole suite, whose summary closes the output.
bash scripts/fuzz.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
