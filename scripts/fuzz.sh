#!/usr/bin/env bash
# The libFuzzer harnesses (fuzz/README.md): a clang build of the libraries and the harnesses
# only, with ASan and UBSan, in build-fuzz/; then ctest -L fuzz runs each harness for a
# bounded number of executions from its seeds in tests/fuzz/. A longer run of one harness:
#   build-fuzz/fuzz/fuzz_NAME -runs=N build-fuzz/fuzz/corpus_NAME tests/fuzz/NAME
set -euo pipefail
cd "$(dirname "$0")/.."
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Release -DRINGSIM_FUZZ=ON
cmake --build build-fuzz -j"$(nproc)"
cd build-fuzz
ctest -L fuzz --output-on-failure -j"$(nproc)" --timeout 900
