#!/usr/bin/env bash
# Line and branch coverage of the production C of lib/, can/ and runtime/ under the project's ctest
# suites (docs/RELIABILITY.md, "Coverage"). Own build dir, gcc --coverage, no top-level CMake option:
#   tools/coverage.sh          build build-cov/, run ctest (and the vcan tests in the VM), report,
#                              fail below the thresholds
# Output: a per-part table and the per-file gcovr text report on stdout, the HTML report in
# build-cov/coverage/index.html, the gcovr JSON in build-cov/coverage/coverage.json.
# Thresholds (each part separately): CRANE_COV_LINE (default 90) % lines, CRANE_COV_BRANCH
# (default 80) % branches. Branches: gcovr --exclude-unreachable-branches --exclude-throw-branches;
# the production code has no assert()-like macros, and any it gets are counted (the decision and
# its reason are in docs/RELIABILITY.md).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${CRANE_COV_BUILD:-$ROOT/build-cov}
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
[ -x "$PY" ] || PY=$(command -v python3)
LINE_MIN=${CRANE_COV_LINE:-90}
BRANCH_MIN=${CRANE_COV_BRANCH:-80}
# Parts whose thresholds fail the run (all by default); the others are measured and reported.
ENFORCE=${CRANE_COV_ENFORCE:-lib can runtime}
JOBS=${JOBS:-$(nproc)}
command -v gcovr >/dev/null || { echo "coverage: gcovr not found (apt-get install gcovr)" >&2; exit 1; }

# Stale counters from an earlier run would inflate the numbers.
[ -d "$BUILD" ] && find "$BUILD" -name '*.gcda' -delete
# The options are CMakePresets.json's "cov" preset; -B keeps CRANE_COV_BUILD working.
(cd "$ROOT" && cmake --preset cov -B "$BUILD" -DCRANE_PYTHON="$PY" >/dev/null)
cmake --build "$BUILD" -j "$JOBS" >/dev/null
# install_consumer builds an out-of-tree consumer of the installed package: no production code runs.
# deploy_runtime_notify measures watchdog gaps (timing): it runs alone after the parallel batch,
# not beside the CLI tests' runtime processes.
{ ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" -LE vcan -E '^(install_consumer|deploy_runtime_notify)$' &&
  ctest --test-dir "$BUILD" --output-on-failure -R '^deploy_runtime_notify$'; } >"$BUILD/ctest.log" 2>&1 || {
  tail -n 40 "$BUILD/ctest.log" >&2; echo "coverage: ctest failed (log: $BUILD/ctest.log)" >&2; exit 1; }
grep -E 'tests passed' "$BUILD/ctest.log"

# The SocketCAN port needs a real vcan0, which this host's kernel may not have. In one boot of the
# project's VM (~1 min under TCG), with the build dir shared read-write so that the guest's .gcda
# counters land here and are merged below: the port's cmocka test (its vcan cases run only on such
# a private bus) and crane-runtime in lock-step against a silent vcan0. CRANE_COV_VM=0 skips it
# (can_port.c then counts as uncovered, and can/ fails its threshold).
if [ "${CRANE_COV_VM:-1}" != 0 ]; then
  CRANE_VCAN_VM_RW=$BUILD CRANE_VCAN_VM_TIMEOUT=${CRANE_VCAN_VM_TIMEOUT:-600} \
    "$ROOT/tools/vcan-vm/run-in-vm.sh" ctest --test-dir "$BUILD" -L vcan -V --timeout 600 \
    >"$BUILD/vm-vcan.log" 2>&1 || {
    tail -n 40 "$BUILD/vm-vcan.log" >&2
    echo "coverage: the vcan tests in the VM failed (log: $BUILD/vm-vcan.log)" >&2; exit 1; }
  if grep -qE '\[  SKIPPED +\]|\*\*\*Skipped' "$BUILD/vm-vcan.log"; then
    echo "coverage: vcan cases were skipped inside the VM (log: $BUILD/vm-vcan.log)" >&2; exit 1
  fi
  grep -E '\[  PASSED +\]|runtime lockstep vcan|tests passed' "$BUILD/vm-vcan.log" | sed 's/^[0-9]*: //; s/^/coverage: vcan VM: /'
fi

OUT=$BUILD/coverage
rm -rf "$OUT" && mkdir -p "$OUT"
# Production sources only: generated code lives under the build dir, tests/, tools/ and fuzz/ are
# outside the filters.
gcovr -r "$ROOT" "$BUILD" --exclude-unreachable-branches --exclude-throw-branches \
  --filter "$ROOT/lib/src/" --filter "$ROOT/can/src/" --filter "$ROOT/runtime/src/" \
  --json "$OUT/coverage.json" >/dev/null
gcovr --add-tracefile "$OUT/coverage.json" -r "$ROOT" --txt - --html-details "$OUT/index.html" \
  --html-title "craneopt coverage (lib, can, runtime)"

rc=0
"$PY" - "$OUT/coverage.json" "$LINE_MIN" "$BRANCH_MIN" "$ROOT" "$ENFORCE" <<'PYEOF' || rc=$?
import glob, json, os, sys
path, line_min, branch_min, root = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
enforce = set(sys.argv[5].split())
data = json.load(open(path))
parts = {"lib": "lib/src/", "can": "can/src/", "runtime": "runtime/src/"}
seen = {f["file"] for f in data["files"]}
status = 0
print("\ncoverage per part (thresholds: %g %% lines, %g %% branches)" % (line_min, branch_min))
print("%-8s %7s %7s %8s %9s %9s %9s  %s" % ("part", "lines", "exec", "line %", "branches", "taken", "branch %", "verdict"))
uncovered = {}
for part, prefix in parts.items():
    l = lc = b = bc = 0
    for f in data["files"]:
        if not f["file"].startswith(prefix):
            continue
        for ln in f["lines"]:
            if ln.get("gcovr/noncode") or ln.get("gcovr/excluded"):
                continue
            l += 1
            lc += ln["count"] > 0
            for br in ln["branches"]:
                b += 1
                bc += br["count"] > 0
        for fn in f.get("functions", []):
            if fn["execution_count"] == 0:
                uncovered.setdefault(part, []).append("%s:%d %s" % (f["file"], fn["lineno"], fn["name"]))
    # a production source no test compiles has no data at all: it counts as uncovered, not as absent
    missing = [os.path.relpath(p, root) for p in sorted(glob.glob(os.path.join(root, prefix, "*.c")))
               if os.path.relpath(p, root) not in seen]
    lp = 100.0 * lc / l if l else 0.0
    bp = 100.0 * bc / b if b else 100.0
    ok = (lp >= line_min) and (bp >= branch_min) and not missing
    status |= 0 if (ok or part not in enforce) else 1
    verdict = "ok" if ok else ("BELOW" if part in enforce else "below (reported, not enforced)")
    print("%-8s %7d %7d %7.1f%% %9d %9d %8.1f%%  %s%s" % (part, l, lc, lp, b, bc, bp, verdict,
          (" (no coverage data: %s)" % ", ".join(missing)) if missing else ""))
for part, fns in uncovered.items():
    print("never called, %s: %s" % (part, "; ".join(fns)))
sys.exit(status)
PYEOF
echo "coverage: HTML report $OUT/index.html"
[ $rc -eq 0 ] && echo "coverage: ok" || echo "coverage: FAILED: a part is below its threshold (see above)" >&2
exit $rc
