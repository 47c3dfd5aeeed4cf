#!/bin/bash
# run-in-vm.sh CMD [ARGS...]: run CMD in a throw-away QEMU VM that has vcan0.
#
# The guest is Debian's own kernel with a busybox initramfs (built on first use by
# build-guest.sh). Its root file system is the HOST root over virtio-9p, read-only
# with a RAM overlay, so CMD runs the host's binaries unchanged (python, can-utils,
# freshly built C programs). vcan0 is up before CMD starts; CMD runs in the
# caller's directory with the caller's environment (plus VCAN_VM=1).
#
# Read-write shares: $CRANE_VCAN_VM_RW (colon-separated directories, default the
# current directory). Files written there land on the host; every other write in
# the guest is discarded at power-off.
#
# Output: CMD's stdout/stderr are streamed while it runs.
# Exit code: CMD's; 124 on timeout; 125 if the VM failed before CMD reported one
#   (the guest console is printed to stderr then).
# Env: CRANE_VCAN_VM_DIR   guest cache (default ~/.cache/crane-vcan-vm)
#      CRANE_VCAN_VM_TIMEOUT seconds (default 900)   CRANE_VCAN_VM_MEM MiB (1024)
#      CRANE_VCAN_VM_SMP (2)   CRANE_VCAN_VM_KVM=0|1|auto (0: nested KVM is broken on
#      the reference hosts, TCG works)   CRANE_VCAN_VM_DEBUG=1 prints the console.
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
VMDIR=${CRANE_VCAN_VM_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/crane-vcan-vm}
export CRANE_VCAN_VM_DIR=$VMDIR
[ $# -ge 1 ] || { echo "usage: $0 CMD [ARGS...]" >&2; exit 2; }
command -v qemu-system-x86_64 >/dev/null ||
  { echo "vcan-vm: qemu-system-x86_64 missing (apt-get install qemu-system-x86)" >&2; exit 125; }
"$HERE/build-guest.sh" || { echo "vcan-vm: guest build failed" >&2; exit 125; }

S=$(mktemp -d -t crane-vcanvm.XXXXXX)
TAILS=
QPID=
# On any exit (also Ctrl-C or SIGTERM from a CI timeout) stop our own children.
cleanup() {
  [ -n "$QPID" ] && kill "$QPID" 2>/dev/null
  [ -n "$TAILS" ] && kill $TAILS 2>/dev/null
  rm -rf "$S"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
: > "$S/stdout"; : > "$S/stderr"

# Job script: runs under the host's bash inside the chroot.
{
  echo 'set +e'
  while IFS= read -r -d '' kv; do          # caller's environment, valid names only
    n=${kv%%=*}; v=${kv#*=}
    [[ $n =~ ^[A-Za-z_][A-Za-z0-9_]*$ ]] || continue
    case $n in PWD|OLDPWD|SHLVL|_|BASH_*|BASHOPTS|SHELLOPTS|EUID|UID|PPID|TERM) continue;; esac
    printf 'export %s=%q\n' "$n" "$v"
  done < <(env -0)
  echo 'export VCAN_VM=1'
  echo 'ip link set lo up'
  echo 'ip link add dev vcan0 type vcan && ip link set up vcan0 ||'
  echo '  { echo "vcan-vm: vcan0 setup failed" >&2; exit 125; }'
  printf 'cd %q || exit 125\n' "$PWD"
  printf 'exec'; printf ' %q' "$@"; echo
} > "$S/job.sh"

SHARES=(-fsdev "local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap"
        -device virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot
        -fsdev "local,id=scratch,path=$S,security_model=none,multidevs=remap"
        -device virtio-9p-pci,fsdev=scratch,mount_tag=scratch)
: > "$S/mounts"
i=0
IFS=: read -r -a RW <<< "${CRANE_VCAN_VM_RW:-$PWD}"
for d in "${RW[@]}"; do
  [ -n "$d" ] || continue
  d=$(cd "$d" 2>/dev/null && pwd -P) || { echo "vcan-vm: no such directory: $d" >&2; exit 125; }
  [ "$d" = / ] && { echo "vcan-vm: refusing to share / read-write" >&2; exit 125; }
  SHARES+=(-fsdev "local,id=rw$i,path=$d,security_model=none,multidevs=remap"
           -device "virtio-9p-pci,fsdev=rw$i,mount_tag=rw$i")
  echo "rw$i $d" >> "$S/mounts"
  i=$((i+1))
done

ACCEL=(-accel tcg -cpu max)
case ${CRANE_VCAN_VM_KVM:-0} in
  1) ACCEL=(-accel kvm -cpu host) ;;
  auto) [ -r /dev/kvm ] && [ -w /dev/kvm ] && ACCEL=(-accel kvm -cpu host) ;;
esac

tail -n +1 -s 0.1 -f "$S/stdout" & TAILS="$!"
tail -n +1 -s 0.1 -f "$S/stderr" >&2 & TAILS="$TAILS $!"

# No network device at all: the guest has only lo and vcan0.
timeout -k 5 "${CRANE_VCAN_VM_TIMEOUT:-900}" qemu-system-x86_64 \
  -M pc "${ACCEL[@]}" -m "${CRANE_VCAN_VM_MEM:-1024}" -smp "${CRANE_VCAN_VM_SMP:-2}" \
  -nodefaults -no-user-config -display none -no-reboot -nic none \
  -serial "file:$S/console.log" \
  -kernel "$VMDIR/vmlinux" -initrd "$VMDIR/initramfs.cpio.gz" \
  -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init" \
  "${SHARES[@]}" </dev/null >"$S/qemu.log" 2>&1 &
QPID=$!
wait "$QPID"
qrc=$?
QPID=
sleep 0.3                                   # let tail print the last chunk
kill $TAILS 2>/dev/null; wait $TAILS 2>/dev/null; TAILS=
if [ "${CRANE_VCAN_VM_DEBUG:-0}" = 1 ]; then
  echo "----- vcan-vm console -----" >&2; cat "$S/console.log" "$S/qemu.log" >&2
fi
if [ -f "$S/rc" ]; then
  rc=$(cat "$S/rc")
  [[ $rc =~ ^[0-9]+$ ]] && exit "$rc"
fi
echo "vcan-vm: no exit code from the guest (qemu rc=$qrc)" >&2
cat "$S/console.log" "$S/qemu.log" >&2
[ "$qrc" = 124 ] && exit 124
exit 125
