#!/bin/sh
# One short HIL run (linear-1) with its report, into OUT; fails unless every artefact is there.
# SPDX-License-Identifier: MIT
# Usage: report_ci.sh PFR_BINARY OUT_DIR
set -eu
pfr=$1
out=$2
rm -rf "$out"
"$pfr" run linear-1 --mode hil --out "$out"
for f in run.lcmlog trace.csv summary.json index.html time_response.png phase_plane.png \
  plane_xy.png plane_xz.png plane_yz.png path_error.png view3d.png drive.png; do
  if [ ! -s "$out/$f" ]; then
    echo "report_ci: $out/$f missing or empty" >&2
    exit 1
  fi
done
grep -q '"outcome": "done"' "$out/summary.json" || { echo "report_ci: run not done" >&2; exit 1; }
grep -q '"every_waypoint_once_in_order": true' "$out/summary.json" ||
  { echo "report_ci: waypoints not each once in order" >&2; exit 1; }
# The report again from the log alone, naming the run directory for its run.lcmlog.
"$pfr" report "$out" --out "$out/from-log"
for f in index.html drive.png path_error.png; do
  if [ ! -s "$out/from-log/$f" ]; then
    echo "report_ci: pfr report DIR did not write $f" >&2
    exit 1
  fi
done
echo "report_ci: report in $out"
