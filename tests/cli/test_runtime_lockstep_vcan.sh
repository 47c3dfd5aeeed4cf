#!/usr/bin/env bash
# crane-runtime in lock-step on a real, silent vcan0 (no drives answer): every cycle's wait for
# its feedback set times out and is counted, every required frame is counted missing, an operator
# start without a measured start point is rejected, and a SIGTERM during such waits still ends the
# run after the stop ramp instead of stretching it.
# Needs a private bus: the VM's vcan0 (VCAN_VM=1) or CRANE_TEST_VCAN; otherwise exit 77 (skipped).
# A ctest test labelled vcan (tests/CMakeLists.txt): tools/coverage.sh runs it inside the TCG VM
# with `ctest -L vcan` (on a host without a private bus it exits 77, skipped), so no Python: every
# process is slow there.
#   test_runtime_lockstep_vcan.sh CRANE_RUNTIME CONFIG_DIR
set -u
RT=$1
CONF=$(cd "$2" && pwd)
IF=${CRANE_TEST_VCAN:-}
if [ -z "$IF" ]; then
  [ -n "${VCAN_VM:-}" ] || { echo "runtime lockstep vcan: skipped (no private vcan bus)"; exit 77; }
  IF=vcan0
fi
pass=0
fail=0
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; echo "  stderr: $(head -c 600 "$T/err")"; }
num() { grep -o "\"$2\": [0-9]*" "$1" | grep -o '[0-9]*$'; }
str() { grep -o "\"$2\": \"[A-Za-z_]*\"" "$1" | sed 's/.*: "\(.*\)"/\1/'; }

sed -e "s|^crane = crane.ini|crane = $CONF/crane.ini|" -e 's|^rt_priority = 80|rt_priority = 0|' \
    -e 's|^lockstep_timeout = 1.0|lockstep_timeout = 0.05|' -e "s|^interface = vcan0|interface = $IF|" \
    "$CONF/runtime.ini" >"$T/rt.ini"
grep -q '^lockstep_timeout = 0.05' "$T/rt.ini" || { echo "FAIL: could not derive the configuration"; exit 1; }

# 1. 30 cycles, nobody answers: 29 waits time out (the last cycle does not wait), the bridge's
#    three required feedback frames (trolley, hoist, rope angle) are missing in each of them
echo "5 start 0 0 0" >"$T/start.cmd"
"$RT" --config "$T/rt.ini" --timebase lockstep --no-lcm --cycles 30 --commands "$T/start.cmd" \
  --stats-json "$T/a.json" >"$T/out" 2>"$T/err"
rc=$?
if [ $rc -eq 0 ] && [ -s "$T/a.json" ]; then
  [ "$(num "$T/a.json" cycles)" = 30 ] && ok || bad "cycles: $(cat "$T/a.json")"
  [ "$(num "$T/a.json" lockstep_timeouts)" = 29 ] && ok || bad "29 lock-step timeouts: $(cat "$T/a.json")"
  [ "$(num "$T/a.json" missing)" = 90 ] && ok || bad "3 x 30 missing frames: $(cat "$T/a.json")"
  [ "$(str "$T/a.json" final_phase)" = WAIT_HANDOVER ] && ok || bad "no automatic cycle: $(cat "$T/a.json")"
  [ "$(num "$T/a.json" rx_frames)" = 0 ] && ok || bad "nothing received: $(cat "$T/a.json")"
  n_tx=$(num "$T/a.json" tx_frames)
  [ "${n_tx:-0}" -ge 30 ] && [ "$(num "$T/a.json" tx_errors)" = 0 ] && ok || bad "a SYNC per cycle sent: $(cat "$T/a.json")"
  grep -qF "cycle 5: [rejected] WAIT_HANDOVER -> WAIT_HANDOVER" "$T/err" && ok || bad "the start is rejected"
else
  bad "lock-step run on $IF: rc=$rc"
fi

# 2. SIGTERM while every wait times out (here after the configured 1 s): the pending wait ends,
#    then each of the 122 stop cycles (2 ramp + brake + 2) waits one 10 ms period, not the 1 s
#    timeout, which would take over two minutes. The bound is loose on purpose: no timing verdicts
#    in the slow VM, only this factor-of-100 difference.
sed -e 's|^lockstep_timeout = 0.05|lockstep_timeout = 1.0|' "$T/rt.ini" >"$T/rt1.ini"
echo "1 start 0 0 0" >"$T/start1.cmd"
"$RT" --config "$T/rt1.ini" --timebase lockstep --no-lcm --commands "$T/start1.cmd" --stats-json "$T/b.json" \
  >"$T/out" 2>"$T/err" &
pid=$!
# signal once the loop runs: the (rejected) start at cycle 1 is logged
for _ in $(seq 1 600); do grep -qF "cycle 1:" "$T/err" && break; sleep 0.1; done
t0=$(date +%s)
kill -TERM $pid
wait $pid
rc=$?
t1=$(date +%s)
if [ $rc -eq 0 ] && grep -qF "signal: safe stop, then exit" "$T/err" && [ $((t1 - t0)) -lt 60 ]; then ok
else bad "SIGTERM in lock-step: rc=$rc after $((t1 - t0)) s"; fi
[ "$(str "$T/b.json" final_phase)" = SAFE_STOP ] && [ "$(str "$T/b.json" cause)" = operator_stop ] && ok ||
  bad "safe stop on the signal: $(cat "$T/b.json")"

echo "runtime lockstep vcan ($IF): $pass passed, $fail failed"
[ $fail -eq 0 ]
