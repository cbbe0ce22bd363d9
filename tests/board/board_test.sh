#!/bin/sh
# Board tests for the Cortex-M3 image (see CMakeLists.txt): board_test.sh MODE [native-exe].
# SPDX-License-Identifier: MIT
#
# Environment (set by CTest): PFR_BOARD_ELF, PFR_QEMU, PFR_NM, PFR_SIZE; optional
# PFR_QEMU_TIMEOUT in seconds (default 20).
set -u

mode=${1:-}
elf=${PFR_BOARD_ELF:-}
qemu_timeout=${PFR_QEMU_TIMEOUT:-20}

# Budgets from issue 2: flash = text + data, RAM = data + bss (the reserved stack is a NOBITS
# section, so it is counted in bss).
flash_budget=16384
ram_budget=8192

fail() {
    echo "FAIL: $*" >&2
    exit 1
}

need_tool() { # $1 = path from CMake (may be *-NOTFOUND), $2 = tool name, $3 = Debian package
    case "$1" in
    "" | *-NOTFOUND) fail "$2 not found; install $3 (tools/install-deps.sh) and re-run cmake" ;;
    esac
}

need_elf() {
    [ -n "$elf" ] || fail "PFR_BOARD_ELF is not set (run through ctest)"
    [ -f "$elf" ] ||
        fail "no Cortex-M3 image at $elf: run \`make firmware\` first (\`make test\` does)"
}

# Boots the image; sets qemu_out (UART0 text, CRs removed) and qemu_rc.
boot() {
    need_tool "${PFR_QEMU:-}" qemu-system-arm qemu-system-arm
    command -v timeout >/dev/null 2>&1 || fail "timeout(1) not found (coreutils)"
    err=$(mktemp) || fail "mktemp"
    echo "+ timeout $qemu_timeout $PFR_QEMU -M lm3s6965evb -nographic -semihosting -kernel $elf"
    qemu_out=$(timeout "$qemu_timeout" "$PFR_QEMU" -M lm3s6965evb -nographic -semihosting \
        -kernel "$elf" </dev/null 2>"$err")
    qemu_rc=$?
    qemu_out=$(printf '%s\n' "$qemu_out" | tr -d '\r')
    echo "--- UART0 (exit status $qemu_rc)"
    printf '%s\n' "$qemu_out"
    if [ -s "$err" ]; then
        echo "--- qemu stderr"
        cat "$err"
    fi
    echo "---"
    rm -f "$err"
    if [ "$qemu_rc" -eq 124 ]; then
        fail "QEMU still running after ${qemu_timeout} s: image hung or made no semihosting exit"
    fi
}

ctl_line() { # first "selftest ctl: hash=..." line of $1
    printf '%s\n' "$1" | grep -m 1 '^selftest ctl: hash='
}

case "$mode" in
boot)
    need_elf
    boot
    printf '%s\n' "$qemu_out" | grep -qx 'pfr-fw lm3s6965 [^ ][^ ]*' ||
        fail "no banner line 'pfr-fw lm3s6965 <version>' on UART0"
    printf '%s\n' "$qemu_out" | grep -qx 'systick: PASS' || fail "SysTick clock check did not pass"
    printf '%s\n' "$qemu_out" | grep -qx 'selftest fix: PASS' ||
        fail "fixed-point self-check did not pass"
    [ "$qemu_rc" -eq 0 ] || fail "QEMU exit status $qemu_rc, want 0 (semihosting exit on success)"
    echo "PASS: banner, systick, selftest fix, exit status 0"
    ;;

