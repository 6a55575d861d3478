#!/usr/bin/env bash
# The test command of the README (and of CI): installs what is missing, builds, and runs the unit
# tests of every library plus the quick validation label. The long validation runs (label
# validation-full) stay out; run them with: ctest --test-dir build -L validation-full
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
# Unit tests side by side, one OpenMP thread each; the validation cases one at a time with every
# thread: OpenMP programs sharing the cores slow each other's many short parallel regions tenfold.
OMP_NUM_THREADS=1 ctest --test-dir build -L '^(lbm|ibm|particles|coupling)$' -j"$jobs" --output-on-failure
ctest --test-dir build -L '^validation-quick$' -j1 --output-on-failure
