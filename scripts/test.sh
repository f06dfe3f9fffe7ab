#!/usr/bin/env bash
# All tests on a fresh Debian 12 machine: install, build with warnings as errors, ctest (the
# fuzz label there replays the seed corpora), then the libFuzzer harnesses (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
WERROR=1 bash scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
bash scripts/fuzz.sh
