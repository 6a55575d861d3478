#!/bin/bash
# CTest output_units_quick: every float dataset of run.h5 carries a `units` attribute, for an
# `lbmix run` output (tiny_case.toml, with [units]: si_units and to_si too) and a 20-step
# `lbmix tank demo`. Skipped (exit 77) when Python's h5py is missing (apt-get install python3-h5py).
# usage: run_units_check.sh LBMIX PYTHON OUTDIR
set -u
lbmix=$1
python=$2
out=$3
here=$(cd "$(dirname "$0")" && pwd)
if ! "$python" -c 'import h5py' 2> /dev/null; then
  echo "SKIP: $python has no h5py (apt-get install python3-h5py)"
  exit 77
fi
rm -rf "$out"
mkdir -p "$out"
"$lbmix" run "$here/tiny_case.toml" --output "$out/run" --threads 1 > "$out/run.log" 2>&1 || {
  cat "$out/run.log"
  echo "FAIL: lbmix run"
  exit 1
}
"$lbmix" tank demo --set run.steps=20 --output "$out/tank" --threads 1 > "$out/tank.log" 2>&1 || {
  cat "$out/tank.log"
  echo "FAIL: lbmix tank demo"
  exit 1
}
"$python" "$here/check_units.py" --list "$out/run/run.h5" "$out/tank/run.h5"
status=$?
# The check itself must fail on a float dataset without units.
"$python" -c "
import h5py, sys
with h5py.File(sys.argv[1], 'w') as f:
    f['/series/x'] = [1.0, 2.0]
" "$out/no_units.h5"
if "$python" "$here/check_units.py" "$out/no_units.h5" > "$out/no_units.log" 2>&1; then
  echo "FAIL: check_units.py passed a file without units"
  exit 1
fi
exit $status
