#!/usr/bin/env bash
# The main job of the README on its built-in default case: installs what is missing, builds, and
# runs the demo stirred tank (`lbmix tank demo`: Derksen 2012's tank reduced to run end to end in
# under 15 minutes on 2 cores), then draws its figures. Output: out/tank_demo (run.h5, XDMF for
# ParaView, summary.json, figures/*.png). Rerunning replaces the earlier results (kept in
# out/tank_demo/previous_run/ until the new run completes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out
overwrite=()
# Any earlier content (a finished or an interrupted run) is replaced, so that the command is idempotent.
if [ -d out/tank_demo ] && [ -n "$(ls -A out/tank_demo)" ]; then overwrite=(--overwrite); fi
./build/apps/lbmix tank demo --output out/tank_demo "${overwrite[@]}" --json out/tank_demo.json
/usr/bin/python3 validation/tank/plot_tank.py out/tank_demo out/tank_demo/figures --paper-levels
