#!/usr/bin/env bash
# Runs every benchmark and merges their JSON into BUILD/bench.json (`make bench`).
# SPDX-License-Identifier: MIT
# Usage: tools/bench.sh [BUILD_DIR [OUT_JSON]]   (default: build, BUILD_DIR/bench.json)
# The LCM benchmarks run inside a private network namespace (tools/netns-run). The PIL benchmark
# runs the circle (~100 s); PFR_BENCH_PIL_PATH=PATH runs another path instead (tests/bench: short).
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${2:-$build/bench.json}
bin=$build/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "bench: $*" >&2; }

step "SIL real-time factor and ctl_tick cost"
"$bin/pfr-bench-sil" >"$tmp/sil.json"
step "plant step"
"$bin/pfr-bench-plant" >"$tmp/plant.json"
step "path generation (parametric helix)"
"$bin/pfr-bench-path" >"$tmp/path.json"
step "report rendering (505-point circle run)"
"$bin/pfr-bench-report" >"$tmp/report.json"
step "LCM ping-pong and HIL lock-step (circle), in one private network namespace"
"$root/tools/netns-run" bash -c '
  set -e
  "$1/pfr-bench-lcm" >"$2/lcm.json"
  "$1/pfr" run circle --mode hil --no-report --quiet --out "$2/hil" >&2
' bench "$bin" "$tmp"
pil_path=${PFR_BENCH_PIL_PATH:-circle}
step "PIL lock-step ($pil_path) and ctl_tick on the Cortex-M3 under QEMU -icount (circle: ~100 s)"
"$bin/pfr" run "$pil_path" --mode pil --no-report --quiet --out "$tmp/pil" 2>/dev/null
"$bin/pfr-bench-merge" sil="$tmp/sil.json" plant="$tmp/plant.json" path="$tmp/path.json" \
  report="$tmp/report.json" lcm="$tmp/lcm.json" --hil-summary "$tmp/hil/summary.json" \
  --pil-summary "$tmp/pil/summary.json" >"$out"
cat "$out"
