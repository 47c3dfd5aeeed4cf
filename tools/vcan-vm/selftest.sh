#!/usr/bin/env bash
# selftest.sh: checks the VM harness itself (two boots, ~20 s after the first build):
#   exit-code relay, stdout/stderr kept apart, caller's cwd and environment, the
#   read-write share lands on the host, writes elsewhere are discarded, vcan0 is a
#   real CAN interface with the CAN protocols loaded, and the timeout gives 124.
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
RUN=$HERE/run-in-vm.sh
T=$(mktemp -d -t crane-vm-selftest.XXXXXX)
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "  ok   $1"; else echo "  FAIL $1"; fail=1; fi; }

cd "$T"
marker=/var/tmp/crane-vm-selftest-$$
SELFTEST_VALUE='a b$c' "$RUN" bash -c '
  echo "to-stdout"; echo "to-stderr" >&2
  echo "$SELFTEST_VALUE" > env.txt; pwd > cwd.txt
  echo discarded > '"$marker"'
  cat /sys/class/net/vcan0/type > type.txt
  candump -n1 vcan0 > dump.txt & sleep 0.5; cansend vcan0 123#C0FFEE; wait
  exit 7' >"$T/out" 2>"$T/err"
rc=$?
check "exit code relayed (7)" '[ $rc = 7 ]'
check "stdout relayed" 'grep -qx to-stdout "$T/out"'
check "stderr relayed separately" 'grep -qx to-stderr "$T/err" && ! grep -q to-stderr "$T/out"'
check "environment passed (quoting intact)" '[ "$(cat "$T/env.txt" 2>/dev/null)" = "a b\$c" ]'
check "runs in the caller directory" '[ "$(cat "$T/cwd.txt" 2>/dev/null)" = "$(pwd -P)" ]'
check "writes outside the share discarded" '[ ! -e "$marker" ]'
check "vcan0 is ARPHRD_CAN (280)" '[ "$(cat "$T/type.txt" 2>/dev/null)" = 280 ]'
check "CAN frame through vcan0 (can-utils)" 'grep -q "123 *\[3\] *C0 FF EE" "$T/dump.txt"'

CRANE_VCAN_VM_TIMEOUT=2 "$RUN" sleep 600 >/dev/null 2>&1
rc=$?
check "timeout gives 124" '[ $rc = 124 ]'
[ $fail = 0 ] && echo "vcan-vm selftest: passed" || echo "vcan-vm selftest: FAILED"
exit $fail
