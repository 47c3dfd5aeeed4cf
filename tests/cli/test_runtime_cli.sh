#!/usr/bin/env bash
# crane-runtime from the command line, on the in-process memory interface (no CAN, no network):
# usage and configuration errors (exit 2, the message naming the option or key and its range),
# run-time errors (exit 1), command scripts, stdin commands, the statistics and histogram files,
# both time bases, the safe stop on SIGTERM, and LCM telemetry on LCM's in-process memq://
# provider (never multicast).
#   test_runtime_cli.sh CRANE_RUNTIME CONFIG_DIR PYTHON
set -u
RT=$1
CONF=$(cd "$2" && pwd)
PY=$3
pass=0
fail=0
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
out=$T/stdout
err=$T/stderr
# Never LCM's multicast default: runs that want telemetry set memq:// themselves.
unset LCM_DEFAULT_URL

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; echo "  stderr: $(head -c 600 "$err")"; }

# A configuration derived from config/runtime.ini: the crane description by absolute path, no
# SCHED_FIFO (the machine is shared), then "key = value" overrides (first match of the key).
make_ini() {
  local f=$1; shift
  sed -e "s|^crane = crane.ini|crane = $CONF/crane.ini|" -e 's|^rt_priority = 80|rt_priority = 0|' \
    "$CONF/runtime.ini" >"$f"
  local kv
  for kv in "$@"; do
    local k=${kv%%=*} v=${kv#*=}
    sed -i "0,/^$k = /s|^$k = .*|$k = $v|" "$f"
  done
}
# These runs test the executive's files, commands and signals at fixed scans: they run without
# the load cell ([can] load_cell = off, [cycle] mass_source = configured), as the start's wait for
# the weighing would move every scripted start by a load-cell window. Section 7 tests the cell.
NOCELL=("load_cell=off" "mass_source=configured")
make_ini "$T/rt.ini" "${NOCELL[@]}"
# Real-time runs on a shared, loaded test machine overrun: these runs are about the executive's
# files and signals, not its timing, so consecutive overruns must not fault them.
make_ini "$T/rt-slack.ini" "overrun_fault_cycles=1000" "${NOCELL[@]}"

# jcheck FILE PYTHON-EXPRESSION-ON-d: a property of the statistics JSON
jcheck() {
  "$PY" -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if eval(sys.argv[2]) else 1)' "$1" "$2"
}

# expect_usage "needle" args...: exit 2, nothing on stdout, the needle and the usage text on stderr
expect_usage() {
  local needle=$1; shift
  "$RT" "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -eq 2 ] && [ ! -s "$out" ] && grep -qF -- "usage: crane-runtime --config FILE" "$err" &&
     grep -qF -- "$needle" "$err"; then ok; else bad "crane-runtime $* -> rc=$rc (wanted usage, '$needle')"; fi
}

expect_usage "--timebase realtime|lockstep"
expect_usage "unknown option --bogus" --bogus
expect_usage "unknown option extra" --config "$T/rt.ini" extra
expect_usage "--cycles needs a value" --config "$T/rt.ini" --cycles

# --help: stdout, exit 0, nothing on stderr; every option of the usage with its default, the exit codes
"$RT" --help >"$out" 2>"$err"
rc=$?
if [ $rc -eq 0 ] && [ ! -s "$err" ] && grep -qF "usage: crane-runtime --config FILE" "$out" &&
   grep -qF "exit status: 0 ok, 1 run-time error (CAN interface), 2 usage or configuration error" "$out"; then ok
else bad "--help -> rc=$rc"; fi
missing=""
for o in --config --check-config --interface --timebase --period --cycles --commands --stdin-commands --no-lcm \
         --stats-json --hist --peer-log --quiet --help --version; do
  line=$(grep -E "^  $o( |$)" "$out" || true)
  if [ -z "$line" ]; then missing="$missing $o"; continue; fi
  case $o in --help|--version|--config) ;; *) echo "$line$(grep -A1 -E "^  $o( |$)" "$out" | tail -1)" | grep -qF "[" || missing="$missing $o(no default)";; esac
