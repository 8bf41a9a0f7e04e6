#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# followd --check-config: the shipped files pass; an unknown key, a wrong type
# and an out-of-range value each exit non-zero naming the key; a bad argument
# prints what was wrong and the usage.
set -u
followd=$1 configdir=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
expect_ok() {
  if ! out=$("$followd" --check-config "$1" 2>&1); then echo "FAIL: $1 rejected: $out"; fail=1
  else echo "ok: $1 accepted"; fi
}
expect_bad() {  # file, text the message must contain
  if out=$("$followd" --check-config "$1" 2>&1); then echo "FAIL: $1 accepted"; fail=1
  elif ! grep -qF -- "$2" <<<"$out"; then echo "FAIL: $1: message lacks '$2': $out"; fail=1
  else echo "ok: $1 rejected: $out"; fi
}
for f in "$configdir"/*.toml; do expect_ok "$f"; done
printf '[servo]\nfollow_distanse_m = 2.0\n' >"$tmp/unknown.toml"
expect_bad "$tmp/unknown.toml" "servo.follow_distanse_m"
printf '[robot]\ntrack_width_m = "wide"\n' >"$tmp/type.toml"
expect_bad "$tmp/type.toml" "robot.track_width_m"
printf '[camera]\nfy_px = 0.0\n' >"$tmp/range.toml"
expect_bad "$tmp/range.toml" "camera.fy_px"
expect_bad "$tmp/missing.toml" "missing.toml"
if out=$("$followd" --no-such-flag 2>&1); then echo "FAIL: bad flag accepted"; fail=1
elif ! grep -q -- "--no-such-flag" <<<"$out" || ! grep -qi "usage" <<<"$out"; then
  echo "FAIL: bad flag message: $out"; fail=1
else echo "ok: bad flag rejected with usage"; fi
"$followd" --print-config >"$tmp/printed.toml" || { echo "FAIL: --print-config"; fail=1; }
expect_ok "$tmp/printed.toml"
exit $fail
