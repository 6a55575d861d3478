#!/usr/bin/env bash
# The demo tank, 60 steps in one go on 1 thread, against 30 steps on 2 threads resumed to 60 on 2
# threads: run.h5 (the tank diagnostics' series and profiles included), the XDMF files and
# summary.json must be the same bits (validation/restart/compare_runs.py). The state and every
# accumulator of the tank observer go through the checkpoint; the IB forcing of the spheres is
# coloured so that the thread count cannot change a sum's order.
#   restart_threads.sh LBMIX OUT_DIR
set -euo pipefail
lbmix=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
keys=(--set run.output_interval=15 --set run.slice_interval=15 --set diagnostics.interval_revolutions=0.01
      --set "diagnostics.profile_windows=[0.0, 0.02, 0.02, 0.05]" --set "diagnostics.average_window=[0.0, 0.05]"
      --set "diagnostics.slip_times=[0.02]")
"$lbmix" tank demo -q --threads 1 --output "$out/one" --set run.steps=60 "${keys[@]}"
"$lbmix" tank demo -q --threads 2 --output "$out/resumed" --set run.steps=30 "${keys[@]}"
"$lbmix" tank demo -q --threads 2 --resume "$out/resumed" --set run.steps=60 "${keys[@]}"
/usr/bin/python3 "$here/../restart/compare_runs.py" "$out/one" "$out/resumed"
echo "tank restart and threads: the same bits"