done
if [ -z "$missing" ]; then ok; else bad "--help lacks:$missing"; fi
# --version: the project's version on stdout, exit 0
"$RT" --version >"$out" 2>"$err"
rc=$?
if [ $rc -eq 0 ] && [ ! -s "$err" ] && grep -qE "^crane-runtime [0-9]+\.[0-9]+\.[0-9]+$" "$out"; then ok
else bad "--version -> rc=$rc stdout=$(cat "$out")"; fi
expect_usage "start X0 Z0 IDX" --bogus
expect_usage "usage" --config
expect_usage "usage" --check-config
expect_usage "usage" --config "$T/rt.ini" --timebase foo
expect_usage "--period 0.5: allowed [0.001, 0.020] s" --config "$T/rt.ini" --period 0.5
expect_usage "--period 0.0005: allowed [0.001, 0.020] s" --config "$T/rt.ini" --period 0.0005
expect_usage "--period abc: allowed [0.001, 0.020] s" --config "$T/rt.ini" --period abc
expect_usage "--period nan: allowed" --config "$T/rt.ini" --period nan
expect_usage "usage" --config "$T/rt.ini" --cycles x
expect_usage "usage" --config "$T/rt.ini" --cycles 12x
expect_usage "usage" --config "$T/rt.ini" --cycles 99999999999999999999999

# expect_fail RC "needle" args...: that exit code, nothing on stdout, the needle on stderr
expect_fail() {
  local want=$1 needle=$2; shift 2
  "$RT" "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -eq "$want" ] && [ ! -s "$out" ] && grep -qF -- "$needle" "$err" &&
     ! grep -qF "usage:" "$err"; then ok; else bad "crane-runtime $* -> rc=$rc (wanted $want, '$needle')"; fi
}

# configuration errors name the file, line, key and range; more than 16 are summarised
make_ini "$T/period.ini" "period=0.5"
expect_fail 2 "period.ini:12: [runtime] period = 0.5 outside the allowed range [0.001, 0.02]" \
  --check-config --config "$T/period.ini"
expect_fail 2 "$T/none.ini: cannot open" --check-config --config "$T/none.ini"
{ cat "$T/rt.ini"; echo "[runtime]"; for k in $(seq 1 20); do echo "nokey$k = 1"; done; } >"$T/many.ini"
"$RT" --check-config --config "$T/many.ini" >"$out" 2>"$err"
rc=$?
if [ $rc -eq 2 ] && [ "$(wc -l <"$err")" -eq 17 ] && [ "$(grep -c 'unknown key nokey' "$err")" -eq 16 ] &&
   [ "$(tail -n 1 "$err")" = "crane-runtime: ... 4 more errors" ]; then ok; else
  bad "21 errors -> rc=$rc, $(wc -l <"$err") lines (wanted 16 errors and '... 4 more errors')"; fi

# --check-config on valid files: one line naming the machine, period, time base and interface
expect_check() {
  local needle=$1; shift
  "$RT" --check-config "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -eq 0 ] && [ ! -s "$err" ] && [ "$(wc -l <"$out")" -eq 1 ] && grep -qF -- "$needle" "$out"; then ok
  else bad "check-config $* -> rc=$rc stdout=$(cat "$out") (wanted '$needle')"; fi
}
expect_check "rt.ini: ok (bridge, period 0.0100 s, realtime, CAN vcan0)" --config "$T/rt.ini"
make_ini "$T/harbour.ini" "kind=harbour" "timebase=lockstep" "interface=can1"
expect_check "harbour.ini: ok (harbour, period 0.0100 s, lockstep, CAN can1)" --config "$T/harbour.ini"
# a period the file's ramp cannot follow: the loader names the inconsistency
make_ini "$T/fast.ini" "kind=harbour" "period=0.005"
expect_fail 2 "configuration: safety.ramp_cycles = 50 inconsistent; allowed [56, 10000]" --check-config --config "$T/fast.ini"

