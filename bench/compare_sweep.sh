#!/usr/bin/env bash
# CPU time of the 12-frame physical sweep (bench/configs/physical_sweep_12.yaml) under two
# ringsim binaries, side by side in one run, alternating A B A B (the sweep-speed target:
# at most a third of main's CPU). Prints user+sys CPU seconds per run and the ratio of the sums.
#   bash bench/compare_sweep.sh /tmp/ringsim_main build/ringsim [ROUNDS]
set -euo pipefail
a="$1"; b="$2"; rounds="${3:-2}"
config="$(cd "$(dirname "$0")" && pwd)/configs/physical_sweep_12.yaml"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sum_a=0; sum_b=0
for r in $(seq 1 "$rounds"); do
  for which in a b; do
    bin="$a"; [ "$which" = b ] && bin="$b"
    out="$work/$which$r"
    /usr/bin/time -f "%U %S %e" -o "$work/time" "$bin" sweep --config "$config" --out "$out" --progress none > /dev/null 2>&1
    read -r user sys wall < "$work/time"
    cpu=$(echo "$user + $sys" | bc)
    echo "round $r $which: $cpu s CPU ($user user + $sys sys), $wall s wall  [$bin]"
    if [ "$which" = a ]; then sum_a=$(echo "$sum_a + $cpu" | bc); else sum_b=$(echo "$sum_b + $cpu" | bc); fi
  done
done
echo "CPU a / b: $(echo "scale=2; $sum_a / $sum_b" | bc)  (a $sum_a s, b $sum_b s over $rounds rounds)"
