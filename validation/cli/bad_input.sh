#!/bin/bash
# Bad command-line input exits with code 2 at once, with a message naming the option and what it
# accepts (README "The lbmix command"), before any computation: each case below must print its
# expected text on stderr and take under 10 s. Usage: bad_input.sh LBMIX [WORK_DIR]
set -u
lbmix=$(realpath "$1")
work=${2:-$(mktemp -d)}
mkdir -p "$work"
: >"$work/empty.toml" # every key at its default
mkdir -p "$work/out_json"   # an output folder (empty) whose run.h5 --json must not name
failures=0
expect() { # expect TEXT ARGS...: exit code 2 and TEXT in the message
  local text=$1
  shift
  local err rc
  local threads=(--threads 1)
  [[ " $* " == *" --threads "* ]] && threads=()
  err=$(cd "$work" && timeout 10 "$lbmix" "$@" "${threads[@]}" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -ne 2 || $err != *"$text"* ]]; then
    echo "FAIL: lbmix $* -> exit $rc, message: ${err:0:300} (expected exit 2 and '$text')"
    failures=$((failures + 1))
  else
    echo "ok: lbmix $* -> ${err:0:160}"
  fi
}
expect "--reynolds = 0; accepted: (0, 1]" calibrate --radius 4 --nu 0.01 --reynolds 0
expect "--tolerance = -1; accepted: (0, 0.01]" calibrate --radius 4 --nu 0.01 --tolerance -1
expect "--box = -5; accepted: 0 (the default, 16 cells here) or 13 to 512" calibrate --radius 4 --box -5
expect "--box = 10; accepted" calibrate --radius 4 --box 10
expect "--marker-spacing = 0; accepted: [0.1, 2]" calibrate --radius 4 --marker-spacing 0
expect "--ib-iterations = 0; accepted: 1 to 50" calibrate --radius 4 --ib-iterations 0
expect "--nu = 0; accepted: (0, 1]" calibrate --radius 4 --nu 0
expect "--radius = 1; accepted: [2, 40]" calibrate --radius 1
expect "--tau-max = 0.5; accepted: (0.5, 30]" settle --case E2 --tau-max 0.5
expect "--end-time = -1 s; accepted: > 0, or 0" settle --case E2 --end-time -1
expect "--ib-iterations = 0; accepted: 1 to 50" settle --case E2 --ib-iterations 0
expect "--radius-offset = 3 cells; accepted: (-2, 2)" settle --case E2 --radius-offset 3
expect "--diameter-cells = 2; accepted: 4 to 64" settle --case E2 --diameter-cells 2
expect "--threads = -1; accepted" bench lbm --threads -1
expect "tank.nu = 10 is out of range" tank demo --set tank.nu=10
expect "fluid.nu = -0.1 is out of range" run empty.toml --set fluid.nu=-0.1
expect "diagnostics.average_window = [5, 1] ends before it starts" tank demo --set "diagnostics.average_window=[5.0,1.0]"
expect "tank: unknown preset 'nosuch'" tank nosuch
expect "does not exist" run no_such_case.toml
expect "--threads = 100000; accepted: 0 (default) to 4096" run empty.toml --threads 100000
expect "--json out_json/run.h5: is the run's own 'run.h5'" run empty.toml --output out_json --json out_json/run.h5
expect "--revolutions = nan; accepted: (0, 1e6]" tank demo --revolutions nan
expect "--packing-fraction = 0; accepted: [0.001, 0.35]" bench particles --spheres 10 --packing-fraction 0
expect "--steps = 0; accepted: >= 1" bench particles --steps 0
expect "the lattice needs about" bench lbm --size 1024 --steps 1
expect "the lattices of the prefetch scan need about" bench lbm --size 700 --steps 1 --prefetch-scan
expect "--prefetch-bytes fast: accepted: auto, or 0 (none) to 65536 bytes" bench lbm --prefetch-bytes fast
expect "fluid.prefetch_bytes = -1 is out of range" tank demo --set fluid.prefetch_bytes=-1
expect "--size = 8; accepted: 11 to 512" bench ibm --size 8 --spheres 1 --radius 1
expect "the mass_share values sum to 1.2" tank demo --set "tank.kinds=[{mass_share = 0.9}, {mass_share = 0.3}]"
echo "$failures failure(s)"
exit $((failures > 0))
