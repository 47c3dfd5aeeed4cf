#!/usr/bin/env bash
# CAN test suite: what `make test` runs after the Release build.
#   1. pytest on the host, everything that needs no bus (E2E vectors, DBC design
#      checks, the C codec byte-for-byte against the Python/cantools codec);
#   2. the integration tests on a real vcan0 (the CAN layer's in tests/can, the runtime's against a
#      scripted peer in tests/vm, the fault-injection matrix of tests/vm/test_fault_matrix.py; its
#      configuration rows need no bus and run on the host in step 1), in ONE boot: on the host if its
#      kernel can create vcan, else inside the project's QEMU VM (tools/vcan-vm/;
#      the first run downloads Debian's kernel and builds the guest by itself);
#   3. the VM harness's own self-test (two short boots; CRANE_VM_SELFTEST=0 skips);
#   4. the bounded libFuzzer run (tools/run_fuzz.sh, host, ~60 s), started in the
#      background before step 2 and reported last.
# Exit status: non-zero if any step failed. Env: CRANE_BUILD (default build/),
# CRANE_VCAN=host|vm|auto, CRANE_FUZZ_SECONDS (default 60), CRANE_SKIP_FUZZ=1.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
BUILD=${CRANE_BUILD:-$ROOT/build}
RESULTS=$BUILD/can-test-results
export CRANE_BUILD=$BUILD
failed=()

say() { printf '\n== %s\n' "$*"; }

[ -x "$BUILD/bin/crane-can-tool" ] || {
  echo "run_can_tests: $BUILD/bin/crane-can-tool missing: build first (make build)" >&2; exit 1; }
[ -x "$PY" ] || { echo "run_can_tests: $PY missing (make setup)" >&2; exit 1; }
rm -rf "$RESULTS"; mkdir -p "$RESULTS"

say "CAN host tests (no bus)"
"$PY" -m pytest -q -p no:cacheprovider -m "not vcan" tests/can --junitxml="$RESULTS/host-junit.xml" ||
  failed+=("host pytest")
# The fault matrix's rows (.venv/bin/python -m cranebench.fault_matrix --from "$RESULTS/fault-matrix" renders them)
export CRANE_FAULT_RESULTS=$RESULTS/fault-matrix
"$PY" -m pytest -q -p no:cacheprovider -m host tests/vm --junitxml="$RESULTS/host-fault-junit.xml" ||
  failed+=("host fault-matrix pytest")

# The bounded fuzz run is bounded by time, not work, and needs no bus: run it next
# to the VM stage (whose verdicts never depend on speed) and report it afterwards.
fuzz_pid=
if [ "${CRANE_SKIP_FUZZ:-0}" != 1 ]; then
  bash "$ROOT/tools/run_fuzz.sh" >"$RESULTS/fuzz.out" 2>&1 &
  fuzz_pid=$!
fi

say "CAN integration tests on real vcan0"
t0=$(date +%s)
# Results are written into $RESULTS, the one read-write share of the VM. The
# junit report is checked on the host as well as pytest's exit code, so a broken
# exit-code relay can never turn a failure into a pass.
# Two suites, one boot: the CAN layer's (tests/can) and the runtime's against a scripted peer
# (tests/vm). They run as two pytest processes because each folder has its own conftest module.
CRANE_VCAN_VM_RW=$RESULTS CRANE_REQUIRE_VCAN=1 CRANE_VCAN_VM_TIMEOUT=${CRANE_VCAN_VM_TIMEOUT:-1800} \
  "$ROOT/tools/vcan-vm/with-vcan.sh" bash -c '
    rc=0
    "$0" -m pytest -q -p no:cacheprovider -m vcan tests/can --junitxml="$1/vcan-junit.xml" || rc=1
    "$0" -m pytest -q -p no:cacheprovider -m "not host" tests/vm --junitxml="$1/vm-junit.xml" || rc=1
    exit $rc' "$PY" "$RESULTS"
rc=$?
"$PY" - "$RESULTS/vcan-junit.xml" "$RESULTS/vm-junit.xml" <<'PYEOF' || { [ $rc = 0 ] && rc=1; }
import sys, xml.etree.ElementTree as ET
bad = 0
for path in sys.argv[1:]:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"run_can_tests: no test report {path} ({e})")
        bad = 1
        continue
    s = root if root.tag == "testsuite" else root.find("testsuite")
    n, f, e, sk = (int(s.get(k, 0)) for k in ("tests", "failures", "errors", "skipped"))
    # an xfail is a documented gap of the fault matrix (its reason is in the report), not a skip
    xf = sum(1 for c in s.iter("testcase") for x in c.findall("skipped") if x.get("type") == "pytest.xfail")
    print(f"report {path.rsplit('/', 1)[-1]}: {n} tests, {f} failures, {e} errors, {sk - xf} skipped, {xf} xfail")
    bad |= not (n > 0 and f == 0 and e == 0 and sk - xf == 0)
sys.exit(bad)
PYEOF
echo "vcan stage: $(( $(date +%s) - t0 )) s"
echo "fault matrix rows: $RESULTS/fault-matrix (.venv/bin/python -m cranebench.fault_matrix --from it rewrites docs/RELIABILITY.md)"
[ $rc = 0 ] || failed+=("vcan pytest (rc $rc)")

if [ "${CRANE_VM_SELFTEST:-1}" = 1 ] && [ "${CRANE_VCAN:-auto}" != host ]; then
  say "VM harness self-test"
  bash "$ROOT/tools/vcan-vm/selftest.sh" || failed+=("vcan-vm selftest")
fi

if [ -n "$fuzz_pid" ]; then
  say "libFuzzer, bounded run"
  wait "$fuzz_pid" || failed+=("fuzz")
  cat "$RESULTS/fuzz.out"
fi

if [ ${#failed[@]} -gt 0 ]; then
  echo "run_can_tests: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "run_can_tests: all CAN suites passed"
