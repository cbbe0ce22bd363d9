#!/bin/sh
# The demo circle's index.html as a browser shows it: headless Chromium renders a screenshot
# (kept in OUT for a person to look at) and its DOM, in which the verdict must come before the
# run's rows and the first figure. Skipped (exit 77) where Chromium is not installed: it is not
# one of the project's dependencies (hundreds of MB for one check).
# SPDX-License-Identifier: MIT
# Usage: screenshot.sh PFR_BINARY OUT_DIR
set -eu
pfr=$1
out=$2
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "screenshot: SKIPPED: no chromium on PATH (apt-get install chromium to run this check)"
  exit 77
fi
rm -rf "$out"
"$pfr" run circle --out "$out/run" -q
page="file://$(cd "$out/run" && pwd)/index.html"
flags="--headless --no-sandbox --disable-gpu --hide-scrollbars"
# shellcheck disable=SC2086
timeout 120 "$browser" $flags --window-size=1280,1400 --screenshot="$out/index.png" "$page" \
  >/dev/null 2>&1
# shellcheck disable=SC2086
timeout 120 "$browser" $flags --dump-dom "$page" >"$out/dom.html" 2>/dev/null
size=$(wc -c <"$out/index.png")
if [ "$size" -lt 20000 ]; then
  echo "screenshot: $out/index.png is $size bytes: not a rendered page" >&2
  exit 1
fi
# Byte offsets in the rendered DOM: the verdict, the first provenance row, the first figure.
at() { grep -ob "$1" "$out/dom.html" | head -1 | cut -d: -f1; }
v=$(at 'PASS')
p=$(at 'pfr_version')
f=$(at '<img')
if [ -z "$v" ] || [ -z "$p" ] || [ -z "$f" ]; then
  echo "screenshot: the page lacks the verdict, provenance or figures (see $out/dom.html)" >&2
  exit 1
fi
if [ "$v" -gt "$p" ] || [ "$v" -gt "$f" ]; then
  echo "screenshot: the verdict is not first (verdict at $v, provenance $p, figure $f)" >&2
  exit 1
fi
echo "screenshot: $out/index.png ($size bytes); verdict first, then provenance, then figures"
