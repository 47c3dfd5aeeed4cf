#!/usr/bin/env bash
# `cmake --install` into a scratch prefix, then build and run an out-of-tree consumer through
# find_package(craneopt), and check the pkg-config file resolves too.
set -euo pipefail
BUILD=$1
HERE=$(cd "$(dirname "$0")" && pwd)
PREFIX=$(mktemp -d)
trap 'rm -rf "$PREFIX"' EXIT
cmake --install "$BUILD" --prefix "$PREFIX" >/dev/null
cmake -S "$HERE/consumer" -B "$PREFIX/consumer-build" -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build "$PREFIX/consumer-build" >/dev/null
"$PREFIX/consumer-build/consumer"
PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" pkg-config --cflags --libs craneopt | grep -q -- "-lcraneopt"
test -x "$PREFIX/bin/crane-plan"
test -f "$PREFIX/include/craneopt/planner.h"
echo "install: headers, library, CMake package, pkg-config and crane-plan OK"
