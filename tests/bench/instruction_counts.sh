#!/bin/sh
# Bounds the x86 instructions per tick that tools/callgrind-counts.py counts (callgrind Ir on the
# circle: deterministic for a given compiler, unlike a time). The bounds are the counts measured
# here (GCC 12, RelWithDebInfo, with fix.h's __int128 on x86: ctl_tick 602.8, plant step 147.0,
# SIL core 1006.9, full SIL 1806.5) plus ~5 %: a change that makes a tick dearer fails here; the
# goals of issue 15 (500, 150, 800, 1300) are lower, and `make bench` reports where they stand.
# SPDX-License-Identifier: MIT
# Usage: instruction_counts.sh ROOT BIN_DIR
set -eu
root=$1
bin=$2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$root/tools/callgrind-counts.py" "$bin" --out "$out"
python3 - "$out" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
bounds = {"ctl_tick_instructions_x86": 633, "plant_step_instructions_x86": 153,
          "sil_core_instructions_per_tick": 1056, "sil_instructions_per_tick": 1896}
bad = [f"{k} = {c[k]:.1f} > {b}" for k, b in bounds.items() if not c[k] <= b]
if bad:
    sys.exit("instruction_counts: dearer than the bound: " + "; ".join(bad))
print("instruction_counts: within the bounds " + json.dumps(bounds))
PY
