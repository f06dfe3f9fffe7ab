#!/bin/bash
# One sweep over a Slurm job array: task K of N runs shard K/N, then one job merges.
#   sbatch --array=0-15 deploy/slurm_array.sh configs/experiments/sec5_2_distance.yaml out/sec5_2
#   sbatch --dependency=afterok:<array job id> --wrap \
#     "build/ringsim merge out/sec5_2/shard_* --out out/sec5_2/merged"
# A task that is preempted or killed can simply be resubmitted: the shard resumes from its
# frames.csv and never duplicates a frame. Frame i's seed does not depend on N. Resubmitting
# some tasks only, pass N (the array's size) as a third argument, as the array is smaller then:
#   sbatch --array=1 deploy/slurm_array.sh CONFIG OUT 16
# RINGSIM names the binary (default build/ringsim, relative to the submit folder).
# tests/cluster/slurm_array_test.sh runs this script on a real (one-node) Slurm.
#SBATCH --job-name=ringsim-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --requeue
set -euo pipefail
CONFIG=${1:?experiment yaml}
OUT=${2:?output folder}
N=${3:-${SLURM_ARRAY_TASK_COUNT:?run as a job array}}
K=${SLURM_ARRAY_TASK_ID:?run as a job array}
"${RINGSIM:-build/ringsim}" sweep --config "$CONFIG" --out "$OUT/shard_$K" --shard "$K/$N" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --progress lines