# run-time errors: exit 1 (CAN) or 2 (command script), before the first cycle
# --period overrides the file after it was checked: the program's own check names the field
expect_fail 2 "configuration: safety.ramp_cycles = 50, allowed [200, 10000]" \
  --config "$T/rt.ini" --interface memory --no-lcm --period 0.002 --cycles 5
expect_fail 1 "cannot open CAN interface nosuchcan0" --config "$T/rt.ini" --interface nosuchcan0 --no-lcm --cycles 5
expect_fail 2 "$T/nofile: cannot open" --config "$T/rt.ini" --interface memory --no-lcm --commands "$T/nofile"
printf '# a comment\n\n10 start 0 0 0\n20 jump\n' >"$T/bad.cmd"
expect_fail 2 "bad.cmd:4: expected 'CYCLE start X0 Z0 IDX|reset|stop' (at most 2048 lines)" \
  --config "$T/rt.ini" --interface memory --no-lcm --commands "$T/bad.cmd"
printf 'start 0 0 0\n' >"$T/nocycle.cmd"
expect_fail 2 "nocycle.cmd:1: expected" --config "$T/rt.ini" --interface memory --no-lcm --commands "$T/nocycle.cmd"
for k in $(seq 0 2048); do echo "$k stop"; done >"$T/long.cmd"   # CRANE_EXEC_SCRIPT_MAX + 1 lines
expect_fail 2 "long.cmd:2049: expected" --config "$T/rt.ini" --interface memory --no-lcm --commands "$T/long.cmd"

# run RUN-NAME args...: a run that must exit 0; its statistics in $T/RUN-NAME.json
run() {
  local name=$1; shift
  "$RT" --config "$T/rt-slack.ini" --interface memory --stats-json "$T/$name.json" "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -ne 0 ] || [ ! -s "$T/$name.json" ]; then bad "run $name: rc=$rc"; return 1; fi
  return 0
}
# expect_json RUN-NAME "python expression on d" "what it means"
expect_json() {
  if jcheck "$T/$1.json" "$2"; then ok; else bad "run $1: $3 ($2): $(cat "$T/$1.json")"; fi
}
expect_log() {
  if grep -qF -- "$2" "$err"; then ok; else bad "run $1: stderr lacks '$2'"; fi
}

# 1. a scripted cycle in lock-step: start, operator stop, reset, hand back, a rejected start
# HANDBACK after the reset lasts max(handback, brake delay + ramp) = 70 cycles: back at ~271
printf '5 start 0 0 1\n20 stop\n200 reset\n290 start 4 0 0\n' >"$T/cycle.cmd"
if run cycle --no-lcm --timebase lockstep --cycles 300 --commands "$T/cycle.cmd"; then
  expect_json cycle 'd["cycles"] == 300 and d["timebase"] == "lockstep"' "300 lock-step cycles"
  expect_json cycle 'd["final_phase"] == "WAIT_HANDOVER" and d["cause"] == "none"' "handed back after the reset"
  expect_json cycle 'd["lockstep_timeouts"] == 0 and d["overruns"] == 0 and d["missing"] == 0' "a clean run"
  expect_json cycle 'd["telemetry_published"] == 0 and d["events"] == 0' "--no-lcm publishes nothing"
  expect_log cycle "cycle 5: WAIT_HANDOVER -> TRANSFER_TO_HOPPER (none, detail 1) start"
  expect_log cycle "cycle 20: TRANSFER_TO_HOPPER -> SAFE_STOP (operator_stop"
  expect_log cycle "SAFE_STOP -> HANDBACK"
  expect_log cycle "HANDBACK -> WAIT_HANDOVER"
  expect_log cycle "cycle 290: [rejected] WAIT_HANDOVER -> WAIT_HANDOVER"
  expect_log cycle "crane-runtime: 300 cycles, phase WAIT_HANDOVER (cause none)"
