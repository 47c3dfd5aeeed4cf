#!/usr/bin/env bash
# GCC's static analyzer (-fanalyzer, gcc 12) over every production C source of lib/, can/ and
# runtime/, with the project's strict warnings, each file compiled exactly as the build compiles it
# (compile_commands.json of build-analyzer/). Any analyzer diagnostic fails the run
# (docs/RELIABILITY.md, "Static analyzer"). Generated code (cantools, lcm-gen, the crane defaults, the configuration key table)
# is compiled for its headers only and not analysed.
#   tools/analyzer.sh            all of lib/src, can/src, runtime/src
#   tools/analyzer.sh FILE...    only these sources (paths relative to the repository)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${CRANE_ANALYZER_BUILD:-$ROOT/build-analyzer}
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
[ -x "$PY" ] || PY=$(command -v python3)
JOBS=${JOBS:-$(nproc)}
CC_AN=${CRANE_ANALYZER_CC:-gcc}
"$CC_AN" -fanalyzer -x c -c /dev/null -o /dev/null 2>/dev/null ||
  { echo "analyzer: $CC_AN has no -fanalyzer (gcc >= 10 needed)" >&2; exit 1; }

cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_COMPILER="$CC_AN" -DCRANE_SANITIZE=OFF \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DCRANE_PYTHON="$PY" >/dev/null
# Only the generated sources/headers are needed before the per-file analysis.
cmake --build "$BUILD" -j "$JOBS" --target craneopt crane_can crane_runtime_lcmtypes crane_config_schema >/dev/null

if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(cd "$ROOT" && ls lib/src/*.c can/src/*.c runtime/src/*.c 2>/dev/null)
fi
LOG=$BUILD/analyzer
rm -rf "$LOG" && mkdir -p "$LOG"
# One shell command per source: its compile command from the database, + -fanalyzer, no object.
"$PY" - "$BUILD/compile_commands.json" "$ROOT" "$LOG" "${files[@]}" <<'PYEOF'
import json, os, shlex, sys
db, root, log, files = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
cmds = {}
for e in json.load(open(db)):
    f = os.path.realpath(os.path.join(e["directory"], e["file"]))
    cmds.setdefault(f, e)            # a source in two targets (sd_notify.c): the first is enough
missing = []
with open(os.path.join(log, "jobs.sh"), "w") as out:
    for rel in files:
        f = os.path.realpath(os.path.join(root, rel))
        e = cmds.get(f)
        if e is None:
            missing.append(rel)
            continue
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        keep, skip = [], False
        for a in args:
            if skip:
                skip = False
                continue
            if a == "-o":
                skip = True
                continue
            keep.append(a)
        keep += ["-fanalyzer", "-fdiagnostics-plain-output", "-o", "/dev/null"]
        name = rel.replace("/", "_")
        out.write("cd %s && %s > %s 2>&1; echo $? > %s\n" % (shlex.quote(e["directory"]),
                  " ".join(shlex.quote(a) for a in keep), shlex.quote(os.path.join(log, name + ".log")),
                  shlex.quote(os.path.join(log, name + ".rc"))))
if missing:
    print("analyzer: not compiled by any target (no compile command): " + ", ".join(missing), file=sys.stderr)
    sys.exit(1)
PYEOF
tr '\n' '\0' <"$LOG/jobs.sh" | xargs -0 -P "$JOBS" -n 1 bash -c

status=0
for f in "${files[@]}"; do
  name=${f//\//_}
  rc=$(cat "$LOG/$name.rc")
  n=$(grep -cE -- '\[-W(error=)?analyzer-' "$LOG/$name.log" || true)
  if [ "$rc" -ne 0 ] || [ -s "$LOG/$name.log" ]; then
    echo "analyzer: $f: $n analyzer diagnostics (exit $rc)" >&2
    cat "$LOG/$name.log" >&2
    status=1
  fi
done
if [ $status -eq 0 ]; then
  echo "analyzer: gcc $("$CC_AN" -dumpfullversion) -fanalyzer, ${#files[@]} sources of lib/ can/ runtime/: 0 diagnostics"
else
  echo "analyzer: FAILED (logs: $LOG/)" >&2
fi
exit $status
