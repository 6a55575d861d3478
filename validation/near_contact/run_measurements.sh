#!/usr/bin/env bash
# Reruns the near-contact measurements of README.md: writes each case with make_case.py, runs it with
# `lbmix run` (one thread each, as measured; ~8 h of one core in all, most of it the four nu = 0.003
# runs), extracts the force-gap series into data/ and redraws the tables and figures.
# Usage: bash validation/near_contact/run_measurements.sh [OUT_DIR]   (from the repository root)
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-out/near_contact}
PY=/usr/bin/python3
NC=validation/near_contact
mkdir -p "$OUT/cases"
# name | geometry a viscosity speed | box and gaps
cases=(
  "wall_a6_tau1_B1        wall 6 tau=1 0.0025    --box 60 96 --start-gap 3.2 --every 19"
  "wall_a6_tau1_B2        wall 6 tau=1 0.0025    --box 96 144 --start-gap 4.5 --every 5"
  "wall_a6_tau1_B1_re0.09 wall 6 tau=1 re=0.09   --box 60 96 --start-gap 3.5 --every 10"
  "wall_a6_tau1_B0_re0.09 wall 6 tau=1 re=0.09   --box 48 72 --start-gap 3.0"
  "wall_a6_tau1_B0_re0.36 wall 6 tau=1 re=0.36   --box 48 72 --start-gap 3.0"
  "wall_a6_tau1_B0_re0.72 wall 6 tau=1 re=0.72   --box 48 72 --start-gap 3.0"
  "wall_a8_tau1_B1        wall 8 tau=1 re=0.18   --box 80 128 --start-gap 3.5"
  "wall_a8_tau1_B0_re0.72 wall 8 tau=1 re=0.72   --box 64 96 --start-gap 3.0"
  "wall_a6_tau0.6_B0      wall 6 tau=0.6 re=0.36 --box 48 72 --start-gap 3.0 --every 40"
  "wall_a6_tau0.55_B0     wall 6 tau=0.55 re=0.36 --box 48 72 --start-gap 3.0 --every 40"
  "wall_a6_nu003_B0       wall 6 0.003 re=0.36   --box 48 72 --start-gap 3.0 --every 200"
  "wall_a8_nu003_B0       wall 8 0.003 re=0.72   --box 64 96 --start-gap 3.0 --every 200"
  "pair_a6_tau1_P1        pair 6 tau=1 0.0025    --box 60 192 --start-gap 4.5 --every 5"
  "pair_a6_tau1_P2        pair 6 tau=1 re=0.18   --box 96 240 --start-gap 4.0"
  "pair_a6_tau1_P0_re0.36 pair 6 tau=1 re=0.36   --box 48 144 --start-gap 3.0"
  "pair_a6_tau1_P0_re0.72 pair 6 tau=1 re=0.72   --box 48 144 --start-gap 3.0"
  "pair_a8_tau1_P0_re0.36 pair 8 tau=1 re=0.36   --box 64 192 --start-gap 3.0"
  "pair_a8_tau1_P0_re0.72 pair 8 tau=1 re=0.72   --box 64 192 --start-gap 3.0"
  "pair_a6_tau0.6_P0      pair 6 tau=0.6 re=0.36 --box 48 144 --start-gap 3.0 --every 20"
  "pair_a6_tau0.55_P0     pair 6 tau=0.55 re=0.36 --box 48 144 --start-gap 3.0 --every 20"
  "pair_a6_nu003_P0       pair 6 0.003 re=0.36   --box 48 144 --start-gap 3.0 --every 100"
  "pair_a8_nu003_P0       pair 8 0.003 re=0.72   --box 64 192 --start-gap 3.0 --every 100"
)
for line in "${cases[@]}"; do
  read -r name geometry a nu speed rest <<<"$line"
  # shellcheck disable=SC2086
  $PY $NC/make_case.py "$geometry" "$a" "$nu" "$speed" "$OUT/cases/$name.toml" $rest --lubrication exact
  OMP_NUM_THREADS=1 nice -n 10 build/apps/lbmix run "$OUT/cases/$name.toml" --output "$OUT/$name" --overwrite \
    --threads 1 --quiet
  $PY $NC/approach.py --extract "$OUT/$name" "$NC/data/$name.csv"
done
$PY $NC/figures.py
