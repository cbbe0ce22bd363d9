#!/usr/bin/env bash
# Runs every benchmark and merges their JSON into BUILD/bench.json (`make bench`).
# SPDX-License-Identifier: MIT
# Usage: tools/bench.sh [BUILD_DIR [OUT_JSON]]   (default: build, BUILD_DIR/bench.json)
# The LCM benchmarks run inside a private network namespace (tools/netns-run). The PIL benchmark
# runs the circle (~100 s); PFR_BENCH_PIL_PATH=PATH runs another path instead (tests/bench: short).
# The run-outputs benchmark runs helix-2 (333 601 ticks); PFR_BENCH_OUTPUTS_PATH=PATH another.
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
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
step "instructions per tick on x86 (callgrind: ctl_tick, plant step, SIL core and full)"
skip_counts() { # the reason goes into bench.json, so a missing count is never silent
  echo "bench: $1: the x86 instruction counts are left out" >&2
  printf '{"x86_instruction_counts_skipped": "%s"}\n' "$1" >"$tmp/counts.json"
}
if ! command -v valgrind >/dev/null; then
  skip_counts "no valgrind"
elif ldd "$bin/pfr-bench-sil" | grep -q 'libasan'; then
  skip_counts "a sanitized build (valgrind cannot run AddressSanitizer programs)"
else
  "$root/tools/callgrind-counts.py" "$bin" --out "$tmp/counts.json" >/dev/null
fi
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
step "sweep: the interval study on the circle (22 SIL runs), --jobs 1, 2 and all cores"
sweep_s() { # wall seconds of one sweep with --jobs $1
  local t0 t1
  t0=$(date +%s.%N)
  "$bin/pfr" sweep interval --jobs "$1" -q --out "$tmp/sweep-$1" >/dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }'
}
s1=$(sweep_s 1)
s2=$(sweep_s 2)
sn=$(sweep_s 0)
runs=$(grep -c '"index"' "$tmp/sweep-0/sweep.json")
awk -v s1="$s1" -v s2="$s2" -v sn="$sn" -v runs="$runs" -v cores="$(nproc)" 'BEGIN {
  printf "{\"sweep_runs\": %d, \"sweep_cores\": %d, \"sweep_wall_s_jobs1\": %s, ", runs, cores, s1
  printf "\"sweep_wall_s_jobs2\": %s, \"sweep_wall_s_all_cores\": %s, ", s2, sn
  printf "\"sweep_runs_per_s\": %.3f, \"sweep_speedup_jobs2\": %.3f}\n", runs / sn, s1 / s2 }' \
  >"$tmp/sweep.json"
pil_path=${PFR_BENCH_PIL_PATH:-circle}
step "PIL lock-step ($pil_path) and ctl_tick on the Cortex-M3 under QEMU -icount (circle: ~100 s)"
"$bin/pfr" run "$pil_path" --mode pil --no-report --quiet --out "$tmp/pil" 2>/dev/null
outputs_path=${PFR_BENCH_OUTPUTS_PATH:-helix-2}
step "run outputs: pfr run $outputs_path (velocity, 0.04 s) end to end with the default outputs, \
pfr report of its log, and the same run with --log full --trace full"
secs() { # wall seconds of a command, its output to stderr
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >&2
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }'
}
run_s=$(secs "$bin/pfr" run "$outputs_path" --method velocity --interval 0.04 -q --out "$tmp/outputs")
report_s=$(secs "$bin/pfr" report "$tmp/outputs/run.lcmlog" --out "$tmp/outputs-report")
"$bin/pfr" run "$outputs_path" --method velocity --interval 0.04 -q --no-report --log full \
  --trace full --out "$tmp/outputs-full" >&2
python3 - "$tmp" "$run_s" "$report_s" >"$tmp/outputs.json" <<'PY'
import json, os, sys
tmp, run_s, report_s = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
s = json.load(open(os.path.join(tmp, "outputs", "summary.json")))
ticks = s["ticks"]
def size(d, name=None):
    d = os.path.join(tmp, d)
    return sum(os.path.getsize(os.path.join(d, f)) for f in os.listdir(d) if name in (None, f))
print(json.dumps({
    "outputs_ticks": ticks,
    "run_end_to_end_s": run_s,
    "run_sim_s": s["wall_time_s"],
    "run_end_to_end_over_sim": run_s / s["wall_time_s"],
    "report_s": report_s,
    "report_s_per_mtick": report_s / (ticks / 1e6),
    "output_bytes_per_tick": size("outputs") / ticks,
    "log_bytes_per_tick": size("outputs", "run.lcmlog") / ticks,
    "log_full_bytes_per_tick": size("outputs-full", "run.lcmlog") / ticks,
    "trace_full_bytes_per_tick": size("outputs-full", "trace.csv") / ticks}))
PY
"$bin/pfr-bench-merge" sil="$tmp/sil.json" plant="$tmp/plant.json" path="$tmp/path.json" \
  report="$tmp/report.json" lcm="$tmp/lcm.json" sweep="$tmp/sweep.json" counts="$tmp/counts.json" outputs="$tmp/outputs.json" \
  --hil-summary "$tmp/hil/summary.json" \
  --pil-summary "$tmp/pil/summary.json" >"$out"
# fw_branch_coverage: the branch percentage of firmware/core + firmware/app (gcovr, as `make
# coverage` reports it) from the firmware tests (^Fw: FwBranch*, FwAppBranch* and the others),
# run again in the coverage build BUILD/coverage as it was last built (`make coverage` builds
# it; its full-suite counters are replaced by these). null, with a line on stderr, without it.
step "firmware branch coverage (the ^Fw tests in $build/coverage)"
cov=$build/coverage
fw_cov=null
if [ -f "$cov/build.ninja" ] && command -v gcovr >/dev/null; then
  find "$cov" -name '*.gcda' -delete
  if ctest --test-dir "$cov" -R '^Fw' --output-on-failure >&2; then
    gcovr --root "$root" --filter "$root/firmware/(core|app)/" --exclude-unreachable-branches \
      --exclude-throw-branches --json-summary "$tmp/coverage.json" "$cov" >&2
    fw_cov=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["branch_percent"])' \
      "$tmp/coverage.json")
  else
    echo "bench: fw_branch_coverage: null (a ^Fw test failed in $cov)" >&2
  fi
else
  echo "bench: fw_branch_coverage: null (no $cov/build.ninja or no gcovr: run make coverage first)" >&2
fi
sed -i "1s/^{\$/{\n  \"fw_branch_coverage\": $fw_cov,/" "$out"
cat "$out"
