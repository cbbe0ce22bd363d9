#!/bin/sh
# Package tests (see CMakeLists.txt): package_test.sh install|find_package|pkg_config|add_subdirectory.
# SPDX-License-Identifier: MIT
#
# Environment (set by CTest): PFR_PKG_BUILD (pfr build tree), PFR_PKG_SOURCE (pfr source tree),
# PFR_PKG_CMAKE, PFR_PKG_GENERATOR, PFR_PKG_CC, PFR_PKG_PKG_CONFIG, PFR_PKG_LIBDIR (lib dir under
# the prefix), PFR_PKG_INCLUDEDIR, PFR_PKG_VERSION (pfr's project version).
set -u

mode=${1:-}
consumer=$(dirname "$0")/consumer

fail() {
    echo "FAIL: $*" >&2
    exit 1
}

for v in PFR_PKG_BUILD PFR_PKG_SOURCE PFR_PKG_CMAKE PFR_PKG_GENERATOR PFR_PKG_CC PFR_PKG_LIBDIR \
    PFR_PKG_INCLUDEDIR PFR_PKG_VERSION; do
    eval "val=\${$v:-}"
    [ -n "$val" ] || fail "$v is not set (run through ctest)"
done

tmp=$(mktemp -d "${TMPDIR:-/tmp}/pfr-package.XXXXXX") || fail "mktemp -d"
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' HUP INT TERM
prefix=$tmp/prefix

run() { # echoes the command, runs it, fails with its name and status
    echo "+ $*"
    "$@" || fail "exit status $?: $*"
}

# What the fw component is: the library, the five headers, the CMake package and the .pc file.
expected_files() {
    for f in "$PFR_PKG_INCLUDEDIR/pfr/fw/config.h" "$PFR_PKG_INCLUDEDIR/pfr/fw/ctl.h" \
        "$PFR_PKG_INCLUDEDIR/pfr/fw/fix.h" "$PFR_PKG_INCLUDEDIR/pfr/fw/seq.h" \
        "$PFR_PKG_INCLUDEDIR/pfr/fw/servo.h" "$PFR_PKG_LIBDIR/libpfr_fw_core.a" \
        "$PFR_PKG_LIBDIR/cmake/pfr_fw_core/pfr_fw_coreConfig.cmake" \
        "$PFR_PKG_LIBDIR/cmake/pfr_fw_core/pfr_fw_coreConfigVersion.cmake" \
        "$PFR_PKG_LIBDIR/cmake/pfr_fw_core/pfr_fw_coreTargets.cmake" \
        "$PFR_PKG_LIBDIR/pkgconfig/pfr_fw_core.pc"; do
        echo "$f"
    done
}

install_fw() {
    run "$PFR_PKG_CMAKE" --install "$PFR_PKG_BUILD" --component fw --prefix "$prefix"
    for f in $(expected_files); do
        [ -f "$prefix/$f" ] || fail "the fw component did not install $f"
    done
}

run_consumer() { # $1 = executable
    echo "+ $1"
    out=$("$1" 2>&1)
    rc=$?
    printf '%s\n' "$out"
    [ "$rc" -eq 0 ] || fail "the consumer built with $mode exited with status $rc"
    printf '%s\n' "$out" | grep -qx 'pfr_consumer: PASS' || fail "the consumer printed no PASS line"
}

cmake_consumer() { # extra cmake -D arguments
    run "$PFR_PKG_CMAKE" -S "$consumer" -B "$tmp/build" -G "$PFR_PKG_GENERATOR" \
        -DCMAKE_C_COMPILER="$PFR_PKG_CC" "$@"
    run "$PFR_PKG_CMAKE" --build "$tmp/build" -j 1
    run_consumer "$tmp/build/pfr_consumer"
}

case "$mode" in
install)
    # A plain install (every component) of the build tree installs the fw component and nothing
    # else: the host tools have no install rules.
    run "$PFR_PKG_CMAKE" --install "$PFR_PKG_BUILD" --prefix "$prefix"
    got=$(cd "$prefix" && find . -type f | sed 's|^\./||' |
        grep -v "^$PFR_PKG_LIBDIR/cmake/pfr_fw_core/pfr_fw_coreTargets-.*\\.cmake\$" | sort)
    want=$(expected_files | sort)
    if [ "$got" != "$want" ]; then
        echo "installed:"
        printf '%s\n' "$got" | sed 's/^/  /'
        echo "expected (plus pfr_fw_coreTargets-<config>.cmake):"
        printf '%s\n' "$want" | sed 's/^/  /'
        fail "a plain cmake --install installed other files than the fw component"
    fi
    echo "PASS: cmake --install installs only the fw component ($(printf '%s\n' "$got" | wc -l) files)"
    ;;

find_package)
    install_fw
    # In a subshell, so that a failing step's exit still lets the log be shown.
    (cmake_consumer -DCMAKE_PREFIX_PATH="$prefix") >"$tmp/log" 2>&1
    rc=$?
    cat "$tmp/log"
    [ "$rc" -eq 0 ] || exit 1
    # The consumer must have used this install, not another one on the system.
    grep -q "pfr_fw_core $PFR_PKG_VERSION from $prefix/" "$tmp/log" ||
        fail "find_package did not find pfr_fw_core $PFR_PKG_VERSION under $prefix"
    echo "PASS: find_package(pfr_fw_core CONFIG), pfr::fw_core"
    ;;

pkg_config)
    [ -n "${PFR_PKG_PKG_CONFIG:-}" ] || fail "pkg-config not found (apt-get install pkg-config)"
    install_fw
    PKG_CONFIG_PATH=$prefix/$PFR_PKG_LIBDIR/pkgconfig
    export PKG_CONFIG_PATH
    ver=$("$PFR_PKG_PKG_CONFIG" --modversion pfr_fw_core) || fail "pkg-config finds no pfr_fw_core"
    [ "$ver" = "$PFR_PKG_VERSION" ] || fail "pfr_fw_core.pc says version $ver, want $PFR_PKG_VERSION"
    flags=$("$PFR_PKG_PKG_CONFIG" --cflags --libs pfr_fw_core) || fail "pkg-config --cflags --libs"
    case "$flags" in
    *"$prefix/"*) ;;
    *) fail "pkg-config flags '$flags' do not point into $prefix (the .pc file is not relocatable)" ;;
    esac
    # $flags unquoted: it is a list of options.
    # shellcheck disable=SC2086
    run "$PFR_PKG_CC" -std=c11 -Wall -Wextra -Werror "$consumer/main.c" $flags -o "$tmp/pfr_consumer"
    run_consumer "$tmp/pfr_consumer"
    echo "PASS: pkg-config pfr_fw_core $ver"
    ;;

add_subdirectory)
    cmake_consumer -DPFR_FW_SOURCE_DIR="$PFR_PKG_SOURCE/firmware"
    echo "PASS: add_subdirectory(firmware), pfr::fw_core and pfr::fw_link"
    ;;

*)
    fail "usage: $0 install|find_package|pkg_config|add_subdirectory"
    ;;
esac
