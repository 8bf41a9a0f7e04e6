#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# make-initramfs.sh KERNEL_VERSION OUT.cpio.gz
# Builds the guest's initramfs: static busybox, guest-init.sh as /init, and
# only the modules needed to reach the host root over virtio-9p. Everything
# else (can, vcan, vivid, ...) is loaded later from the host's
# /lib/modules/$KV through 9p by the host's own modprobe (see guest-init.sh).
set -euo pipefail
kv=$1 out=$2
here=$(cd "$(dirname "$0")" && pwd)
busybox=/bin/busybox
if ! file -L "$busybox" 2>/dev/null | grep -q 'statically linked'; then
  # Without `file`, trust busybox-static's path; a dynamic busybox would fail
  # at boot with a clear "init not found"/panic, which reads as failure.
  command -v file >/dev/null && { echo "make-initramfs: $busybox is not static (install busybox-static)" >&2; exit 1; }
fi

stage=$(mktemp -d); trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,dev,proc,sys,host,lib/modules}
cp "$busybox" "$stage/bin/busybox"
ln -s busybox "$stage/bin/sh"   # the interpreter of /init, before --install runs
cp "$here/guest-init.sh" "$stage/init"
chmod 755 "$stage/init"

# Module closure in load order, computed by the host's kmod for the guest's
# kernel (works even when the host runs another kernel). virtio_pci is a
# module in Debian's kernel, and 9p needs netfs + fscache: --show-depends
# knows this, so no list is written by hand.
: >"$stage/modules.order"
for m in virtio_pci 9pnet_virtio 9p; do
  modprobe -S "$kv" --show-depends "$m" || { echo "make-initramfs: modprobe cannot resolve $m for $kv" >&2; exit 1; }
done | awk '$1=="insmod"{print $2}' | awk '!seen[$0]++' | while read -r ko; do
  name=$(basename "$ko")
  case "$name" in   # busybox insmod wants plain ELF: decompress at build time
    *.ko)     cp "$ko" "$stage/lib/modules/$name" ;;
    *.ko.xz)  name=${name%.xz};  xz -dc "$ko" >"$stage/lib/modules/$name" ;;
    *.ko.zst) name=${name%.zst}; zstd -qdc "$ko" >"$stage/lib/modules/$name" ;;
    *.ko.gz)  name=${name%.gz};  gzip -dc "$ko" >"$stage/lib/modules/$name" ;;
    *) echo "make-initramfs: unknown module format $ko" >&2; exit 1 ;;
  esac
  echo "/lib/modules/$name" >>"$stage/modules.order"
done
[[ -s "$stage/modules.order" ]] || { echo "make-initramfs: no modules found for $kv" >&2; exit 1; }

(cd "$stage" && find . | cpio -o -H newc --quiet | gzip -1) >"$out.tmp"
mv "$out.tmp" "$out"
