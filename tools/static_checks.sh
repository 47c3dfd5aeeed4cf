#!/usr/bin/env bash
# Static checks run by `make test`: cppcheck with its MISRA C:2012 addon over every production C
# source of lib/, can/ and runtime/ (generated code excluded, see docs/MISRA.md). Zero findings
# or the run fails; each deviation is marked inline (cppcheck-suppress) with its reason, and the
# project-wide ones are listed and justified in docs/MISRA.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
GEN=$(mktemp -d)
trap 'rm -rf "$GEN"' EXIT

# The library's defaults are generated C: check them too (they are plain data assignments).
python3 tools/gen_crane_defaults.py config/crane.ini "$GEN/crane_defaults.c"

srcs=(lib/src/*.c "$GEN/crane_defaults.c")
incs=(-I lib/include)
for part in can runtime; do
  if [ -d "$part/src" ]; then
    srcs+=("$part"/src/*.c)
    incs+=(-I "$part/include")
  fi
done
[ -d build/can/generated ] && incs+=(-I build/can/generated)
[ -d can/generated ] && incs+=(-I can/generated)

# Project-wide deviations (justified in docs/MISRA.md):
#   8.7  public API functions are called from other translation units than the analysed ones
#        (the runtime, the CLI, users' code).
SUPPRESS=(--suppress=misra-c2012-8.7)

echo "cppcheck MISRA: ${#srcs[@]} files"
cppcheck --addon=misra --inline-suppr --enable=warning,style,performance,portability --std=c11 \
  --error-exitcode=1 -q "${SUPPRESS[@]}" "${incs[@]}" "${srcs[@]}"
echo "cppcheck MISRA: 0 findings"
