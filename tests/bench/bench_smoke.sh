#!/bin/sh
# Runs tools/bench.sh (every benchmark, as `make bench` does) into OUT and checks each headline
# key is in the merged JSON. Asserts that the benchmarks run, not how fast (that is bench.json's).
# SPDX-License-Identifier: MIT
# Usage: bench_smoke.sh ROOT BUILD_DIR OUT_JSON
set -eu
root=$1
build=$2
out=$3
rm -f "$out"
# The PIL benchmark on a 3-point path instead of the circle: that it runs, in seconds.
short=$(mktemp --suffix=.toml)
trap 'rm -f "$short"' EXIT
printf 'max_step = 0.02\n[[segment]]\nkind = "line"\nto = [0.05, 0.03, 0.04]\n' >"$short"
PFR_BENCH_PIL_PATH=$short PFR_BENCH_OUTPUTS_PATH=linear-1 "$root/tools/bench.sh" "$build" "$out" >/dev/null
for k in sil_real_time_factor sil_core_real_time_factor artic_sil_real_time_factor ctl_tick_ns \
  plant_steps_per_s \
  path_points_per_s report_s lcm_round_trips_per_s hil_ticks_per_s hil_vs_lcm \
  pil_ticks_per_s pil_cycles_per_tick_max pil_cycles_per_tick_mean sweep_runs_per_s \
  sweep_speedup_jobs2 ctl_tick_instructions_m3_mean ctl_tick_instructions_m3_max \
  run_end_to_end_over_sim report_s_per_mtick output_bytes_per_tick log_bytes_per_tick; do
  grep -q "\"$k\":" "$out" || { echo "bench_smoke: $k missing from $out" >&2; exit 1; }
done
# The x86 counts, or the reason they were left out (no valgrind; a sanitized build).
if ! grep -q '"x86_instruction_counts_skipped":' "$out"; then
  for k in ctl_tick_instructions_x86 plant_step_instructions_x86 sil_core_instructions_per_tick \
    sil_instructions_per_tick; do
    grep -q "\"$k\":" "$out" || { echo "bench_smoke: $k missing from $out" >&2; exit 1; }
  done
fi
echo "bench_smoke: every benchmark ran ($out)"
