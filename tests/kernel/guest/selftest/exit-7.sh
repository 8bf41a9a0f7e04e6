# SPDX-License-Identifier: Apache-2.0
# Harness self-test: a guest script that fails must read as failure.
echo "selftest: exiting 7 on purpose"
exit 7
