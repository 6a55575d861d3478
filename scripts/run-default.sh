#!/usr/bin/env bash
# The main job of the README on its built-in default case: installs what is missing, builds, and
# runs the default case. Output goes to ./out/default (figures in out/default/*.json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out/default
./build/apps/lbmix bench lbm --size 128 --steps 100 --precision both --thread-scan \
  --json out/default/bench_lbm.json
