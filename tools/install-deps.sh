#!/usr/bin/env bash
# Installs the Debian packages pfr needs to build, test and benchmark; idempotent and fast when all is present.
# SPDX-License-Identifier: MIT
set -euo pipefail

# One package per line; what each is for is in README.md ("Dependencies").
PKGS=(
  build-essential cmake ninja-build pkg-config
  liblcm-dev liblcm-bin libglib2.0-dev
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libmuparser-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi
  qemu-system-arm
  iproute2 util-linux
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
