#!/usr/bin/env bash
# Crash test of the run driver (the run-driver issue, "what it must show" 2): a coupled run is
# killed with SIGKILL at three random moments; after each kill run.h5 must be readable with every
# row up to the last output, and --resume carries on from the last checkpoint; the final output
# must equal an uninterrupted run's bit for bit (compare_runs.py).
#   bash validation/restart/kill_and_resume.sh LBMIX_BINARY WORK_DIR [SEED]
set -euo pipefail
lbmix=${1:?lbmix binary}
work=${2:?work folder}
seed=${3:-$RANDOM}
here=$(cd "$(dirname "$0")" && pwd)
case_file=$here/crash_case.toml
py=/usr/bin/python3
rm -rf "$work" && mkdir -p "$work"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

echo "uninterrupted run ..."
t0=$(date +%s.%N)
"$lbmix" run "$case_file" --output "$work/straight" -q
t1=$(date +%s.%N)
duration=$($py -c "print($t1 - $t0)")
echo "  took ${duration} s; killing the other run at three random moments (seed $seed)"

RANDOM=$seed
started=0
for k in 1 2 3; do
  frac=$($py -c "import random; random.seed($seed + $k); print(random.uniform(0.15, 0.8))")
  if [ $started = 0 ]; then
    "$lbmix" run "$case_file" --output "$work/killed" -q & pid=$!
    started=1
    # The first kill comes after the first checkpoint: a kill before it leaves nothing to resume
    # (on a fast machine the random moment can fall in the start-up).
    for _ in $(seq 600); do
      [ -f "$work/killed/checkpoint.h5" ] && break
      kill -0 $pid 2>/dev/null || break
      sleep 0.01
    done
  else
    "$lbmix" run "$case_file" --resume "$work/killed" -q & pid=$!
  fi
  sleep "$($py -c "print($duration * $frac / 3)")"
  kill -KILL $pid 2>/dev/null || true
  wait $pid 2>/dev/null || true
  # Readable at once, every row a complete row up to the last output interval.
  $py - "$work/killed" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1] + "/run.h5", "r") as f:
    g = f["/series/global"][...]
    steps = g[:, 0]
    assert (steps == sorted(steps)).all() and (steps % 20 == 0).all(), steps
    print("  killed: run.h5 readable, %d rows of /series/global up to step %d" % (len(steps), steps[-1]))
PY
done
echo "resuming to the end ..."
"$lbmix" run "$case_file" --resume "$work/killed" -q
$py "$here/compare_runs.py" "$work/straight" "$work/killed"
