#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# What lands where: `cmake --install` into a scratch root (prefix /usr) and
# the CPack .deb unpacked into another. Binaries in /usr/bin, the unit in
# /lib/systemd/system pointing at them, the default config as
# /etc/followd/followd.toml (a conffile; an edited one survives re-install),
# maintainer scripts that enable the service on install and stop it on removal.
set -u
build=$1 source=$2
scratch=$(mktemp -d); trap 'rm -rf "$scratch"' EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

# --- cmake --install, prefix /usr, into DESTDIR
root=$scratch/install
DESTDIR=$root cmake --install "$build" --prefix /usr >"$scratch/install.log" 2>&1 \
  || { cat "$scratch/install.log"; exit 1; }
check "install: /usr/bin/followd" "[[ -x $root/usr/bin/followd ]]"
check "install: /usr/bin/followctl" "[[ -x $root/usr/bin/followctl ]]"
check "install: unit in /lib/systemd/system" "[[ -f $root/lib/systemd/system/followd.service ]]"
check "install: unit runs /usr/bin/followd with /etc/followd/followd.toml" \
  "grep -qx 'ExecStart=/usr/bin/followd run --config /etc/followd/followd.toml' $root/lib/systemd/system/followd.service"
check "install: default config is config/followd.toml" "cmp -s $root/etc/followd/followd.toml $source/config/followd.toml"
check "install: sim config shipped" "[[ -f $root/usr/share/followd/followd-sim.toml ]]"
check "install: sysusers entry" "grep -q '^u followd' $root/usr/lib/sysusers.d/followd.conf"
echo "# edited by the operator" >>"$root/etc/followd/followd.toml"
DESTDIR=$root cmake --install "$build" --prefix /usr >"$scratch/install2.log" 2>&1
check "re-install keeps an edited config" "grep -q 'edited by the operator' $root/etc/followd/followd.toml"
check "re-install puts new defaults beside it" "cmp -s $root/etc/followd/followd.toml.dist $source/config/followd.toml"

# --- the .deb
(cd "$build" && cpack -G DEB -B "$scratch/deb" >"$scratch/cpack.log" 2>&1) || { cat "$scratch/cpack.log"; exit 1; }
deb=$(ls "$scratch"/deb/followd_*.deb 2>/dev/null | head -1)
check "cpack built a .deb" "[[ -n '$deb' && -f '$deb' ]]"
[[ -n $deb ]] || exit 1
pkg=$scratch/pkg ctl=$scratch/ctl
dpkg-deb -x "$deb" "$pkg" && dpkg-deb -e "$deb" "$ctl"
check "deb: /usr/bin/followd" "[[ -x $pkg/usr/bin/followd ]]"
check "deb: /usr/bin/followctl" "[[ -x $pkg/usr/bin/followctl ]]"
check "deb: unit runs /usr/bin/followd" \
  "grep -qx 'ExecStart=/usr/bin/followd run --config /etc/followd/followd.toml' $pkg/lib/systemd/system/followd.service"
check "deb: /etc/followd/followd.toml" "cmp -s $pkg/etc/followd/followd.toml $source/config/followd.toml"
check "deb: nothing under /usr/etc or /usr/local" "[[ ! -e $pkg/usr/etc && ! -e $pkg/usr/local ]]"
check "deb: config is a conffile" "grep -qx /etc/followd/followd.toml $ctl/conffiles"
check "deb: depends on OpenCV (shlibdeps)" "grep -q '^Depends:.*libopencv' $ctl/control"
check "deb: depends on systemd" "grep -q '^Depends:.*systemd' $ctl/control"
check "deb: postinst enables the service" "grep -q 'deb-systemd-helper enable followd.service' $ctl/postinst"
check "deb: prerm stops the service on removal" "grep -q 'deb-systemd-invoke stop followd.service' $ctl/prerm"
check "deb: maintainer scripts are executable" "[[ -x $ctl/postinst && -x $ctl/prerm && -x $ctl/postrm ]]"
exit $fail