fi

# 2. the same cycle with telemetry on memq://: one message per cycle, one event per phase change
#    and rejection, nothing failed
export LCM_DEFAULT_URL=memq://
if run lcm --timebase lockstep --cycles 300 --commands "$T/cycle.cmd" --quiet; then
  expect_json lcm 'd["telemetry_published"] == 300 and d["telemetry_failures"] == 0' "every cycle published"
  expect_json lcm 'd["events"] == 5' "4 phase changes + 1 rejection"
  expect_json lcm 'd["final_phase"] == "WAIT_HANDOVER"' "same program run as without LCM"
  if [ ! -s "$err" ]; then ok; else bad "run lcm: --quiet printed on stderr"; fi
fi
# LCM that cannot be opened: a warning, every publish counted as failed, control unaffected
export LCM_DEFAULT_URL=nosuchprovider://
if run nolcm --timebase lockstep --cycles 100 --commands "$T/cycle.cmd"; then
  expect_log nolcm "warning: LCM could not be opened; telemetry is counted as failed, control continues"
  expect_json nolcm 'd["telemetry_published"] == 100 and d["telemetry_failures"] == 100 + 2' \
    "100 telemetry + 2 event publishes failed"
  expect_json nolcm 'd["final_phase"] == "SAFE_STOP" and d["cause"] == "operator_stop"' "the program ran on"
fi
unset LCM_DEFAULT_URL

# 3. commands on stdin: a bad line is reported and ignored, an over-long line too, the start acts
{ echo "bogus 1"; head -c 300 /dev/zero | tr '\0' 'x'; echo; echo "start 0 0 2"; } >"$T/stdin.txt"
if run stdin --no-lcm --timebase lockstep --cycles 50 --stdin-commands <"$T/stdin.txt"; then
  expect_log stdin "stdin: ignored 'bogus 1' (start X0 Z0 IDX | reset | stop)"
  expect_log stdin "stdin: ignored 'xxxx"
  expect_log stdin "cycle 0: WAIT_HANDOVER -> TRANSFER_TO_HOPPER (none, detail 2) start"
  expect_json stdin 'd["final_phase"] == "TRANSFER_TO_HOPPER"' "started from stdin"
fi

# 4. real time with the latency histogram: one count per cycle, percentiles ordered
if run hist --no-lcm --timebase realtime --cycles 100 --hist "$T/hist.txt" --quiet; then
  expect_json hist 'd["cycles"] == 100 and d["timebase"] == "realtime" and d["period_s"] == 0.01' "100 cycles of 10 ms"
  expect_json hist 'd["wake_p50_us"] <= d["wake_p99_us"] <= d["wake_p999_us"] <= d["wake_max_us"] + 1' \
    "ordered percentiles"
  if "$PY" - "$T/hist.txt" <<'EOF'; then ok; else bad "hist.txt: not 'us count' lines summing to 100"; fi
import sys
rows = [tuple(map(int, l.split())) for l in open(sys.argv[1])]
bins = [b for b, _ in rows]
sys.exit(0 if rows and sum(c for _, c in rows) == 100 and bins == sorted(set(bins)) and min(c for _, c in rows) > 0 else 1)
EOF
fi

# 5. unwritable statistics and histogram paths are reported; the run itself succeeds
"$RT" --config "$T/rt.ini" --interface memory --no-lcm --timebase lockstep --cycles 3 --quiet \
  --stats-json "$T/no/such/dir/s.json" --hist "$T/no/such/dir/h.txt" >"$out" 2>"$err"
rc=$?
if [ $rc -eq 0 ] && grep -qF "s.json: cannot write statistics" "$err" && grep -qF "h.txt: cannot write the histogram" "$err"
then ok; else bad "unwritable outputs -> rc=$rc"; fi

