#!/usr/bin/env bash
# crane-plan input handling: every kind of bad input exits 2, prints nothing on stdout and exactly
# one line on stderr that names the parameter (and its range where there is one).
set -u
CLI=$1
pass=0
fail=0
out=$(mktemp); err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT

# expect_error "needle in the stderr line" args...
expect_error() {
  local needle=$1; shift
  "$CLI" "$@" >"$out" 2>"$err"
  local rc=$?
  local lines; lines=$(wc -l <"$err")
  if [ $rc -eq 2 ] && [ ! -s "$out" ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$err"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL: crane-plan $* -> rc=$rc stdout=$(wc -c <"$out")B stderr=$(cat "$err") (wanted '$needle')"
  fi
}

expect_error "missing machine"
expect_error "unknown machine 'crane'" crane
expect_error "--xk: missing value" bridge --xk
expect_error "unknown option --foo" bridge --foo 1
expect_error "unknown option --l1" bridge --l1 30
expect_error "unknown option --zt" harbour --zt 17
expect_error "--xk: 'abc' is not a number" bridge --xk abc
expect_error "--xk: '9m' is not a number" bridge --xk 9m
expect_error "--xk: 'nan' is not a finite number" bridge --xk nan
expect_error "--tc: 'inf' is not a finite number" bridge --tc inf
expect_error "--m1: '-inf' is not a finite number" bridge --m1 -inf
expect_error "--zk: '1e999' is not a finite number" bridge --zk 1e999
expect_error "--xk = 5000: CRANE_E_RANGE, allowed range [-1000, 1000]" bridge --xk 5000
expect_error "--tc = 0.5: CRANE_E_RANGE, allowed range [1, 600]" bridge --tc 0.5
expect_error "--g = 12: CRANE_E_RANGE, allowed range [9.7, 10]" bridge --g 12
expect_error "--m = 0: CRANE_E_RANGE, allowed range [1, 1000000]" bridge --m 0
expect_error "--lc1 = 40: CRANE_E_RANGE, allowed range [0, 30]" harbour --lc1 40
expect_error "--dt = 2: out of range, allowed range [0.0001, 1]" bridge --dt 2
expect_error "--direction: 'sideways' is not one of transfer, return" bridge --direction sideways
expect_error "--format: 'xml' is not one of csv, json" bridge --format xml
expect_error "--max-force = -5: CRANE_E_RANGE" bridge --max-force -5
# infeasible combinations
expect_error "--zk = 40: CRANE_E_DOMAIN" bridge --zk 40 --tc 5
expect_error "--zt = 5: CRANE_E_DOMAIN" bridge --zt 5
expect_error "CRANE_E_UNREACHABLE" harbour --xk 60
expect_error "infeasible: limit --max-jib-torque" harbour --tc auto --max-jib-torque 1e6
expect_error "infeasible: limit --max-force" bridge --tc auto --max-force 10 --tc-max 30
# setpoints a drive can follow (issue 13): programme, setpoint-rate limits, an explicit tc checked
expect_error "--programme: 'fast' is not one of paper, smooth" bridge --programme fast
expect_error "--limits: 'ignore' is not one of enforce, report" bridge --limits ignore
expect_error "--max-force-rate = -1: CRANE_E_RANGE, allowed range [0, 1e+15]" bridge --max-force-rate -1
expect_error "--max-force-rate: '1e999' is not a finite number" bridge --max-force-rate 1e999
expect_error "--max-torque-rate = -1: CRANE_E_RANGE, allowed range [0, 1e+15]" harbour --max-torque-rate -1
expect_error "--max-lever-torque-rate = -2: CRANE_E_RANGE" harbour --max-torque-rate 5 --max-lever-torque-rate -2
expect_error "unknown option --max-force-rate" harbour --max-force-rate 1
expect_error "unknown option --max-torque-rate" bridge --max-torque-rate 1
expect_error "--zk = 9: CRANE_E_DOMAIN" bridge --programme smooth --zk 9 --tc 5
expect_error "plan: infeasible: limit --max-accel = 1 exceeded (peak 2.18559)" bridge --tc 10
expect_error "plan: infeasible: limit --max-accel" harbour --tc 12
expect_error "plan: infeasible: limit --max-force-rate = 10000 exceeded" bridge --max-force-rate 1e4
expect_error "plan: infeasible: limit --max-force-rate = 3000 exceeded" bridge --programme smooth --max-force-rate 3000
expect_error "plan: infeasible: limit --max-torque-rate" harbour --programme smooth --max-torque-rate 1e5
expect_error "tc auto: infeasible: limit --max-force-rate" bridge --tc auto --max-force-rate 1e4 --tc-max 60
expect_error "tc auto: infeasible: limit --max-force-rate" bridge --programme smooth --tc auto --max-force-rate 100 --tc-max 30
# ... and what they allow: the smooth plan meets a rate limit the paper's cannot; report keeps the old output
expect_ok() {
  "$CLI" "$@" >"$out" 2>"$err"
  local rc=$?
  if [ $rc -eq 0 ] && [ -s "$out" ] && [ ! -s "$err" ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: crane-plan $* -> rc=$rc stderr=$(cat "$err") (wanted success)"
  fi
}
expect_ok bridge --programme smooth --tc auto --max-force-rate 3000 --format json
expect_ok harbour --programme smooth --tc auto --max-torque-rate 5e5 --format json
expect_ok bridge --programme smooth --max-force-rate 7000
expect_ok bridge --tc 10 --limits report
expect_ok bridge --programme paper --format json

# --scan-period: the runtime's own phase-entry checks and tc = auto search (craneruntime/plan.h,
# docs/RUNTIME.md "tc = auto"): the tc found passes them, tc - 0.01 s is refused naming the limit
expect_error "--scan-period = 0.03: out of range, allowed range [0.001, 0.02] s" bridge --tc auto --scan-period 0.03
expect_error "--margin = 1.5: out of range, allowed range (0, 1]" bridge --tc auto --margin 1.5
expect_error "--margin = 0: out of range" harbour --tc auto --margin 0
expect_error "--max-hoist-accel: needs --scan-period" bridge --tc auto --max-hoist-accel 5
expect_error "--max-hoist-accel = -1: negative" bridge --max-hoist-accel -1
expect_error "plan: refused by the runtime's checks at --scan-period 0.01 s: plan: trolley force rate [N/s] = " \
  bridge --tc 20 --scan-period 0.01 --max-force-rate 1e5
expect_error "plan: refused by the runtime's checks at --scan-period 0.01 s: hoist_speed" bridge --tc 14 --scan-period 0.01
for m in bridge harbour; do
  if [ $m = bridge ]; then rate="--max-force-rate 2e6"; else rate="--max-torque-rate 5e7"; fi
  for p in paper smooth; do
    # shellcheck disable=SC2086
    tc=$("$CLI" $m --programme $p --tc auto --scan-period 0.01 $rate --max-hoist-accel 5 --format json |
         sed -n 's/^  "tc": \(.*\),$/\1/p')
    below=$(awk "BEGIN { printf \"%.2f\", $tc - 0.01 }")
    # shellcheck disable=SC2086
    expect_ok $m --programme $p --tc "$tc" --scan-period 0.01 $rate --max-hoist-accel 5
    # shellcheck disable=SC2086
    expect_error "plan: refused by the runtime's checks at --scan-period 0.01 s" \
      $m --programme $p --tc "$below" --scan-period 0.01 $rate --max-hoist-accel 5
  done
done
expect_ok bridge --programme smooth --tc auto --scan-period 0.01 --max-force-rate 2e6 --margin 0.95 --format json
# the lift that overlaps the travel, and obstacles (issue 13): bad polygons name the obstacle and the field
obst=$(mktemp -d)
trap 'rm -f "$out" "$err"; rm -rf "$obst"' EXIT
printf 'clearance = 0.5\nwall = "3 -3, 4 -3, 4 -2, 3 -2"\n' >"$obst/open.ini"
printf 'clearance = 0.5\nbowtie = "3 -3, 4 -3, 3 -2, 4 -2, 3 -3"\n' >"$obst/bowtie.ini"
printf 'clearance = 0.5\nhold = "-1 -1, 1 -1, 1 1, -1 1, -1 -1"\n' >"$obst/start.ini"
printf 'clearance = 1\nbin = "8 7, 8.5 7, 8.5 7.5, 8 7.5, 8 7"\n' >"$obst/end.ini"
printf 'clearance = 0.5\nwall = "3 -3, 4 -3, x -2, 3 -3"\n' >"$obst/number.ini"
printf 'clearance = 0.5\nwall "3 -3, 4 -3"\n' >"$obst/syntax.ini"
printf 'clearance = 0.2\nwall = "4 -1, 4.5 -1, 4.5 9.5, 4 9.5, 4 -1"\n' >"$obst/across.ini"
printf 'clearance = -1\nwall = "3 -3, 4 -3, 4 -2, 3 -2, 3 -3"\n' >"$obst/margin.ini"
expect_error "--lift: 'late' is not one of paper, overlap, cruise" bridge --lift late
expect_error "--obstacles: obstacle[0].closed ('wall')" bridge --obstacles "$obst/open.ini"
expect_error "--obstacles: obstacle[0].self_intersecting ('bowtie')" bridge --obstacles "$obst/bowtie.ini"
expect_error "--obstacles: obstacle[0].covers_start ('hold')" bridge --obstacles "$obst/start.ini"
expect_error "--obstacles: obstacle[0].covers_end ('bin')" bridge --obstacles "$obst/end.ini" --lift overlap --tc auto
expect_error "--obstacles: clearance = -1: CRANE_E_RANGE, allowed range [0, 10]" bridge --obstacles "$obst/margin.ini"
expect_error "number.ini:2: wall: a point is not 'x z'" bridge --obstacles "$obst/number.ini"
expect_error "syntax.ini:2: expected NAME = VALUE" bridge --obstacles "$obst/syntax.ini"
expect_error "--obstacles: cannot read" bridge --obstacles "$obst/missing.ini"
expect_error "plan: infeasible: obstacle_clearance" bridge --obstacles "$obst/across.ini"
expect_error "tc auto: infeasible: obstacle_clearance" bridge --obstacles "$obst/across.ini" --tc auto --lift overlap --tc-max 40
expect_ok bridge --lift overlap --tc auto --format json
expect_ok harbour --lift overlap --programme smooth --tc auto --format json
expect_ok bridge --lift overlap --tc 14 --format json
expect_ok bridge --obstacles none --lift overlap --tc auto
# the shape options (the cruise lift, the smooth cost's time unit): bad values name the option
expect_error "--time-unit = 0.8: CRANE_E_RANGE" bridge --time-unit 0.8 --tc 14
expect_error "--time-unit = 9" bridge --programme smooth --time-unit 9 --tc 14
expect_error "--time-unit auto: only with --tc auto" bridge --programme smooth --time-unit auto --tc 14
expect_error "--cruise-blend = 0.7" bridge --programme smooth --lift cruise --lift-fraction 0.7 --cruise-blend 0.7 --tc 14
expect_error "--lift cruise: an explicit --tc needs --lift-fraction and --cruise-blend" bridge --lift cruise --tc 14
expect_error "--cruise-speed = 1.5" bridge --programme smooth --lift cruise --cruise-speed 1.5 --tc auto
expect_error "--time-unit: 'x' is not a number" bridge --time-unit x
expect_ok bridge --programme smooth --lift cruise --time-unit auto --tc auto --format json
expect_ok harbour --programme smooth --lift cruise --time-unit 0.8 --tc auto --format json
expect_ok bridge --programme smooth --lift cruise --lift-fraction 0.7 --cruise-blend 0.3 --time-unit 0.8 --tc 11 --format json
# the JSON reports the lift window, the binding limit and the smallest clearance with where it occurs
if "$CLI" bridge --lift overlap --programme smooth --tc auto --format json >"$out" 2>"$err" &&
   grep -q '"lift_window": \[0, ' "$out" && grep -q '"binding": "' "$out" &&
   grep -q '"clearance": {"value": .*"time": .*"x": .*"z": .*"obstacle": "' "$out"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: the overlap JSON lacks the lift window, binding or clearance: $(cat "$out" "$err" | head -20)"
fi

# and good input still works, with the exact column set of the contract
if "$CLI" bridge --xk 9 --zk 8 --tc 20 --zt 17 --m1 15000 --m 12500 --g 9.81 --dt 0.01 >"$out" 2>"$err" &&
   [ "$(head -1 "$out")" = "t,x,xd,xdd,xddd,xdddd,z,zd,zdd,zddd,zdddd,psi,psid,psidd,S,Sd,xi,xid,xidd,l,ld,ldd,Fd" ] &&
   [ "$(wc -l <"$out")" -eq 2002 ] && [ ! -s "$err" ]; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: the paper example did not print 2001 rows and the header"
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
