#!/usr/bin/env bash
# Deployment files against the installed systemd (docs/DEPLOYMENT.md):
#   - deploy/systemd/crane-runtime.service: `systemd-analyze verify` with no diagnostics at all
#     (verify exits 0 on unknown keys and unparsable values, so any output is a failure). Only the
#     ExecStart path is redirected to a stub, since verify requires the binary to exist.
#   - the service's contract: Type=notify, WatchdogSec, LimitRTPRIO, CPUAffinity, restart policy,
#     read back through `systemd-analyze dump`-free parsing of the verified file.
#   - deploy/systemd-networkd/*.network / *.link: every Section.Key must be one the installed
#     systemd-networkd (resp. udevd) parses (their gperf key tables, read from the binaries).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
UNIT=$ROOT/deploy/systemd/crane-runtime.service
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
command -v systemd-analyze >/dev/null || { echo "units: systemd-analyze missing (apt-get install systemd)" >&2; exit 1; }

mkdir -p "$T/bin"
printf '#!/bin/sh\nexit 0\n' > "$T/bin/crane-runtime"
chmod +x "$T/bin/crane-runtime"
sed "s#^ExecStart=/usr/local/bin/crane-runtime#ExecStart=$T/bin/crane-runtime#" "$UNIT" > "$T/crane-runtime.service"
grep -q "^ExecStart=$T/bin/crane-runtime " "$T/crane-runtime.service" || { echo "units: ExecStart not found" >&2; exit 1; }
out=$(systemd-analyze verify "$T/crane-runtime.service" 2>&1) || { echo "$out"; echo "units: verify FAILED" >&2; exit 1; }
if [ -n "$out" ]; then echo "$out"; echo "units: verify printed diagnostics" >&2; exit 1; fi
echo "units: systemd-analyze verify crane-runtime.service: clean ($(systemd-analyze --version | head -1))"

# A deliberately broken copy must be caught by the same check (the check is not vacuous).
printf 'BogusKey=1\n' >> "$T/broken.service.tmp"
sed '/^\[Service\]/r '"$T/broken.service.tmp" "$T/crane-runtime.service" > "$T/broken.service"
bout=$(systemd-analyze verify "$T/broken.service" 2>&1 || true)
[ -n "$bout" ] || { echo "units: a broken unit passed the check" >&2; exit 1; }

want() {  # key value: the unit must set key=value (last assignment wins, as in systemd)
  local got
  got=$(sed -n "s/^$1=//p" "$UNIT" | tail -n 1)
  [ "$got" = "$2" ] || { echo "units: $1=$got, want $2" >&2; exit 1; }
}
want Type notify
want NotifyAccess main
want WatchdogSec 500ms
want Restart on-failure
want RestartPreventExitStatus 2
want LimitRTPRIO 80
want CPUAffinity 1
want RestrictRealtime no
rt=$(sed -n 's/^rt_priority *= *\([0-9]*\).*/\1/p' "$ROOT/config/runtime.ini" 2>/dev/null || true)
if [ -n "$rt" ] && [ "$rt" -gt 80 ]; then echo "units: runtime.ini rt_priority $rt > LimitRTPRIO 80" >&2; exit 1; fi
echo "units: notify/watchdog/restart/RT contract present"

check_keys() {  # file binary-with-key-table
  local f=$1 bin=$2 sect="" line key bad=0
  local table
  table=$(strings "$bin" | grep -E '^[A-Z][A-Za-z]+\.[A-Z][A-Za-z0-9]+$' | sort -u)
  while IFS= read -r line; do
    case $line in
      ''|'#'*|';'*) ;;
      '['*']') sect=${line#[}; sect=${sect%]} ;;
      *=*) key=${line%%=*}
           grep -qxF "$sect.$key" <<<"$table" || { echo "units: $(basename "$f"): unknown key $sect.$key" >&2; bad=1; } ;;
    esac
  done < "$f"
  return $bad
}
NETWORKD=$(ls /lib/systemd/systemd-networkd /usr/lib/systemd/systemd-networkd 2>/dev/null | head -n 1 || true)
for f in "$ROOT"/deploy/systemd-networkd/*.network; do
  if [ -n "$NETWORKD" ]; then
    check_keys "$f" "$NETWORKD"
    echo "units: $(basename "$f"): every key known to $NETWORKD"
  else
    echo "units: $(basename "$f"): systemd-networkd not installed, key check skipped"
  fi
done
grep -q '^BitRate=500K$' "$ROOT/deploy/systemd-networkd/80-can0.network"
grep -q '^RestartSec=100ms$' "$ROOT/deploy/systemd-networkd/80-can0.network"
UDEVD=$(ls /lib/systemd/systemd-udevd /usr/lib/systemd/systemd-udevd /bin/udevadm 2>/dev/null | head -n 1 || true)
for f in "$ROOT"/deploy/systemd-networkd/*.link; do
  if [ -n "$UDEVD" ]; then
    check_keys "$f" "$UDEVD"
    echo "units: $(basename "$f"): every key known to $UDEVD"
  else
    echo "units: $(basename "$f"): udev not installed, key check skipped"
  fi
done
echo "units: all deployment unit checks passed"
