#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# /init of the kernel-test guest (busybox sh). Mounts the host root read-only
# and the shared build dir writable at its host path, runs $guestcmd in a
# chroot of the host root, and reports its exit status to qemu through
# isa-debug-exit. hostdir and guestcmd come from the kernel command line.
echo   # SeaBIOS leaves the cursor mid-line
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

report() {  # report RC: console marker, then exit qemu with status (RC+1)*2+1
  rc=$1
  [ "$rc" -gt 126 ] && rc=126   # (rc+1)*2+1 must fit in qemu's 8-bit exit status
  echo "GUEST-RC=$rc"
  # Offset by 1: a written 0 would make qemu exit 1, like qemu's own errors.
  printf "\\$(printf %03o $((rc + 1)))" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
  poweroff -f   # only reached if isa-debug-exit is missing: reads as failure
}

while read -r ko; do
  insmod "$ko" || { echo "guest-init: insmod $ko failed"; report 125; }
done </modules.order

mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,ro,cache=loose hostroot /host \
  || { echo "guest-init: cannot mount the host root over 9p"; report 125; }
mount -t proc proc /host/proc
mount -t sysfs sysfs /host/sys
mount -t devtmpfs devtmpfs /host/dev
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
# The build dir at the same path as on the host (a path under /tmp works:
# the mount point is created in the tmpfs just mounted).
mkdir -p "/host$hostdir"
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,cache=none work "/host$hostdir" \
  || { echo "guest-init: cannot mount the shared dir $hostdir"; report 125; }
ip link set lo up

# The kernel runs its module loader in this initramfs root, not in the
# chroot, so point it at the host's modprobe; then `ip link add ... type vcan`
# auto-loads can/vcan like on a normal system.
printf '#!/bin/sh\nexec chroot /host /sbin/modprobe "$@"\n' >/bin/modprobe-host
chmod 755 /bin/modprobe-host
echo /bin/modprobe-host >/proc/sys/kernel/modprobe

echo "guest-init: kernel $(uname -r), up $(cut -d' ' -f1 /proc/uptime) s, running $guestcmd"
PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  chroot /host /bin/sh -c "cd $hostdir && $guestcmd"
report $?
