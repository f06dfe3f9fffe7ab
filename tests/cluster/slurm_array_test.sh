#!/usr/bin/env bash
# ctest `slurm_array` (label cluster): deploy/slurm_array.sh on a real, one-node Slurm that
# this script starts and stops itself (munged, slurmctld, slurmd on localhost, in WORK).
#
#  1. a 4-task array sweeps a small experiment; the merged shards' summary must equal a
#     single-process run's, timings aside, and frames.csv must hold the same rows;
#  2. a second array: task 1 is cancelled mid-way (after its first frame), resubmitted alone,
#     and then every frame must be there exactly once and the summary must again be equal.
# Needs root (slurmd runs jobs as the submitting user) and Debian's slurm-wlm and munge.
# Every wait is bounded; the daemons are stopped on any exit.
#
# usage: slurm_array_test.sh RINGSIM_BINARY SOURCE_DIR WORK_DIR PYTHON
set -euo pipefail
[ "$(id -u)" -eq 0 ] || { echo "slurm_array_test: needs root (slurmd, munged)" >&2; exit 1; }
ringsim=$1 source_dir=$2 work=$3 python=$4
rm -rf "$work"
mkdir -p "$work"/{munge,state,spool,log}
chmod 700 "$work/munge"
cd "$work"

pids=()
cleanup() {
  set +e
  if [ -f slurm.conf ]; then SLURM_CONF=$work/slurm.conf timeout 10 scontrol shutdown >/dev/null 2>&1; fi
  sleep 1
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  [ -f munge/pid ] && kill "$(cat munge/pid)" 2>/dev/null
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
}
trap cleanup EXIT
fail() { echo "slurm_array_test: FAIL: $*" >&2; tail -n 20 log/*.log >&2 || true; exit 1; }
# Polls `$1` (a command) every 0.2 s until it succeeds or $2 seconds pass.
wait_for() {
  local deadline=$((SECONDS + $2))
  until eval "$1"; do
    [ $SECONDS -lt $deadline ] || return 1
    sleep 0.2
  done
}

# munge: a private daemon, socket and key (the package's key, or a fresh one).
if [ -r /etc/munge/munge.key ]; then cp /etc/munge/munge.key munge/key; else dd if=/dev/urandom of=munge/key bs=1024 count=1 2>/dev/null; fi
chmod 600 munge/key
munged --force --socket="$work/munge/sock" --key-file="$work/munge/key" --log-file="$work/log/munged.log" \
  --pid-file="$work/munge/pid" --seed-file="$work/munge/seed"
wait_for "[ -S munge/sock ]" 10 || fail "munged did not start"

# Ports from the process id, so that two runs (or another Slurm) do not collide.
port=$((20000 + ($$ % 10000) * 2))
node=$(hostname -s)
cat > slurm.conf <<EOF
ClusterName=ringsimtest
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge/sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
KillWait=5
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -f "$SLURM_CONF" >log/slurmctld.out 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >log/slurmd.out 2>&1 &
pids+=($!)
wait_for "sinfo -h -o %T 2>/dev/null | grep -q idle" 60 || fail "the node did not come up"

# A small experiment: 4 distances x 10 frames of one ring, 40 frames, 10 per shard (36 spp, so
# that a shard runs for seconds and can be cancelled between its first and last frame).
cat > scene.yaml <<'EOF'
camera: {width: 480, height: 360, fx: 900, fy: 900, cx: 239.5, cy: 179.5, distortion: [0, 0, 0, 0, 0]}
render: {samples_per_pixel: 36}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 1]}}
background: {reflectance: 0.5}
seed: 1
EOF
cat > experiment.yaml <<'EOF'
name: cluster
description: the Slurm test's small sweep
scene: scene.yaml
markers: [{family: ring, size_mm: 90}]
detectors: [ring]
sweep: {distance_m: [0.8, 1.0, 1.2, 1.4]}
frames_per_point: 10
seed: 3
EOF
frames=40

export RINGSIM=$ringsim
submit() {  # submit ARRAY OUT [N] -> job id
  sbatch --parsable --array="$1" --cpus-per-task=1 --time=20 -o "$work/log/%x_%A_%a.out" \
    -D "$work" "$source_dir/deploy/slurm_array.sh" "$work/experiment.yaml" "$2" ${3:+"$3"}
}
job_done() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
rows_of() { if [ -f "$1" ]; then tail -n +2 "$1" | grep -c . || true; else echo 0; fi; }

# Summaries equal except timings; frames.csv rows equal except the time column.
compare() {
  "$python" - "$1" "$2" <<'EOF'
import csv, json, sys
def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if "time" not in k and k not in ("config",)}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j
a, b = (json.load(open(d + "/summary.json")) for d in sys.argv[1:3])
if strip(a) != strip(b):
    sys.exit("summaries differ: " + sys.argv[1] + " vs " + sys.argv[2])
def rows(d):
    with open(d + "/frames.csv") as f:
        r = list(csv.DictReader(f))
    keys = [(x["frame"], x["detector"], x["marker"]) for x in r]
    if len(keys) != len(set(keys)):
        sys.exit(d + "/frames.csv: a row is doubled")
    return sorted(tuple(v for k, v in x.items() if k != "time_ms") for x in r)
if rows(sys.argv[1]) != rows(sys.argv[2]):
    sys.exit("frames.csv rows differ")
EOF
}

# Reference: one process.
"$ringsim" sweep --config experiment.yaml --out single --progress none >/dev/null 2>log/single.err

# 1. The whole array, then merge.
job=$(submit 0-3 "$work/run1")
wait_for "job_done $job" 300 || fail "array $job did not finish in 300 s"
for k in 0 1 2 3; do
  [ "$(rows_of run1/shard_$k/frames.csv)" -eq $((frames / 4)) ] || fail "run1 shard $k has $(rows_of run1/shard_$k/frames.csv) rows"
done
"$ringsim" merge run1/shard_0 run1/shard_1 run1/shard_2 run1/shard_3 --out run1/merged >/dev/null
compare single run1/merged || fail "merged array run differs from the single run"
echo "slurm_array_test: 4-task array merged equals the single run"

# 2. Cancel task 1 after its first frame, resubmit it alone, merge. Should task 1 finish
# before the cancel lands (a very fast machine), the round is repeated in a fresh folder.
for attempt in 1 2 3; do
  run=run2_$attempt
  job=$(submit 0-3 "$work/$run")
  wait_for "[ \"\$(rows_of $run/shard_1/frames.csv)\" -ge 1 ]" 300 || fail "task 1 wrote no frame in 300 s"
  scancel "${job}_1"
  wait_for "job_done ${job}" 300 || fail "array $job did not end after the cancel"
  done_before=$(rows_of $run/shard_1/frames.csv)
  [ "$done_before" -lt $((frames / 4)) ] && break
  echo "slurm_array_test: task 1 finished before the cancel (attempt $attempt)"
done
[ "$done_before" -lt $((frames / 4)) ] || fail "task 1 always finished before it was cancelled"
rejob=$(submit 1 "$work/$run" 4)
wait_for "job_done $rejob" 300 || fail "resubmitted task $rejob did not finish"
[ "$(rows_of $run/shard_1/frames.csv)" -eq $((frames / 4)) ] || fail "shard 1 has $(rows_of $run/shard_1/frames.csv) rows after the resubmission"
"$ringsim" merge $run/shard_0 $run/shard_1 $run/shard_2 $run/shard_3 --out $run/merged >/dev/null
compare single $run/merged || fail "merged run after cancel + resubmit differs from the single run"
"$python" - $run/shard_1/frames.csv <<'EOF' || fail "shard 1 doubled a frame"
import csv, sys
keys = [(r["frame"], r["detector"], r["marker"]) for r in csv.DictReader(open(sys.argv[1]))]
sys.exit(0 if len(keys) == len(set(keys)) else 1)
EOF
echo "slurm_array_test: task 1 cancelled after $done_before of $((frames / 4)) frames, resubmitted; nothing lost or doubled"
