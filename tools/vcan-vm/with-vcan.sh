#!/bin/bash
# with-vcan.sh CMD [ARGS...]: run CMD where a real vcan0 exists.
#
# If this host's kernel can create a vcan interface (modprobe vcan; ip link add),
# vcan0 is created (or reused) on the host and CMD runs directly. Otherwise CMD runs
# in the QEMU VM of run-in-vm.sh. CRANE_VCAN=host|vm forces one or the other.
# CMD sees VCAN_MODE=host|vm. Exit code: CMD's (VM: see run-in-vm.sh).
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
[ $# -ge 1 ] || { echo "usage: $0 CMD [ARGS...]" >&2; exit 2; }

host_vcan() {
  [ -d /sys/class/net/vcan0 ] && { ip link set up vcan0 2>/dev/null; return $?; }
  modprobe vcan 2>/dev/null || true
  ip link add dev vcan0 type vcan 2>/dev/null && ip link set up vcan0 2>/dev/null
}

mode=${CRANE_VCAN:-auto}
if [ "$mode" = auto ]; then
  if host_vcan; then mode=host; else mode=vm; fi
elif [ "$mode" = host ]; then
  host_vcan || { echo "with-vcan: CRANE_VCAN=host but vcan0 cannot be created here" >&2; exit 125; }
fi
echo "with-vcan: using $mode vcan0" >&2
export VCAN_MODE=$mode
if [ "$mode" = host ]; then
  "$@"
else
  exec "$HERE/run-in-vm.sh" "$@"
fi
