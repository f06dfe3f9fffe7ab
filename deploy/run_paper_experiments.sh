#!/bin/bash
# Runs every paper experiment (configs/experiments/sec5_*.yaml) and publishes what people read
# (report.md, report.html, summary.json, plots/*.svg) under docs/results/<experiment>/, then
# Table 11 from their summaries (docs/results/table11.md). The full outputs (frames.csv,
# sweep.json) stay under OUT (default out/results), so a rerun resumes where it stopped; on
# finished folders it runs no frame and only rewrites the summaries, reports and plots (what a
# change to the report code needs).
#   bash deploy/run_paper_experiments.sh [OUT] [EXPERIMENT...]
# Usage on a shared machine: nice -n 10 bash deploy/run_paper_experiments.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/results}
shift || true
ringsim=${RINGSIM:-build/ringsim}
experiments=("$@")
if [ ${#experiments[@]} -eq 0 ]; then
  for f in configs/experiments/sec5_*.yaml; do experiments+=("$(basename "$f" .yaml)"); done
fi
mkdir -p "$out" docs/results
for e in "${experiments[@]}"; do
  "$ringsim" sweep --config "configs/experiments/$e.yaml" --out "$out/$e" --progress lines
  mkdir -p "docs/results/$e/plots"
  cp "$out/$e/report.md" "$out/$e/report.html" "$out/$e/summary.json" "docs/results/$e/"
  rm -f "docs/results/$e/plots/"*.svg
  cp "$out/$e/plots/"*.svg "docs/results/$e/plots/" 2>/dev/null || true
done
"$ringsim" table11 --results docs/results --out docs/results/table11.md
