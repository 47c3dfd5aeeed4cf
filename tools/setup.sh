#!/usr/bin/env bash
# Idempotent machine setup for building, testing and running the bench.
# Installs Debian packages (as root, only what is missing), the Python venv at .venv with the pinned
# requirements, and the project's own Python distribution (pyproject.toml: cranebench, sim_plant,
# cranecan, craneconfig, the crane-scenario / crane-demo / crane-bench-control commands) into it,
# editable, so the tree's sources are what runs. Safe to run again: it does nothing when all is in place.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

APT_PKGS=(
  build-essential cmake pkg-config
  libcmocka-dev libinih-dev
  cppcheck clang libclang-rt-14-dev gcovr valgrind
  can-utils iproute2
  qemu-system-x86 busybox-static
  python3-venv
  rt-tests stress-ng
  gcc-aarch64-linux-gnu libc6-dev-arm64-cross gcc-arm-linux-gnueabihf libc6-dev-armhf-cross
  qemu-user-static gcc-arm-none-eabi libnewlib-arm-none-eabi systemd
)

missing=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "setup: missing Debian packages: ${missing[*]} (run as root or install them)" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
REQ=tools/requirements.txt
STAMP=.venv/.requirements.sha256
want=$(sha256sum "$REQ" | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$STAMP" 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv from $REQ" >&2
  "$PY" -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip >/dev/null
  .venv/bin/python -m pip install -q -r "$REQ"
  echo "$want" > "$STAMP"
fi

# The project's distribution: editable, so only a change of pyproject.toml (packages, entry points)
# needs a re-install; the stamp is its hash.
PKG_STAMP=.venv/.pyproject.sha256
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ "$(cat "$PKG_STAMP" 2>/dev/null)" != "$want" ] || [ ! -x .venv/bin/crane-scenario ]; then
  echo "setup: installing the project's Python packages (pyproject.toml) into .venv" >&2
  # setuptools warns about editable installs on stderr: shown only when the install fails
  if ! log=$(.venv/bin/python -m pip install -q --no-deps -e . 2>&1); then
    echo "$log" >&2
    exit 1
  fi
  echo "$want" > "$PKG_STAMP"
fi
