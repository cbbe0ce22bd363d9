#!/bin/sh
# `pfr report` on missing, empty, truncated, random and foreign logs: exit 2, a message naming the
# file, and no report files written. Also: the same log twice gives byte-identical PNGs.
# SPDX-License-Identifier: MIT
# Usage: bad_logs.sh PFR_BINARY WORK_DIR
set -eu
pfr=$1
w=$2
rm -rf "$w"
mkdir -p "$w"
fail() { echo "bad_logs: $*" >&2; exit 1; }

"$pfr" run linear-1 --mode sil --no-report --quiet --out "$w/good"
size=$(wc -c <"$w/good/run.lcmlog")
head -c $((size - 7)) "$w/good/run.lcmlog" >"$w/truncated.lcmlog"
: >"$w/empty.lcmlog"
head -c 4096 /dev/urandom >"$w/random.lcmlog"
# A well-formed LCM event log of somebody else's: one event on channel TEST (big-endian header:
# sync 0xEDA1DA01, event number, timestamp, channel length 4, data length 2).
printf '\355\241\332\001\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\004\0\0\0\002TESThi' \
  >"$w/foreign.lcmlog"

for case in missing empty truncated random foreign; do
  log="$w/$case.lcmlog"
  out="$w/out-$case"
  if "$pfr" report "$log" --out "$out" 2>"$w/$case.err"; then
    fail "$case: exit 0"
  else
    rc=$?
  fi
  [ "$rc" -eq 2 ] || fail "$case: exit $rc, expected 2"
  grep -q "$log" "$w/$case.err" || fail "$case: message does not name the file: $(cat "$w/$case.err")"
  if [ -d "$out" ] && [ -n "$(ls -A "$out")" ]; then
    fail "$case: wrote files into $out"
  fi
  echo "bad_logs: $case -> exit 2: $(cat "$w/$case.err")"
done

"$pfr" report "$w/good/run.lcmlog" --out "$w/r1" >/dev/null
"$pfr" report "$w/good/run.lcmlog" --out "$w/r2" >/dev/null
for f in "$w"/r1/*.png; do
  cmp -s "$f" "$w/r2/$(basename "$f")" || fail "$(basename "$f") differs between two renderings"
done
echo "bad_logs: report PNGs byte-identical across renderings"
