#!/usr/bin/env bash
# libFuzzer over the CAN frame decoder and E2E checker (can/fuzz/fuzz_decode.c),
# built with Debian's clang and ASan + UBSan in build-fuzz/.
#   run_fuzz.sh        bounded run (CRANE_FUZZ_SECONDS, default 60): part of make test
#   run_fuzz.sh long   make fuzz: runs until stopped (or CRANE_FUZZ_SECONDS), then
#                      merges new coverage into the checked-in corpus can/fuzz/corpus
# The checked-in corpus is read-only for the bounded run; new inputs go to
# build-fuzz/corpus. A crash leaves its input in build-fuzz/artifacts/ and fails.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
MODE=${1:-bounded}
BUILD=${CRANE_FUZZ_BUILD:-$ROOT/build-fuzz}
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
CC_FUZZ=${CRANE_FUZZ_CC:-$(command -v clang-14 || command -v clang || true)}
[ -n "$CC_FUZZ" ] || { echo "run_fuzz: clang not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

cmake -S "$ROOT/can/fuzz" -B "$BUILD" -DCMAKE_C_COMPILER="$CC_FUZZ" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$SAN" -DCRANE_PYTHON="$PY" >/dev/null
cmake --build "$BUILD" --target fuzz_can_decode -j "$(nproc)" >/dev/null
FUZZ=$BUILD/bin/fuzz_can_decode
CORPUS=$ROOT/can/fuzz/corpus
mkdir -p "$BUILD/corpus" "$BUILD/artifacts"

common=(-artifact_prefix="$BUILD/artifacts/" -timeout=10 -rss_limit_mb=2048 -max_len=512
        -print_final_stats=1)
if [ "$MODE" = long ]; then
  secs=${CRANE_FUZZ_SECONDS:-0}
  echo "run_fuzz: long run (${secs:-0}=until Ctrl-C), $(nproc) jobs"
  rc=0
  cd "$BUILD"   # -jobs writes fuzz-N.log into the current directory
  trap 'echo "run_fuzz: interrupted, merging"' INT   # Ctrl-C ends the fuzzer, not the merge
  "$FUZZ" "${common[@]}" -max_total_time="$secs" -jobs="$(nproc)" -workers="$(nproc)" \
    "$BUILD/corpus" "$CORPUS" || rc=$?
  trap - INT
  "$FUZZ" -merge=1 "$CORPUS" "$BUILD/corpus" >/dev/null 2>&1 || true
  echo "run_fuzz: corpus now $(ls "$CORPUS" | wc -l) files in can/fuzz/corpus (commit them)"
  exit $rc
fi
secs=${CRANE_FUZZ_SECONDS:-60}
echo "run_fuzz: bounded run, ${secs} s"
log=$BUILD/fuzz-bounded.log
if ! "$FUZZ" "${common[@]}" -max_total_time="$secs" "$BUILD/corpus" "$CORPUS" >"$log" 2>&1; then
  tail -n 60 "$log" >&2
  echo "run_fuzz: FAILED (crash input in $BUILD/artifacts/)" >&2
  exit 1
fi
grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE' "$log" || true
echo "run_fuzz: 0 crashes"
