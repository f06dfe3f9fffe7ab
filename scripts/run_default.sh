#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install, build, render the default scene set.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
out="${1:-out/default}"
for scene in configs/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  ./build/ringsim render --scene "$scene" --out "$out/$name"
done
echo "Images and labels are in $out/<scene>/ (NNNNNN.png + NNNNNN.json per frame)."
