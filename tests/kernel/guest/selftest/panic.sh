# SPDX-License-Identifier: Apache-2.0
# Harness self-test: a kernel panic makes qemu exit 0; it must read as failure.
echo "selftest: crashing the kernel on purpose (sysrq c)"
echo c >/proc/sysrq-trigger
sleep 30   # not reached
