#!/usr/bin/env python3
"""Instructions per tick on x86-64, counted (deterministic, unlike a time): runs
`pfr-bench-sil --sil-reps 1 --artic-reps 0 --ctl-ticks 0` (the circle once through the full SIL,
once through the core loop) under valgrind's callgrind and divides each part's inclusive
instruction count (Ir) by its calls' ticks. Prints JSON:

  ctl_tick_instructions_x86       ctl_tick (3 joints), over both runs' ticks
  plant_step_instructions_x86     the cartesian plant's step (CartesianStepper::step), over both runs' ticks
  sil_core_instructions_per_tick  the core loop (sensor read, ctl_tick, plant step, hash): core_ticks
  sil_instructions_per_tick       the full SIL (app layer, session, trace): run_sil, set-up and
                                  finish included (a few % of it)

Usage: tools/callgrind-counts.py BIN_DIR [--out FILE]   (BIN_DIR holds pfr-bench-sil)
"""
# SPDX-License-Identifier: MIT
import json
import os
import subprocess
import sys
import tempfile

# Each part: callgrind's --toggle-collect pattern (collection on while that function runs, so the
# total is its inclusive cost, inlined code included).
PARTS = {
    "ctl_tick": "ctl_tick",
    "step": "pfr::plant::CartesianStepper::step*",
    "core": "*core_ticks<*",
    "sil": "pfr::run::run_sil*",
}


def count(bench, tmp, part, pattern):
    """Runs the bench under callgrind collecting PATTERN only; returns (Ir, the bench's JSON)."""
    cg = os.path.join(tmp, "callgrind." + part)
    run = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + cg,
         "--toggle-collect=" + pattern, bench,
         "--sil-reps", "1", "--artic-reps", "0", "--ctl-ticks", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=False)
    if run.returncode != 0:
        sys.stderr.write(run.stderr)
        raise RuntimeError(f"valgrind {bench} exited {run.returncode}")
    with open(cg, encoding="utf-8") as f:
        for line in f:
            if line.startswith("totals:"):
                return int(line.split()[1]), json.loads(run.stdout)
    raise RuntimeError(f"no totals in {cg}")


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    bench = os.path.join(argv[1], "pfr-bench-sil")
    out = None
    if len(argv) == 4 and argv[2] == "--out":
        out = argv[3]
    elif len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    if not os.access(bench, os.X_OK):
        print(f"callgrind-counts: no {bench}", file=sys.stderr)
        return 2
    ir = {}
    ticks = {}
    with tempfile.TemporaryDirectory(prefix="pfr-callgrind.") as tmp:
        try:
            for part, pattern in PARTS.items():
                ir[part], ticks = count(bench, tmp, part, pattern)
                if ir[part] == 0:
                    raise RuntimeError(f"nothing counted in {pattern}: renamed?")
        except (RuntimeError, ValueError, OSError) as e:
            print(f"callgrind-counts: {e}", file=sys.stderr)
            return 1
    sil_t, core_t = ticks["sil_ticks"], ticks["sil_core_ticks"]
    res = {
        "ctl_tick_instructions_x86": ir["ctl_tick"] / (sil_t + core_t),
        "plant_step_instructions_x86": ir["step"] / (sil_t + core_t),
        "sil_core_instructions_per_tick": ir["core"] / core_t,
        "sil_instructions_per_tick": ir["sil"] / sil_t,
        "counted_ticks": {"sil": sil_t, "core": core_t},
        "counted_as": "callgrind Ir (x86-64 instructions) with --toggle-collect, per tick of the circle",
    }
    text = json.dumps(res, indent=2)
    if out:
        with open(out, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