nofloat)
    need_elf
    need_tool "${PFR_NM:-}" arm-none-eabi-nm binutils-arm-none-eabi
    # Soft-float and half-float helpers of the ARM EABI run-time and libgcc, float printing.
    float_re='^(__aeabi_([dfh]|c[df]|u?[il]2[df])|__[a-z]+[sdtx]f[a-z]*[0-9]*$|__(mul|div)[sdtx]c3$'
    float_re="$float_re"'|__gnu_([fd]2h|h2f)|__ieee754_|_dtoa_r$)'
    # The pattern itself, on names that must and must not match.
    for s in __aeabi_dadd __aeabi_fmul __aeabi_i2d __aeabi_ul2f __aeabi_cdcmple __aeabi_d2iz \
        __aeabi_h2f __addsf3 __adddf3 __floatsidf __floatunsisf __fixdfsi __extendsfdf2 \
        __truncdfsf2 __eqdf2 __unordsf2 __mulsc3 __gnu_f2h_ieee __ieee754_sqrt _dtoa_r; do
        echo "$s" | grep -Eq "$float_re" || fail "internal: pattern misses float helper $s"
    done
    for s in __aeabi_uldivmod __aeabi_ldivmod __aeabi_idiv0 __aeabi_memcpy __udivmoddi4 \
        __divdi3 __ffsdi2 __clzsi2 __bss_start__ memcpy memset selftest_fix q16_sqrt; do
        if echo "$s" | grep -Eq "$float_re"; then
            fail "internal: pattern matches non-float symbol $s"
        fi
    done
    syms=$("$PFR_NM" "$elf" | awk '{ print $NF }') || fail "$PFR_NM failed on $elf"
    printf '%s\n' "$syms" | grep -qx 'Reset_Handler' ||
        fail "no Reset_Handler in $elf: not the firmware image?"
    found=$(printf '%s\n' "$syms" | grep -E "$float_re" | sort -u)
    if [ -n "$found" ]; then
        echo "floating-point routines linked into $elf:"
        printf '%s\n' "$found" | sed 's/^/  /'
        echo "(find who calls them in $(dirname "$elf")/pfr-fw.map)"
        fail "the image must be integer-only"
    fi
    echo "PASS: $(printf '%s\n' "$syms" | wc -l) symbols, none floating-point"
    ;;

size)
    need_elf
    need_tool "${PFR_SIZE:-}" arm-none-eabi-size binutils-arm-none-eabi
    dir=$(dirname "$elf")
    for f in pfr-fw.bin pfr-fw.map; do
        [ -f "$dir/$f" ] || fail "$dir/$f missing (the firmware build writes it beside the .elf)"
    done
    "$PFR_SIZE" "$elf" || fail "$PFR_SIZE failed on $elf"
    # Berkeley format, line 2: text data bss dec hex filename
    berkeley=$("$PFR_SIZE" "$elf" | sed -n 2p)
    text=$(echo "$berkeley" | awk '{ print $1 }')
    data=$(echo "$berkeley" | awk '{ print $2 }')
    bss=$(echo "$berkeley" | awk '{ print $3 }')
    stack=$("$PFR_SIZE" -A "$elf" | awk '$1 == ".stack" { print $2 }')
    [ -n "$stack" ] || fail "no .stack section: the RAM figure would not include the stack"
    flash=$((text + data))
    ram=$((data + bss))
    echo "flash (text+data) = $flash B, budget $flash_budget B"
    echo "RAM (data+bss) = $ram B incl. $stack B stack, budget $ram_budget B"
    [ "$flash" -le "$flash_budget" ] || fail "flash $flash B over budget $flash_budget B"
    [ "$ram" -le "$ram_budget" ] || fail "RAM $ram B over budget $ram_budget B"
    echo "PASS: within budget"
    ;;

match)
    native=${2:-}
    if [ -z "$native" ] || [ ! -x "$native" ]; then
        fail "native self-test executable '$native' not found"
    fi
    need_elf
    native_out=$("$native") || fail "native self-test exited with status $?: $native_out"
    want=$(ctl_line "$native_out")
    [ -n "$want" ] || fail "native self-test printed no 'selftest ctl:' line"
    boot
    got=$(ctl_line "$qemu_out")
    [ -n "$got" ] || fail "the board printed no 'selftest ctl:' line"
    echo "native: $want"
    echo "board:  $got"
    [ "$got" = "$want" ] ||
        fail "board and host disagree (if the image is stale, run \`make firmware\`)"
    echo "PASS: same command hash and tick count on host and board"
    ;;

*)
    fail "usage: $0 boot|nofloat|size|match <native-exe>"
    ;;
esac
