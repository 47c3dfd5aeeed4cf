#!/usr/bin/env bash
# The planning state's per-scan cost: with transfer_tc = return_tc = auto, every scan of a whole
# automatic cycle (the planning scans in WAIT_HANDOVER and DISCHARGE, the phase entries, the ticks)
# stays within the bound of docs/RUNTIME.md "Planning state", for both shipped cranes, both
# programmes and both lifts (lift = overlap with crane.ini's obstacles; the end points (0, -0.4) and
# (-1, -2), nearer the coaming than the shipped ones, as when this was measured). callgrind, Release build,
# deploy/scan_cost's driver and perfect plant.
#   tests/runtime/plan_step_cost.sh CRANE_SCAN_COST SOURCE_DIR MAX_IR
set -eu
exe=$1; src=$2; bound=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
for m in bridge harbour; do
  for p in paper smooth; do
    for l in paper overlap; do
      d=$work/${m}_${p}_$l; mkdir -p "$d"; cp "$src/config/crane.ini" "$d/"
      sed -e 's/^transfer_tc = [0-9.]* /transfer_tc = auto /' -e 's/^return_tc = [0-9.]* /return_tc = auto /' \
          -e "s/^programme = [a-z]* /programme = $p /" -e "s/^lift = [a-z]* /lift = $l /" \
          -e 's/^end_z1 = [-0-9.]*/end_z1 = -0.4/' -e 's/^end_x2 = [-0-9.]*/end_x2 = -1.0/' \
          -e 's/^end_z2 = [-0-9.]*/end_z2 = -2.0/' "$src/config/runtime.ini" >"$d/runtime.ini"
      grep -q '^transfer_tc = auto' "$d/runtime.ini" && grep -q '^return_tc = auto' "$d/runtime.ini" &&
        grep -q "^programme = $p" "$d/runtime.ini" && grep -q "^lift = $l" "$d/runtime.ini" &&
        grep -q '^end_z2 = -2.0' "$d/runtime.ini" || { echo "FAIL: could not set the keys"; exit 1; }
      (cd "$d" && valgrind --tool=callgrind --callgrind-out-file="$d/cg.out" "$exe" --machine $m --config-dir "$d" \
         >"$d/log" 2>&1) || { echo "FAIL: $m $p $l: $(grep crane-scan-cost "$d/log")"; fail=1; continue; }
      python3 "$src/deploy/scan_cost/scan_cost_report.py" "$d" >"$d/table"
      worst=0; where=""
      while IFS='|' read -r _ label scans mean max _; do
        ir=$(echo "$max" | tr -d ' ,')
        case $ir in ''|*[!0-9]*) continue;; esac
        if [ "$ir" -gt "$worst" ]; then worst=$ir; where=$(echo "$label" | xargs); fi
      done <"$d/table"
      echo "$m $p lift=$l: max $worst Ir per scan ($where; bound $bound)"
      [ "$worst" -gt 0 ] && [ "$worst" -le "$bound" ] || { echo "FAIL: $m $p $l above the bound"; fail=1; }
    done
  done
done
exit $fail
