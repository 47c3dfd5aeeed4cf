#!/usr/bin/env bash
# tc = auto: the phase-entry scan's instructions (callgrind, Release build) stay within the bound
# docs/RUNTIME.md "tc = auto" states, for both shipped cranes and both programmes, with the shipped
# runtime.ini's transfer_tc and return_tc set to auto (deploy/scan_cost's driver, perfect plant).
#   tests/runtime/tc_auto_cost.sh CRANE_SCAN_COST SOURCE_DIR MAX_IR
set -eu
exe=$1; src=$2; bound=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
for m in bridge harbour; do
  for p in paper smooth; do
    d=$work/${m}_$p; mkdir -p "$d"; cp "$src/config/crane.ini" "$d/"
    sed -e 's/^transfer_tc = [0-9.]* /transfer_tc = auto /' -e 's/^return_tc = [0-9.]* /return_tc = auto /' \
        -e "s/^programme = [a-z]* /programme = $p /" "$src/config/runtime.ini" >"$d/runtime.ini"
    grep -q '^transfer_tc = auto' "$d/runtime.ini" && grep -q '^return_tc = auto' "$d/runtime.ini" &&
      grep -q "^programme = $p" "$d/runtime.ini" || { echo "FAIL: could not set the keys"; exit 1; }
    (cd "$d" && valgrind --tool=callgrind --callgrind-out-file="$d/cg.out" "$exe" --machine $m --config-dir "$d" \
       >"$d/log" 2>&1) || { echo "FAIL: $m $p: $(grep crane-scan-cost "$d/log")"; fail=1; continue; }
    python3 "$src/deploy/scan_cost/scan_cost_report.py" "$d" >"$d/table"
    while IFS='|' read -r _ label scans mean max _; do
      ir=$(echo "$max" | tr -d ' ,')
      echo "$m $p:$label: $ir Ir (bound $bound)"
      [ "$ir" -le "$bound" ] || { echo "FAIL: $m $p $label above the bound"; fail=1; }
    done < <(grep 'entry' "$d/table")
  done
done
exit $fail
