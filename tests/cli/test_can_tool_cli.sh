#!/usr/bin/env bash
# crane-can-tool's command line: --help on stdout (exit 0) describing every subcommand and every
# signal of the DBC; each usage error exits 2 with one stderr line naming the offending argument;
# a missing interface says which and how to get one (exit 1).
# Usage: test_can_tool_cli.sh TOOL DBC
set -u
TOOL=$1
DBC=$2
pass=0
fail=0
out=$(mktemp); err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect RC "needle in stderr" args...: exit status RC, nothing on stdout, one stderr line with needle
expect() {
  local want=$1 needle=$2; shift 2
  "$TOOL" "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -eq "$want" ] && [ ! -s "$out" ] && [ "$(wc -l <"$err")" -eq 1 ] && grep -qF -- "$needle" "$err"; then
    ok
  else
    bad "crane-can-tool $* -> rc=$rc stdout=$(wc -c <"$out")B stderr=$(cat "$err") (wanted rc $want, '$needle')"
  fi
}

# --help: stdout, exit 0, nothing on stderr
if "$TOOL" --help >"$out" 2>"$err" && [ ! -s "$err" ]; then ok; else bad "--help did not exit 0 silently on stderr"; fi
for sub in "send IFACE MESSAGE" "recv IFACE" "--count N" "--period-ms P" "--timeout-ms T" "--filter ID" \
           "encode MESSAGE" "decode ID#HEX" "list"; do
  grep -qF -- "$sub" "$out" && ok || bad "--help does not describe '$sub'"
done
# every message and every value signal of the DBC (E2E bytes excluded), read from the DBC itself
for msg in $(awk '/^BO_ /{sub(":", "", $3); print $3}' "$DBC"); do
  grep -qE "^  $msg +0x" "$out" && ok || bad "--help does not list message $msg"
done
for sig in $(awk '/^ SG_ /{print $2}' "$DBC" | sort -u | grep -v '^E2e'); do
  grep -qE "[ ]$sig\[" "$out" && ok || bad "--help does not list signal $sig"
done
"$TOOL" help >/dev/null 2>&1 && ok || bad "'help' did not exit 0"

expect 2 "missing COMMAND"
expect 2 "unknown command frobnicate" frobnicate
expect 2 "unknown option --frob" --frob
expect 2 "unknown option --bogus" encode Command --bogus
expect 2 "unknown option --period-ms" encode Command --period-ms 5
expect 2 "unknown message NoSuch" encode NoSuch
expect 2 "missing MESSAGE" encode
expect 2 "Command has no signal 'Bogus'" encode Command Bogus=1
expect 2 "Command.Mode: 'abc' is not a number" encode Command Mode=abc
expect 2 "expected Signal=value, got Mode" encode Command Mode
expect 2 "--count: 'x' is not an integer" encode Command --count x
expect 2 "missing value of --count" encode Command --count
expect 2 "recv: missing IFACE" recv
expect 2 "unknown option --bogus" recv vcan0 --bogus 1
expect 2 "--timeout-ms: '-5' is not an integer" recv vcan0 --timeout-ms -5
expect 2 "--filter: '0x800' is not an integer in [0, 2047]" recv vcan0 --filter 0x800
expect 2 "unknown message NoSuch" send vcan0 NoSuch
expect 2 "decode: expected ID#HEX" decode 12Z
expect 2 "decode: not a hex byte string: 182#0G" decode 182#0G

# a missing interface: named, with the ways to get one
for cmd in "recv craneNoSuch0 --timeout-ms 1" "send craneNoSuch0 Sync" \
           "send craneNoSuch0 OperatorCommand Kind=3 EndPoint=0 StartX=0 StartZ=0"; do
  # shellcheck disable=SC2086
  "$TOOL" $cmd >"$out" 2>"$err"
  rc=$?
  if [ $rc -eq 1 ] && grep -qF "'craneNoSuch0'" "$err" && grep -qF "ip link add dev craneNoSuch0 type vcan" "$err" &&
     grep -qF "modprobe vcan" "$err" && grep -qF "tools/vcan-vm/with-vcan.sh" "$err" && ! grep -q "errno" "$err"; then
    ok
  else
    bad "crane-can-tool $cmd -> rc=$rc stderr=$(cat "$err")"
  fi
done
expect 1 "is longer than 15 characters" recv an_interface_name_too_long

# good input still works: a range error names the signal, a valid frame encodes
"$TOOL" encode TrolleySetpoint Force=1e9 >"$out" 2>"$err"
[ $? -eq 1 ] && grep -qF "ERROR CRANE_CAN_ERR_RANGE TrolleySetpoint.Force" "$out" && ok || bad "range error not named"
"$TOOL" encode Sync SyncCounter=7 >"$out" 2>"$err" && [ "$(cat "$out")" = "080#07" ] && ok || bad "Sync encode"

# the operator panel's OperatorCommand (node 7, 0x187): a start with its start point round-trips
# through decode with E2E OK; each of N frames takes the next counter (a new command each, a
# repeat would keep it); an unknown Kind and a start point outside the DBC range are refused
frame=$("$TOOL" encode OperatorCommand Kind=1 EndPoint=2 StartX=12.345 StartZ=-0.678 2>"$err")
case $frame in 187\#????????????????) ok ;; *) bad "OperatorCommand encode: '$frame'" ;; esac
"$TOOL" decode "$frame" >"$out" 2>"$err"
if grep -qF '"msg":"OperatorCommand"' "$out" && grep -qF '"e2e":"OK"' "$out" && grep -qF '"Kind":1,' "$out" && grep -qF '"EndPoint":2,' "$out" &&
   grep -qE '"StartX":12\.34(4999|5000)' "$out" && grep -qE '"StartZ":-0\.67(7999|8000)' "$out"; then
  ok
else
  bad "OperatorCommand decode: $(cat "$out") $(cat "$err")"
fi
counters=$("$TOOL" encode OperatorCommand Kind=3 EndPoint=0 StartX=0 StartZ=0 --count 3 | cut -c8 | tr -d '\n')
[ "$counters" = "012" ] && ok || bad "OperatorCommand --count 3: counters '$counters', wanted 012"
"$TOOL" encode OperatorCommand Kind=4 >"$out" 2>"$err"
[ $? -eq 1 ] && grep -qF "ERROR CRANE_CAN_ERR_RANGE OperatorCommand.Kind" "$out" && ok || bad "OperatorCommand Kind=4 accepted"
"$TOOL" encode OperatorCommand Kind=1 StartX=1000.5 >"$out" 2>"$err"
[ $? -eq 1 ] && grep -qF "ERROR CRANE_CAN_ERR_RANGE OperatorCommand.StartX" "$out" && ok || bad "OperatorCommand StartX=1000.5 accepted"

echo "crane-can-tool CLI: $pass passed, $fail failed"
[ $fail -eq 0 ]
