#!/usr/bin/env bash
# Static checks run by `make test`: cppcheck 2.10 with its MISRA C:2012 addon over every production
# C source of lib/, can/ and runtime/, each part with the deviations justified for it in
# docs/MISRA.md. Zero findings or the run fails. Local deviations are marked inline
# (cppcheck-suppress) with their reason; generated code is excluded (docs/MISRA.md, "Scoped
# exclusions").
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
GEN=$(mktemp -d)
trap 'rm -rf "$GEN"' EXIT
COMMON=(--addon=misra --inline-suppr --enable=warning,style,performance,portability --std=c11
        --error-exitcode=1 -q --suppress=missingIncludeSystem)
status=0

check() {  # check NAME [cppcheck args...]
  local name=$1; shift
  if cppcheck "${COMMON[@]}" "$@"; then
    echo "cppcheck MISRA, $name: 0 findings"
  else
    echo "cppcheck MISRA, $name: FINDINGS (see above)" >&2
    status=1
  fi
}

# lib/: the defaults are generated C (plain data assignments) and are checked too.
python3 config/gen_config.py lib-defaults config/crane.ini "$GEN/crane_defaults.c"
python3 config/gen_config.py c-keys "$GEN/config"
check lib --suppress=misra-c2012-8.7 -I lib/include lib/src/*.c "$GEN/crane_defaults.c"

# can/: the cantools output is generated into $GEN for its headers only, not analysed.
if [ -d can/src ]; then
  bash can/gen/generate.sh "$GEN/can" >/dev/null
  check can --suppress=misra-c2012-8.7 --suppress=misra-c2012-2.5 --suppress=misra-c2012-15.5 \
    -I can/include -I "$GEN/can" -I "$GEN/can/dbc" -I "$GEN/can/dbc402" can/src/*.c
fi

# runtime/
if [ -d runtime/src ]; then
  check runtime --suppress=misra-c2012-8.7 --suppress=misra-c2012-2.5 --suppress=misra-c2012-15.5 \
    -I runtime/include -I lib/include -I can/include -I "$GEN/can" -I "$GEN/can/dbc" -I "$GEN/config" runtime/src/*.c
fi
# runtime/: one-way layers, file sizes, no include or cross-file call cycle (docs/RUNTIME.md "Layers")
python3 tools/check_layers.py || status=1
# MISRA deviations: one notation inline, one generated list in docs/MISRA.md (tools/misra_deviations.py)
python3 tools/misra_deviations.py --check || status=1
exit $status
