#!/bin/sh
# The sanitized build is what it says (issue 16 finding 8): every native program and library named
# calls into ASan and UBSan, firmware included, and no Cortex-M3 image does.
# SPDX-License-Identifier: MIT
# Usage: instrumented.sh NM ARM_NM -- NATIVE_FILE... -- ARM_ELF...
set -u
nm=$1
arm_nm=$2
shift 2
[ "${1:-}" = "--" ] || { echo "usage: $0 NM ARM_NM -- NATIVE... -- ARM_ELF..." >&2; exit 2; }
shift
fail=0
# Undefined symbols of a program or of every member of an archive.
undefined() { "$1" -u "$2" 2>/dev/null | awk '{print $NF}'; }
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    f=$1
    shift
    if [ ! -f "$f" ]; then
        echo "FAIL: $f: missing"
        fail=1
        continue
    fi
    syms=$(undefined "$nm" "$f")
    for want in __asan_ __ubsan_handle_; do
        if printf '%s\n' "$syms" | grep -q "^$want"; then
            echo "ok: $f calls $want*"
        else
            echo "FAIL: $f has no call to $want* (built without the sanitizers?)"
            fail=1
        fi
    done
done
[ "${1:-}" = "--" ] && shift
for f in "$@"; do
    if [ ! -f "$f" ]; then
        echo "FAIL: $f: missing (make firmware)"
        fail=1
    elif [ -z "$arm_nm" ] || [ ! -x "$arm_nm" ]; then
        echo "FAIL: no arm-none-eabi-nm to check $f"
        fail=1
    elif "$arm_nm" "$f" | grep -q '__asan_\|__ubsan_'; then
        echo "FAIL: $f (Cortex-M3) refers to a sanitizer"
        fail=1
    else
        echo "ok: $f (Cortex-M3) is not instrumented"
    fi
done
exit $fail
