#!/usr/bin/env bash
# make lcm-spy [LOG=out/demo/bridge.lcmlog]: replay a telemetry log into lcm-spy, LCM's live viewer.
#
#   tools/lcm_spy.sh [LOG]          LOG: an lcm-logger file (default: the newest out/demo/closed_loop/*.lcmlog)
#   LCM_SPY_SCREENSHOT=FILE.png     no display needed: run under Xvfb, save a screenshot after
#                                   LCM_SPY_SECONDS (default 8) and exit (what the tests and docs use)
#   LCM_SPY_SPEED=1.0               lcm-logplayer's speed multiplier
#
# What it does, so nothing of it needs a hand step:
#   1. lcm-spy is a Java program: the JDK (javac for the message classes) is installed here, on
#      demand, and only here; `make test` and `make demo` never need it. Screenshot mode also installs
#      Xvfb and ImageMagick.
#   2. The message classes of runtime/lcm/*.lcm are generated (lcm-gen -j) and compiled into
#      build/lcmspy/craneruntime.jar, so lcm-spy decodes every field by name instead of showing
#      "unknown type".
#   3. lcm-logplayer and lcm-spy run in a network namespace of their own whose only interface is lo,
#      with the multicast route on lo: the replayed telemetry never reaches the host's network.
#      The X11 connection uses the file socket in /tmp/.X11-unix, which a network namespace does
#      not cut.
# lcm-spy shows one row per channel (CRANE_TELEMETRY at the scan rate, CRANE_EVENTS at each phase
# change), with its message count and rate; a double click opens a message's fields, live.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${CRANE_PY:-$ROOT/.venv/bin/python}
OUT=$ROOT/build/lcmspy
LOG=${1:-}
die() { echo "lcm-spy: $*" >&2; exit 2; }

if [ -z "$LOG" ]; then
  LOG=$(ls -t "$ROOT"/out/demo/closed_loop/*.lcmlog 2>/dev/null | head -n 1 || true)
  [ -n "$LOG" ] || die "no telemetry log given and none in out/demo/closed_loop/: run 'make demo' first, or pass LOG=FILE"
fi
[ -f "$LOG" ] || die "telemetry log $LOG: no such file (make demo writes out/demo/closed_loop/<machine>.lcmlog)"
[ -x "$PY" ] || die "$PY missing: run 'make setup' first"
[ "$(id -u)" = 0 ] || die "needs root: it installs the JDK on demand and creates a network namespace"
SITE=$("$PY" -c 'import lcm,os;print(os.path.dirname(os.path.dirname(lcm.__file__)))')

need=()
command -v javac >/dev/null || need+=(default-jdk)
if [ -n "${LCM_SPY_SCREENSHOT:-}" ]; then
  command -v Xvfb >/dev/null || need+=(xvfb)
  command -v import >/dev/null || need+=(imagemagick)
elif [ -z "${DISPLAY:-}" ]; then
  die "no X display (\$DISPLAY is empty): run it from a desktop session or 'ssh -X', or set LCM_SPY_SCREENSHOT=FILE.png for a screenshot under Xvfb"
fi
if [ ${#need[@]} -gt 0 ]; then
  echo "lcm-spy: installing ${need[*]} (once)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${need[@]}" >/dev/null
fi

# The message classes, rebuilt when a .lcm file is newer than the jar.
JAR=$OUT/craneruntime.jar
if [ ! -f "$JAR" ] || [ -n "$(find "$ROOT/runtime/lcm" -name '*.lcm' -newer "$JAR")" ]; then
  rm -rf "$OUT" && mkdir -p "$OUT/java" "$OUT/classes"
  "$SITE/bin/lcm-gen" -j --jpath "$OUT/java" "$ROOT"/runtime/lcm/*.lcm
  javac -nowarn -cp "$SITE/share/java/lcm.jar" -d "$OUT/classes" "$OUT"/java/craneruntime/*.java
  jar cf "$JAR" -C "$OUT/classes" craneruntime
fi

URL="udpm://239.255.76.67:7667?ttl=0"
SPEED=${LCM_SPY_SPEED:-1.0}
echo "lcm-spy: replaying $LOG at ${SPEED}x in a private network namespace (Ctrl-C ends it)"
export CLASSPATH=$JAR URL SPEED LOG SITE
export SHOT=${LCM_SPY_SCREENSHOT:-} SECONDS_SHOT=${LCM_SPY_SECONDS:-8}
# shellcheck disable=SC2016
exec unshare --net bash -c '
  set -euo pipefail
  ip link set lo up
  ip route add 224.0.0.0/4 dev lo
  pids=()
  trap '\''kill "${pids[@]}" 2>/dev/null || true'\'' EXIT
  if [ -n "$SHOT" ]; then
    Xvfb :77 -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 & pids+=($!)
    export DISPLAY=:77
    sleep 1
  fi
  "$SITE/bin/lcm-spy" --lcm-url="$URL" >/dev/null 2>&1 & pids+=($!)
  sleep 3   # the JVM and its window first, so the first messages are seen
  "$SITE/bin/lcm-logplayer" --lcm-url="$URL" --speed="$SPEED" "$LOG" & pids+=($!)
  if [ -n "$SHOT" ]; then
    sleep "$SECONDS_SHOT"
    import -window root -crop 800x600+0+0 +repage "$SHOT"
    echo "lcm-spy: screenshot $SHOT"
  else
    wait "${pids[-1]}"
    echo "lcm-spy: the log has ended; close the lcm-spy window to exit"
    wait "${pids[1]}" || true
  fi'
