#!/bin/bash
# build-guest.sh: build the vcan VM's kernel and initramfs from Debian packages.
#
# Output in $CRANE_VCAN_VM_DIR (default ~/.cache/crane-vcan-vm):
#   vmlinux            uncompressed kernel (QEMU boots it via PVH, no in-guest xz)
#   initramfs.cpio.gz  busybox + the CAN/9p/overlay modules + guest-init.sh as /init
#   stamp              what the two were built from (kernel version + script hashes)
#
# Idempotent: does nothing when the stamp matches. Rebuilds when guest-init.sh, this
# script or the kernel version changes (content hashes, not mtimes: a fresh clone
# has arbitrary mtimes). Concurrent callers serialise on a lock; results are
# installed by rename, so a half-built guest is never booted.
#
# Needs: apt-get with a reachable Debian mirror (the kernel package is only
# downloaded and unpacked, never installed), busybox-static, python3, gzip.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=${CRANE_VCAN_VM_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/crane-vcan-vm}
mkdir -p "$OUT"
exec 9>"$OUT/.lock"
flock 9

log() { echo "vcan-vm build: $*" >&2; }

BB=$(command -v busybox || true)
if [ -z "$BB" ] || ! "$BB" --list | grep -x depmod >/dev/null || ldd "$BB" >/dev/null 2>&1; then
  log "need a static busybox with depmod/modprobe (apt-get install busybox-static)"; exit 1
fi

# Which kernel: the one the metapackage currently points at. Fall back to a cached
# .deb when the apt lists are missing (offline rebuild of a changed init script).
resolve() { apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}'; }
KPKG=$(resolve)
if [ -z "$KPKG" ] && [ "$(id -u)" = 0 ] && ! ls "$OUT"/linux-image-*_amd64.deb >/dev/null 2>&1; then
  log "apt lists do not know linux-image-amd64: apt-get update"
  apt-get update -qq >&2 || true
  KPKG=$(resolve)
fi
if [ -z "$KPKG" ]; then
  deb=$(ls "$OUT"/linux-image-*_amd64.deb 2>/dev/null | tail -n1 || true)
  [ -n "$deb" ] || { log "cannot resolve linux-image-amd64 (run apt-get update)"; exit 1; }
  KPKG=$(basename "$deb"); KPKG=${KPKG%%_*}
fi
KVER=${KPKG#linux-image-}
want="$KVER $(cat "$HERE/guest-init.sh" "$0" | sha256sum | cut -c1-16)"
if [ -f "$OUT/stamp" ] && [ "$(cat "$OUT/stamp")" = "$want" ] &&
   [ -f "$OUT/vmlinux" ] && [ -f "$OUT/initramfs.cpio.gz" ]; then
  exit 0
fi
log "building guest for kernel $KVER in $OUT (first use: downloads ~71 MB)"

W=$(mktemp -d "$OUT/work.XXXXXX")
trap 'rm -rf "$W"' EXIT
cd "$OUT"
if ! ls "${KPKG}"_*.deb >/dev/null 2>&1; then
  rm -f linux-image-*_amd64.deb            # keep only the current kernel package
  # apt-get download verifies the package against the signed Release/Packages index.
  (cd "$W" && apt-get download -q "$KPKG" 2>&1 | grep -v -e unsandboxed -e '^Get:' >&2 || true)
  mv "$W"/"${KPKG}"_*.deb "$OUT"/ || { log "download of $KPKG failed"; exit 1; }
fi
DEB=$(ls "$OUT"/"${KPKG}"_*.deb | tail -n1)

K=$W/kpkg
mkdir -p "$K"
# Only /boot and the module tree are needed; skip docs.
dpkg-deb --fsys-tarfile "$DEB" | tar -x -C "$K" --wildcards './boot/vmlinuz-*' './lib/modules/*'
python3 "$HERE/extract-vmlinux.py" "$K/boot/vmlinuz-$KVER" "$W/vmlinux" >&2
MODSRC=$K/lib/modules/$KVER
[ -f "$MODSRC/modules.dep" ] || "$BB" depmod -b "$K" "$KVER"

I=$W/initrd
mkdir -p "$I"/{bin,proc,sys,dev,newroot,lower,upper,scratch,lib/modules/"$KVER"}
cp "$BB" "$I/bin/busybox"
for a in $("$BB" --list); do
  [ "$a" = busybox ] || ln -s busybox "$I/bin/$a"
done
WANT="virtio_pci 9pnet_virtio 9p overlay can can-raw can-bcm can-gw vcan vxcan"
need=""
for m in $WANT; do
  line=$(grep -E "/$m\.ko(\.xz)?:" "$MODSRC/modules.dep") || { log "module $m not in $KVER"; exit 1; }
  need="$need ${line%%:*} ${line#*:}"
done
for f in $(echo $need | tr ' ' '\n' | sort -u); do
  mkdir -p "$I/lib/modules/$KVER/$(dirname "$f")"
  cp "$MODSRC/$f" "$I/lib/modules/$KVER/$f"
done
cp "$MODSRC"/modules.builtin* "$MODSRC/modules.order" "$I/lib/modules/$KVER/"
"$BB" depmod -b "$I" "$KVER"
cp "$HERE/guest-init.sh" "$I/init"
chmod 0755 "$I/init"
(cd "$I" && find . | "$BB" cpio -o -H newc 2>/dev/null | gzip -1) > "$W/initramfs.cpio.gz"

mv -f "$W/vmlinux" "$OUT/vmlinux"
mv -f "$W/initramfs.cpio.gz" "$OUT/initramfs.cpio.gz"
echo "$want" > "$OUT/stamp.tmp" && mv -f "$OUT/stamp.tmp" "$OUT/stamp"
log "kernel $KVER, initramfs $(du -h "$OUT/initramfs.cpio.gz" | cut -f1), $(echo $need | tr ' ' '\n' | sort -u | wc -l) modules"
