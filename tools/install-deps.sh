#!/usr/bin/env bash
# Installs the Debian packages pfr needs to build, test and benchmark; idempotent and fast when all is present.
# SPDX-License-Identifier: MIT
# Usage: tools/install-deps.sh   (as root, or a user with sudo; `make` runs it first)
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi

# One package per line; what each is for is in README.md ("Dependencies").
PKGS=(
  build-essential cmake ninja-build pkg-config
  liblcm-dev liblcm-bin libglib2.0-dev
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-contrib-dev fonts-dejavu-core libpng-dev
  libmuparser-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi
  qemu-system-arm gdb-multiarch
  iproute2 util-linux
  parallel gcovr valgrind
  clang libclang-rt-14-dev
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: missing packages and not root, and there is no sudo: run as root:" >&2
    echo "  apt-get install ${missing[*]}" >&2
    exit 1
  fi
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
