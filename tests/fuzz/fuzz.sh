#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (README.md there) from a build dir configured with -DPFR_FUZZ=ON.
# SPDX-License-Identifier: MIT
# Usage: tests/fuzz/fuzz.sh replay BUILD NAME          every input of corpus/NAME once
#        tests/fuzz/fuzz.sh smoke BUILD NAME SECONDS   a fuzz of SECONDS ($FUZZ_SMOKE_SECONDS wins) from corpus/NAME, new inputs kept in a scratch dir
#        tests/fuzz/fuzz.sh run BUILD SECONDS [NAME...] each target (default: all) for SECONDS, one after the other; new inputs kept in BUILD/fuzz/corpus/NAME
#        $FUZZ_RUNS (smoke, run): also stop a target after that many executions (e.g. 10000000)
# Crashes, hangs, leaks and out-of-memory inputs are written to BUILD/fuzz/artifacts/NAME/; the exit
# status is non-zero when a target found one.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
usage() { sed -n '4,9p' "$0" | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
if [ "$1" = "--help" ] || [ "$1" = "-h" ]; then usage; exit 0; fi
mode="$1"
shift
ALL=(path expr robot eventlog mcu link)
# The eventlog target writes each input to a file (read_log takes a path): in memory it runs ~3x
# faster than on this machine's disk-backed /tmp (1915 against 620 executions per second, measured
# side by side). PFR_FUZZ_TMPDIR overrides.
if [ -n "${PFR_FUZZ_TMPDIR:-}" ]; then
  export TMPDIR="$PFR_FUZZ_TMPDIR"
elif [ -d /dev/shm ] && [ -w /dev/shm ]; then
  export TMPDIR=/dev/shm
fi

# OPTS: the libFuzzer options of target NAME.
set_opts() { # NAME
  OPTS=(-timeout=10 -rss_limit_mb=2048 -print_final_stats=1)
  [ -f "$here/dict/$1.dict" ] && OPTS+=("-dict=$here/dict/$1.dict")
  case "$1" in
    eventlog) OPTS+=(-malloc_limit_mb=512) ;; # a log of a few KB allocating more: a bound not checked
    expr) OPTS+=(-max_len=2048) ;;
  esac
}

fuzzer() { # BUILD NAME
  local exe="$1/fuzz/pfr-fuzz-$2"
  [ -x "$exe" ] || { echo "fuzz.sh: no $exe: build the pfr-fuzzers target of a -DPFR_FUZZ=ON build first" >&2; exit 2; }
  echo "$exe"
}

# Fuzzes NAME for SECONDS with new inputs going to WORK; returns libFuzzer's status.
fuzz_for() { # BUILD NAME SECONDS WORK
  local build="$1" name="$2" seconds="$3" work="$4" exe art
  exe="$(fuzzer "$build" "$name")"
  art="$build/fuzz/artifacts/$name"
  mkdir -p "$work" "$art"
  echo "fuzz.sh: $name for ${seconds}s (corpus $here/corpus/$name, new inputs in $work)"
  set_opts "$name"
  [ -z "${FUZZ_RUNS:-}" ] || OPTS+=("-runs=$FUZZ_RUNS")
  "$exe" "${OPTS[@]}" -max_total_time="$seconds" -artifact_prefix="$art/" "$work" "$here/corpus/$name"
}

case "$mode" in
  replay)
    [ $# -eq 2 ] || { usage >&2; exit 2; }
    exe="$(fuzzer "$1" "$2")"
    art="$1/fuzz/artifacts/$2"
    mkdir -p "$art"
    n=$(find "$here/corpus/$2" -type f | wc -l)
    echo "fuzz.sh: replaying $n inputs of corpus/$2"
    # -runs=0: runs every input of the corpus once, then stops.
    set_opts "$2"
    exec "$exe" "${OPTS[@]}" -runs=0 -artifact_prefix="$art/" "$here/corpus/$2"
    ;;
  smoke)
    [ $# -eq 3 ] || { usage >&2; exit 2; }
    seconds="${FUZZ_SMOKE_SECONDS:-$3}"
    work="$(mktemp -d "${TMPDIR:-/tmp}/pfr-fuzz-$2.XXXXXX")"
    trap 'rm -rf "$work"' EXIT
    fuzz_for "$1" "$2" "$seconds" "$work"
    ;;
  run)
    [ $# -ge 2 ] || { usage >&2; exit 2; }
    build="$1" seconds="$2"
    shift 2
    names=("$@")
    [ ${#names[@]} -gt 0 ] || names=("${ALL[@]}")
    failed=()
    for name in "${names[@]}"; do
      fuzz_for "$build" "$name" "$seconds" "$build/fuzz/corpus/$name" || failed+=("$name")
    done
    if [ ${#failed[@]} -gt 0 ]; then
      echo "fuzz.sh: findings in: ${failed[*]} (inputs in $build/fuzz/artifacts/; tests/fuzz/README.md says what next)" >&2
      exit 1
    fi
    echo "fuzz.sh: ${names[*]}: nothing found in ${seconds}s each"
    ;;
  *)
    usage >&2
    exit 2
    ;;
esac
