#!/bin/sh
# Drives the shards of a sweep with GNU parallel, as README "Sweeps over many machines" shows
# (there with --sshlogin), merges them, and checks the result is byte for byte the unsharded
# sweep's. Usage: shards_parallel.sh PFR_BIN
# SPDX-License-Identifier: MIT
set -eu
pfr=$1
command -v parallel >/dev/null || { echo "shards_parallel: GNU parallel missing (tools/install-deps.sh installs it)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grid="sweep interval --intervals 0.008,0.006,0.004,0.002 -q"
# shellcheck disable=SC2086
"$pfr" $grid --out "$tmp/all" >/dev/null
# shellcheck disable=SC2086,SC2016
parallel --will-cite --halt now,fail=1 -j 2 "$pfr" $grid --shard '{}/3' --out "$tmp/shard{}" ::: 1 2 3
"$pfr" sweep merge "$tmp/shard1" "$tmp/shard2" "$tmp/shard3" --out "$tmp/merged" >/dev/null
cmp "$tmp/all/sweep.json" "$tmp/merged/sweep.json"
cmp "$tmp/all/sweep.csv" "$tmp/merged/sweep.csv"
echo "shards_parallel: 3 shards through GNU parallel merge to the unsharded sweep.json"