# 6. SIGTERM: safe stop (ramp and brake), then exit 0 with the statistics written
printf "5 start 0 0 0\n" >"$T/start.cmd"
"$RT" --config "$T/rt-slack.ini" --interface memory --no-lcm --timebase realtime --commands "$T/start.cmd" \
  --stats-json "$T/sig.json" >"$out" 2>"$err" &
pid=$!
# signal once the loop runs (its handlers are installed before the first cycle): the start at
# cycle 5 is logged; a slow start-up (qemu-user, sanitizers) must not meet the default action
for _ in $(seq 1 300); do grep -qF "cycle 5:" "$err" && break; sleep 0.1; done
sleep 0.5
kill -TERM $pid
wait $pid
rc=$?
if [ $rc -eq 0 ] && grep -qF "signal: safe stop, then exit" "$err"; then ok; else bad "SIGTERM -> rc=$rc"; fi
# stop_needed = 2 ramp + brake + 2 = 122 cycles of the default configuration after the signal
expect_json sig 'd["final_phase"] == "SAFE_STOP" and d["cause"] == "operator_stop"' "safe stop on the signal"
expect_json sig 'd["cycles"] >= 122' "the stop ran its ramp and brake cycles"

# 7. the memory peer's load cell: [can] load_cell = required with [cycle] mass_source = measured.
#    A start before one load-cell window at rest waits for the estimate ([cycle] load_wait) and
#    starts the scan the window is full; with load_wait = 0 it is refused at once, naming the
#    window. A whole automatic cycle runs on the measured masses (the return planned with the empty
#    grab's estimate at the dwell's end).
make_ini "$T/rt-load.ini" "overrun_fault_cycles=1000" "load_cell=required" "mass_source=measured"
printf '5 start 0 0 1\n' >"$T/load.cmd"
if "$RT" --config "$T/rt-load.ini" --interface memory --no-lcm --timebase lockstep --cycles 5000 \
     --commands "$T/load.cmd" --stats-json "$T/load.json" >"$out" 2>"$err"; then
  expect_log load "cycle 5: WAIT_HANDOVER -> WAIT_HANDOVER (none, detail -1) start: weighing the grab at rest"
  expect_log load "WAIT_HANDOVER -> TRANSFER_TO_HOPPER (none, detail 1) start"
  expect_log load "DISCHARGE -> RETURN_TO_VESSEL (none, detail 1) return planned"
  expect_log load "HANDBACK -> WAIT_HANDOVER (none, detail -1) handed back to manual"
  expect_json load 'd["final_phase"] == "WAIT_HANDOVER" and d["cause"] == "none" and d["e2e_errors"] == 0' \
    "a whole cycle on the measured mass, no E2E error"
else bad "run load: rc=$?"; fi
# the start scan: not before the window of load_window_cycles scans at rest is full
if grep -q "TRANSFER_TO_HOPPER (none, detail 1) start" "$err"; then
  c=$(sed -n 's/.*cycle \([0-9]*\): WAIT_HANDOVER -> TRANSFER_TO_HOPPER.*/\1/p' "$err" | head -1)
  if [ "$c" -ge 49 ] && [ "$c" -le 300 ]; then ok; else bad "load: started at cycle $c, not after the window"; fi
fi
make_ini "$T/rt-load0.ini" "overrun_fault_cycles=1000" "load_cell=required" "mass_source=measured" "load_wait=0"
if "$RT" --config "$T/rt-load0.ini" --interface memory --no-lcm --timebase lockstep --cycles 200 \
     --commands "$T/load.cmd" --stats-json "$T/load0.json" >"$out" 2>"$err"; then
  expect_log load0 "cycle 5: [rejected] WAIT_HANDOVER -> WAIT_HANDOVER (none, detail -1) start rejected: payload mass not yet estimated"
  expect_log load0 "cycle.load_window_cycles (scans at rest) = 6, allowed [50, 500]"
else bad "run load0: rc=$?"; fi

echo "runtime cli: $pass passed, $fail failed"
[ $fail -eq 0 ]
