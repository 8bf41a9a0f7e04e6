#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs a build tree into a scratch prefix and checks the systemd unit:
#   systemd-analyze verify          (syntax, ExecStart exists and is executable)
#   systemd-analyze security --offline=yes --threshold=15   (exposure <= 1.5)
#
# Why 1.5: it is what the unit measures with everything locked down that the
# job allows (1.5 on systemd 252), so any loosened setting fails CI. What is
# left is the job itself: the host network namespace for SocketCAN
# (PrivateNetwork off, 0.5), AF_UNIX/AF_CAN/AF_NETLINK sockets (0.5), the
# camera/GPIO/serial devices (PrivateDevices off, DeviceAllow, device groups:
# 0.4), SCHED_FIFO (RestrictRealtime off and @resources: 0.3), and
# PrivateUsers off (device group ownership must stay visible, 0.2).
# Usage: tools/check-service.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
threshold=15
scratch=$(mktemp -d); trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/usr" >/dev/null
unit="$scratch/usr/lib/systemd/system/followd.service"
[[ -f $unit ]] || { echo "check-service: $unit not installed" >&2; exit 1; }
grep -q "^ExecStart=$scratch/usr/bin/followd run --config $scratch/usr/etc/followd/followd.toml$" "$unit" \
  || { echo "check-service: unexpected ExecStart in $unit" >&2; grep ExecStart "$unit" >&2; exit 1; }
echo "check-service: systemd-analyze verify"
out=$(systemd-analyze verify "$unit" 2>&1) || { echo "$out"; exit 1; }
if [[ -n $out ]]; then echo "$out"; echo "check-service: verify printed warnings" >&2; exit 1; fi
echo "check-service: systemd-analyze security --offline=yes --threshold=$threshold"
systemd-analyze security --offline=yes --threshold=$threshold "$unit" | tail -1
echo "check-service: ok"
