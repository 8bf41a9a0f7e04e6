# SPDX-License-Identifier: Apache-2.0
# Harness self-test: a guest that never finishes must hit the time-out.
echo "selftest: hanging on purpose"
sleep 3600
