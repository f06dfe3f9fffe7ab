#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install, build, render the default scene set,
# then run the quickstart experiment (all four markers, a small distance and angle sweep)
# and write its report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
out="${1:-out}"
for scene in configs/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  ./build/ringsim render --scene "$scene" --out "$out/scenes/$name"
done
echo "Rendered images and labels: $out/scenes/<scene>/NNNNNN.png + NNNNNN.json"
./build/ringsim sweep --config configs/experiments/quickstart.yaml --out "$out/quickstart"
echo "Quickstart report: $out/quickstart/report.md (and report.html, plots/*.svg, frames.csv, summary.json)"
