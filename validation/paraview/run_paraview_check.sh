#!/bin/bash
# CTest paraview_output_quick: runs lbmix on tiny_case.toml, then opens the output with ParaView's
# default readers under pvbatch (check_paraview.py) and renders slice + spheres into PNGs.
# Skipped (exit 77) when pvbatch or xvfb-run is not installed
# (apt-get install paraview python3-paraview xvfb).
# usage: run_paraview_check.sh LBMIX OUTDIR
set -u
lbmix=$1
out=$2
for tool in pvbatch xvfb-run; do
  if ! command -v "$tool" > /dev/null; then
    echo "SKIP: $tool is not installed (apt-get install paraview python3-paraview xvfb)"
    exit 77
  fi
done
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
"$lbmix" run "$here/tiny_case.toml" --output "$out/run" --threads 1 > "$out/run.log" 2>&1 || {
  cat "$out/run.log"
  echo "FAIL: lbmix run"
  exit 1
}
# -ac: no X access control (the server listens on a local socket only). pvbatch's first X
# connection fails now and then on some machines ("bad X server connection"): retried twice.
for attempt in 1 2 3; do
  xvfb-run -a -s "-screen 0 1280x1024x24 -ac" pvbatch "$here/check_paraview.py" "$out/run" "$out/png" \
    > "$out/pvbatch.log" 2>&1
  rc=$?
  grep -q 'bad X server connection' "$out/pvbatch.log" || break
  echo "pvbatch could not connect to the X server (attempt $attempt); retrying"
done
grep -E '^(ok|FAIL|  )' "$out/pvbatch.log"
tail -1 "$out/pvbatch.log"
if [ $rc -ne 0 ] || ! grep -q '^all ParaView checks passed' "$out/pvbatch.log"; then
  cat "$out/pvbatch.log" | grep -v '^ok' | tail -40
  echo "FAIL: pvbatch exited with $rc"
  exit 1
fi
ls "$out"/png/*.png
