#!/usr/bin/env bash
# The main job of the README on its built-in default case: installs what is missing, builds, and
# runs the default case. Output goes to ./out/default (figures in out/default/*.json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out/default
./build/apps/lbmix bench lbm --size 128 --steps 100 --precision both --thread-scan \
  --json out/default/bench_lbm.json
# The coupled method on the default validation case: ten Cate E4 at d = 8 cells (about a minute).
./build/apps/lbmix settle --case E4 --diameter-cells 8 --json out/default/settle_E4.json
/usr/bin/python3 validation/plot_settle.py out/default/settle_E4.png out/default/settle_E4.json || true
