#!/bin/sh
# /init of the vcan VM initramfs (busybox only).
# 1. loads virtio/9p/overlay and the CAN modules (can, can_raw, can_bcm, vcan, ...);
# 2. mounts the HOST root over virtio-9p read-only, with a tmpfs overlay on top so
#    programs may write (those writes vanish at power-off);
# 3. mounts the read-write shares listed in /scratch/mounts ("TAG PATH" lines);
# 4. chroots into the host root and runs /scratch/job.sh with the host's bash;
# 5. writes the exit code as /scratch/rc (temp name + rename: the host never reads
#    a half-written file) and powers off.
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
say() { echo "crane-vcan-vm-init: $*" > /dev/console; }
die() { say "FATAL: $*"; sync; poweroff -f; sleep 5; }
for m in virtio_pci 9pnet_virtio 9p overlay can can_raw can_bcm can_gw vcan vxcan; do
  modprobe "$m" || say "modprobe $m failed"
done
O=trans=virtio,version=9p2000.L,msize=512000
mount -t 9p -o "$O" scratch /scratch || die "mount scratch"
mount -t 9p -o "$O,ro,cache=loose" hostroot /lower || die "mount hostroot"
mount -t tmpfs -o size=50% tmpfs /upper
mkdir -p /upper/u /upper/w
if ! mount -t overlay overlay -o lowerdir=/lower,upperdir=/upper/u,workdir=/upper/w /newroot; then
  say "overlay failed, using the read-only host root"
  mount -o bind /lower /newroot
fi
if [ -f /scratch/mounts ]; then
  while read -r tag path; do
    [ -n "$tag" ] || continue
    mkdir -p "/newroot$path" 2>/dev/null
    mount -t 9p -o "$O" "$tag" "/newroot$path" || say "mount $tag on $path failed"
  done < /scratch/mounts
fi
R=/newroot
mount -t proc proc $R/proc
mount -t sysfs sys $R/sys
mount -t devtmpfs dev $R/dev
mkdir -p $R/dev/pts $R/dev/shm
mount -t devpts devpts $R/dev/pts
mount -t tmpfs tmpfs $R/dev/shm
mount -t tmpfs tmpfs $R/run
chroot $R /bin/bash -c "$(cat /scratch/job.sh)" </dev/null >/scratch/stdout 2>/scratch/stderr
rc=$?
echo "$rc" > /scratch/rc.tmp
sync
mv /scratch/rc.tmp /scratch/rc
sync
umount /scratch
poweroff -f
sleep 10
