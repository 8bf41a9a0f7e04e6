#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs every Debian 12 package followd needs to build, test, run the
# kernel tests and package itself. Idempotent: apt-get skips what is present.
set -euo pipefail

if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: must run as root (apt-get install); try: sudo $0" >&2
  exit 1
fi
if ! grep -qs '^ID=debian' /etc/os-release || ! grep -qs '^VERSION_ID="12"' /etc/os-release; then
  echo "install-deps: this script targets Debian 12 (bookworm); /etc/os-release says otherwise" >&2
  exit 1
fi

# Build toolchain and the libraries of the design card.
BUILD=(build-essential cmake ninja-build pkg-config git
       libopencv-dev libopencv-contrib-dev libeigen3-dev
       libgpiod-dev gpiod libmodbus-dev libv4l-dev libjpeg62-turbo-dev
       libsystemd-dev)
# Config (toml++), CLI (CLI11), logging (spdlog), JSON (nlohmann-json).
SUPPORT=(libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev)
# Tests, benchmarks, formatting.
TEST=(googletest libgtest-dev libgmock-dev libbenchmark-dev clang-format clang-tidy
      systemd file dpkg-dev)
# Data for the detector measurement (vtest.avi) and the real-kernel tests
# (python3: the guest checks decode candump recordings and JSON reports).
DATA=(opencv-doc can-utils v4l-utils qemu-system-x86 busybox-static linux-image-amd64
      cpio kmod iproute2 python3)

export DEBIAN_FRONTEND=noninteractive
want=("${BUILD[@]}" "${SUPPORT[@]}" "${TEST[@]}" "${DATA[@]}")
missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#want[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps: done"
