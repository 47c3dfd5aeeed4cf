#!/usr/bin/env bash
# libFuzzer over the runtime's configuration loader and crane-plan's argument handling (fuzz/),
# built with clang, ASan + UBSan, in build-fuzz-all/ (docs/RELIABILITY.md, "Fuzzing").
#   run_fuzz_all.sh [bounded]  make test: CRANE_FUZZ_SECONDS (default 30) per target, the targets in
#                              parallel; the checked-in corpus is read-only, new inputs go to
#                              build-fuzz-all/corpus/<target>/
#   run_fuzz_all.sh long       make fuzz: until Ctrl-C (or CRANE_FUZZ_SECONDS), then merges new
#                              coverage into fuzz/corpus/<target>/ (commit them)
# A crash or property violation leaves its input in build-fuzz-all/artifacts/ and fails the run.
# The CAN decoder has its own target and script (can/fuzz/, tools/run_fuzz.sh).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
MODE=${1:-bounded}
BUILD=${CRANE_FUZZ_ALL_BUILD:-$ROOT/build-fuzz-all}
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
CC_FUZZ=${CRANE_FUZZ_CC:-$(command -v clang-14 || command -v clang || true)}
[ -n "$CC_FUZZ" ] || { echo "run_fuzz_all: clang not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
case "$MODE" in bounded|long) ;; *) echo "usage: run_fuzz_all.sh [bounded|long]" >&2; exit 2;; esac
TARGETS=(fuzz_runtime_config fuzz_crane_plan_args)
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

cmake -S "$ROOT/fuzz" -B "$BUILD" -DCMAKE_C_COMPILER="$CC_FUZZ" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$SAN" -DCRANE_PYTHON="$PY" >/dev/null
cmake --build "$BUILD" --target "${TARGETS[@]}" -j "$(nproc)" >/dev/null

# Open findings relax their property (fuzz/known_findings); the config target writes its two files
# into a private directory under TMPDIR (tmpfs when there is one: ~5x the executions).
CRANE_FUZZ_KNOWN=$(grep -v '^#' "$ROOT/fuzz/known_findings" 2>/dev/null | tr '\n' ',' || true)
export CRANE_FUZZ_KNOWN
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
mkdir -p "$BUILD/artifacts"
common=(-timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1)

if [ "$MODE" = long ]; then
  secs=${CRANE_FUZZ_SECONDS:-0}
  jobs=$(( $(nproc) > 1 ? $(nproc) / 2 : 1 ))
  echo "run_fuzz_all: long run (${secs}=until Ctrl-C), ${jobs} jobs per target; known findings: ${CRANE_FUZZ_KNOWN:-none}"
  pids=()
  trap 'echo "run_fuzz_all: interrupted, merging"' INT   # Ctrl-C ends the fuzzers, not the merge
  for t in "${TARGETS[@]}"; do
    mkdir -p "$BUILD/corpus/$t" "$BUILD/logs/$t"
    ( cd "$BUILD/logs/$t" && exec "$BUILD/bin/$t" "${common[@]}" -artifact_prefix="$BUILD/artifacts/$t-" \
        -max_total_time="$secs" -jobs="$jobs" -workers="$jobs" "$BUILD/corpus/$t" "$ROOT/fuzz/corpus/$t" ) &
    pids+=($!)
  done
  rc=0
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  trap - INT
  for t in "${TARGETS[@]}"; do
    "$BUILD/bin/$t" -merge=1 "$ROOT/fuzz/corpus/$t" "$BUILD/corpus/$t" >/dev/null 2>&1 || true
    echo "run_fuzz_all: $t corpus now $(ls "$ROOT/fuzz/corpus/$t" | wc -l) files (commit them)"
  done
  ls "$BUILD"/artifacts/ 2>/dev/null | grep -q . && { echo "run_fuzz_all: crash inputs in $BUILD/artifacts/" >&2; rc=1; }
  exit $rc
fi

secs=${CRANE_FUZZ_SECONDS:-30}
echo "run_fuzz_all: bounded run, ${secs} s per target, in parallel; known findings: ${CRANE_FUZZ_KNOWN:-none}"
pids=()
for t in "${TARGETS[@]}"; do
  mkdir -p "$BUILD/corpus/$t"
  "$BUILD/bin/$t" "${common[@]}" -artifact_prefix="$BUILD/artifacts/$t-" -max_total_time="$secs" \
    "$BUILD/corpus/$t" "$ROOT/fuzz/corpus/$t" >"$BUILD/$t-bounded.log" 2>&1 &
  pids+=($!)
done
status=0
for i in "${!TARGETS[@]}"; do
  t=${TARGETS[$i]}
  if wait "${pids[$i]}"; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$BUILD/$t-bounded.log")
    cov=$(grep -oE 'DONE +cov: [0-9]+ ft: [0-9]+' "$BUILD/$t-bounded.log" | sed 's/DONE *//' || true)
    echo "run_fuzz_all: $t: ${execs:-?} executions, ${cov:-?}, 0 crashes"
  else
    echo "run_fuzz_all: $t FAILED:" >&2
    grep -E 'PROPERTY VIOLATED|ERROR: |SUMMARY|Test unit written' -A1 "$BUILD/$t-bounded.log" | head -n 20 >&2
    status=1
  fi
done
exit $status
