#!/usr/bin/env bash
# Cross builds for the Linux drive controllers, with the C unit tests run under qemu-user
# (the future `make test-cross`; docs/DEPLOYMENT.md, "Cross builds").
#
#   tools/run_cross_tests.sh                 aarch64 and armhf (default)
#   CRANE_CROSS_ARCHES=aarch64-linux-gnu tools/run_cross_tests.sh
#
# Per triplet: configure with cmake/toolchains/<triplet>.cmake (warnings as errors as on the host,
# no sanitizers: ASan does not run under qemu-user), build lib/, can/, runtime/ (when present) and
# the tools, run every ctest test whose command is a target binary under qemu-user
# (CMAKE_CROSSCOMPILING_EMULATOR), run the CLI error test through a qemu wrapper, then
# `cmake --install` into a staging sysroot and build the out-of-tree consumer of tests/install/
# against it twice - through find_package and through pkg-config - and run it under qemu.
#
# Target libraries (cmocka for the tests, inih and LCM for the runtime) are Debian's own binary
# packages for the target architecture, fetched with a private apt configuration under the cache
# directory and unpacked with `dpkg-deb -x`. Nothing is written to /etc/apt, /var/lib/apt or the
# dpkg database; no `dpkg --add-architecture`. apt still verifies every file against the signed
# Release files with the Debian archive keyring. Remove the cache with
#   rm -rf ~/.cache/craneopt-cross
#
# Environment: CRANE_CROSS_ARCHES, CRANE_CROSS_CACHE (default ${XDG_CACHE_HOME:-~/.cache}/craneopt-cross),
# CRANE_DEBIAN_MIRROR (default: the Debian mirror this host's apt already uses), CRANE_DEBIAN_SUITE (default: this
# host's VERSION_CODENAME), CRANE_CROSS_CMAKE_ARGS (extra configure arguments), CRANE_CROSS_OFFLINE=1
# (use the cached .debs only), JOBS.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
ARCHES=${CRANE_CROSS_ARCHES:-aarch64-linux-gnu arm-linux-gnueabihf}
CACHE=${CRANE_CROSS_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/craneopt-cross}
# The mirror this host's apt is configured with (deb822 or one-line format): the same source the
# host's own packages come from, so no new host is contacted.
host_mirror() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk '/^URIs:/ && $2 !~ /security/ {print $2; exit}' "$f"
  done | head -n 1
  [ -f /etc/apt/sources.list ] && awk '$1 == "deb" && $0 !~ /security/ {for (i = 2; i <= NF; i++) if ($i ~ /:\/\//) {print $i; exit}}' /etc/apt/sources.list
  return 0
}
MIRROR=${CRANE_DEBIAN_MIRROR:-$(host_mirror | head -n 1)}
[ -n "$MIRROR" ] || { echo "run_cross_tests: no Debian mirror in the host's apt sources; set CRANE_DEBIAN_MIRROR" >&2; exit 1; }
SUITE=${CRANE_DEBIAN_SUITE:-$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")}
SUITE=${SUITE:-bookworm}
KEYRING=/usr/share/keyrings/debian-archive-keyring.gpg
JOBS=${JOBS:-$(nproc)}
PY=$ROOT/.venv/bin/python
[ -x "$PY" ] || PY=$(command -v python3)

say() { echo "cross: $*" >&2; }
die() { echo "cross: ERROR: $*" >&2; exit 1; }

deb_arch() {
  case $1 in
    aarch64-linux-gnu) echo arm64 ;;
    arm-linux-gnueabihf) echo armhf ;;
    *) die "unknown triplet $1 (have aarch64-linux-gnu, arm-linux-gnueabihf)" ;;
  esac
}
qemu_of() {
  case $1 in
    aarch64-linux-gnu) echo qemu-aarch64-static ;;
    arm-linux-gnueabihf) echo qemu-arm-static ;;
  esac
}

# Target packages unpacked into the overlay root: cmocka (unit tests), inih and LCM (runtime) with
# LCM's run-time closure (glib and what glib links). libc6/libgcc come from Debian's cross libc.
TARGET_DEBS=(
  libcmocka0 libcmocka-dev
  libinih1 libinih-dev
  liblcm1 liblcm-dev
  libglib2.0-0 libffi8 libpcre2-8-0 libmount1 libblkid1 libselinux1 zlib1g
  libglib2.0-dev libpcre2-dev  # only for their .pc files: lcm.pc Requires glib-2.0 gthread-2.0
)

# --- tools -----------------------------------------------------------------------------------
missing=()
for t in $ARCHES; do
  command -v "$t-gcc" >/dev/null || missing+=("gcc-$t")
  [ -d "/usr/$t/include" ] || missing+=("libc6-dev-$(deb_arch "$t")-cross")
  command -v "$(qemu_of "$t")" >/dev/null || missing+=(qemu-user-static)
done
command -v dpkg-deb >/dev/null || missing+=(dpkg)
command -v apt-get >/dev/null || die "apt-get not found: the target libraries come from Debian's archive"
[ -f "$KEYRING" ] || missing+=(debian-archive-keyring)
if [ ${#missing[@]} -gt 0 ]; then
  die "missing host packages: apt-get install --no-install-recommends $(printf '%s\n' "${missing[@]}" | sort -u | tr '\n' ' ')"
fi

# --- private apt: Debian's target-architecture package index, under the cache only ------------
APTDIR=$CACHE/apt
DEBDIR=$CACHE/debs
mkdir -p "$APTDIR/lists/partial" "$APTDIR/cache/archives/partial" "$APTDIR/etc/sources.list.d" \
         "$APTDIR/etc/preferences.d" "$APTDIR/etc/apt.conf.d" "$DEBDIR"
all_arches=""
for t in $ARCHES; do all_arches+="$(deb_arch "$t"),"; done
all_arches=${all_arches%,}
cat > "$APTDIR/etc/sources.list" <<EOF
deb [arch=$all_arches signed-by=$KEYRING] $MIRROR $SUITE main
deb [arch=$all_arches signed-by=$KEYRING] $MIRROR $SUITE-updates main
EOF
APT_OPTS=(
  -o "Dir::Etc::SourceList=$APTDIR/etc/sources.list"
  -o "Dir::Etc::SourceParts=$APTDIR/etc/sources.list.d"
  -o "Dir::Etc::Preferences=$APTDIR/etc/preferences"
  -o "Dir::Etc::PreferencesParts=$APTDIR/etc/preferences.d"
  -o "Dir::Etc::Parts=$APTDIR/etc/apt.conf.d"
  -o "Dir::State::Lists=$APTDIR/lists"
  -o "Dir::Cache=$APTDIR/cache"
  -o "Dir::State::status=/dev/null"
  -o "Debug::NoLocking=1"
  -o "APT::Sandbox::User=$(id -un)"
  -o "APT::Architecture=$(deb_arch "${ARCHES%% *}")"
)
for t in $ARCHES; do APT_OPTS+=(-o "APT::Architectures::=$(deb_arch "$t")"); done

fetch_debs() {  # $1 = debian arch; downloads the TARGET_DEBS for it into DEBDIR (once)
  local a=$1 need=() p
  for p in "${TARGET_DEBS[@]}"; do
    compgen -G "$DEBDIR/${p}_*_${a}.deb" >/dev/null || need+=("$p:$a")
  done
  [ ${#need[@]} -eq 0 ] && return 0
  [ "${CRANE_CROSS_OFFLINE:-0}" = 1 ] && die "offline and not cached: ${need[*]}"
  if [ ! -f "$APTDIR/lists/.updated-$all_arches" ]; then
    say "apt (private index in $APTDIR): update $SUITE for $all_arches"
    apt-get "${APT_OPTS[@]}" -qq update >/dev/null
    touch "$APTDIR/lists/.updated-$all_arches"
  fi
  say "apt: download ${need[*]}"
  (cd "$DEBDIR" && apt-get "${APT_OPTS[@]}" -qq download "${need[@]}" >/dev/null)
}

unpack_root() {  # $1 = triplet; unpacks the cached .debs into CACHE/<triplet>/root (once per set)
  local t=$1 a root stamp want p f
  a=$(deb_arch "$t")
  root=$CACHE/$t/root
  stamp=$CACHE/$t/root.stamp
  # the newest cached version of each package (an older one stays after a Debian point release)
  want=$(for p in "${TARGET_DEBS[@]}"; do ls -v "$DEBDIR/${p}"_*_"$a".deb | tail -n 1; done \
         | xargs -n1 basename | sort)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then return 0; fi
  rm -rf "$root"
  mkdir -p "$root"
  for f in $want; do dpkg-deb -x "$DEBDIR/$f" "$root"; done
  # Debian's liblcm-dev ships only lcm.pc; runtime/ uses find_package(lcm) and the target `lcm`
  # (the names of LCM's own CMake package), so describe the unpacked library the same way.
  mkdir -p "$root/usr/lib/$t/cmake/lcm"
  cat > "$root/usr/lib/$t/cmake/lcm/lcmConfig.cmake" <<EOF
# Generated by tools/run_cross_tests.sh: Debian's $t liblcm as LCM's CMake package.
get_filename_component(_lcm_root "\${CMAKE_CURRENT_LIST_DIR}/../../../../.." ABSOLUTE)
set(LCM_VERSION $(dpkg-deb -f "$DEBDIR"/liblcm-dev_*_"$a".deb Version | sed 's/+.*//'))
set(LCM_NAMESPACE "")
if(NOT TARGET lcm-coretypes)
  add_library(lcm-coretypes INTERFACE IMPORTED)
  set_target_properties(lcm-coretypes PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "\${_lcm_root}/usr/include")
endif()
if(NOT TARGET lcm)
  add_library(lcm SHARED IMPORTED)
  set_target_properties(lcm PROPERTIES
    IMPORTED_LOCATION "\${_lcm_root}/usr/lib/$t/liblcm.so"
    INTERFACE_INCLUDE_DIRECTORIES "\${_lcm_root}/usr/include")
endif()
EOF
  echo "$want" > "$stamp"
  say "$t: unpacked $(echo "$want" | wc -l) packages into $root"
}

# --- per target ------------------------------------------------------------------------------
summary=()
for t in $ARCHES; do
  a=$(deb_arch "$t")
  qemu=$(command -v "$(qemu_of "$t")")
  fetch_debs "$a"
  unpack_root "$t"
  croot=$CACHE/$t/root
  libdirs=$croot/usr/lib/$t:$croot/lib/$t
  B=$ROOT/build-cross-$t
  start=$SECONDS
  mkdir -p "$B"
  say "$t: configure + build in $B"
  # shellcheck disable=SC2086
  cmake -S . -B "$B" --toolchain "$ROOT/cmake/toolchains/$t.cmake" -DCRANE_CROSS_ROOT="$croot" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRANE_SANITIZE=OFF -DCRANE_PYTHON="$PY" \
    ${CRANE_CROSS_CMAKE_ARGS:-} >"$B/cross-configure.log" 2>&1 || { cat "$B/cross-configure.log"; die "$t: configure failed"; }
  cmake --build "$B" -j "$JOBS" >"$B/cross-build.log" 2>&1 || { tail -50 "$B/cross-build.log"; die "$t: build failed"; }

  # Every ctest test that runs a target binary, under qemu-user (tests/deploy/run_ctest_qemu.py:
  # emulator-prefixed, $<TARGET_FILE:...> commands and host scripts taking a target binary, e.g.
  # the CLI error test). The host install test is replaced by the cross install test below.
  say "$t: ctest tests under $(basename "$qemu")"
  "$PY" tests/deploy/run_ctest_qemu.py --build "$B" --qemu "$qemu" --sysroot "/usr/$t" \
    --libdirs "$libdirs" --wrapdir "$B/qemu-wrap" --skip install_consumer -j "$JOBS" | tee "$B/cross-tests.log" \
    || die "$t: tests failed under qemu"
  ntests=$(sed -n 's#^\([0-9]*\)/[0-9]* tests passed.*#\1#p' "$B/cross-tests.log")

  # The runtime's target libraries link and load (whether or not runtime/ exists yet).
  export PKG_CONFIG_LIBDIR=$croot/usr/lib/$t/pkgconfig:$croot/usr/share/pkgconfig PKG_CONFIG_SYSROOT_DIR=$croot
  # shellcheck disable=SC2046
  "$t-gcc" -std=c11 -Wall -Wextra -Werror tests/deploy/target_libs_smoke.c \
    $(pkg-config --cflags --libs lcm inih) -Wl,-rpath-link,"$libdirs" -o "$B/target_libs_smoke"
  unset PKG_CONFIG_LIBDIR PKG_CONFIG_SYSROOT_DIR
  "$qemu" -L "/usr/$t" -E LD_LIBRARY_PATH="$libdirs" "$B/target_libs_smoke" >/dev/null \
    || die "$t: inih/LCM smoke test failed under qemu"
  say "$t: inih + LCM (runtime dependencies) link and run under qemu"

  # The sd_notify client on the target (tests/deploy: real AF_UNIX sockets, under qemu).
  cmake -S tests/deploy -B "$B/deploy" --toolchain "$ROOT/cmake/toolchains/$t.cmake" \
    -DCRANE_CROSS_ROOT="$croot" >/dev/null
  cmake --build "$B/deploy" >/dev/null
  "$PY" tests/deploy/run_ctest_qemu.py --build "$B/deploy" --qemu "$qemu" --sysroot "/usr/$t" \
    --libdirs "$libdirs" --wrapdir "$B/deploy/qemu-wrap" | tail -n 1

  # Install into a staging sysroot (DESTDIR, prefix as configured: /usr/local); consume it the two
  # ways a user's cross project would.
  S=$B/sysroot
  rm -rf "$S"
  DESTDIR=$S cmake --install "$B" >/dev/null
  P=$S$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$B/CMakeCache.txt")
  for f in include/craneopt/planner.h lib/libcraneopt.a lib/cmake/craneopt/craneoptConfig.cmake \
           lib/pkgconfig/craneopt.pc bin/crane-plan; do
    [ -e "$P/$f" ] || die "$t: install lacks $f"
  done
  if [ -d runtime ] && [ -f runtime/CMakeLists.txt ]; then
    [ -x "$P/bin/crane-runtime" ] || die "$t: install lacks bin/crane-runtime"
  fi
  "$t-readelf" -h "$P/bin/crane-plan" | grep -Eq 'Machine: +(AArch64|ARM)$' \
    || die "$t: installed crane-plan is not a $t binary"
  cmake -S tests/install/consumer -B "$B/consumer-cmake" --toolchain "$ROOT/cmake/toolchains/$t.cmake" \
    -DCRANE_CROSS_ROOT="$croot" -DCMAKE_STAGING_PREFIX="$P" -DCMAKE_PREFIX_PATH="$P" >/dev/null
  cmake --build "$B/consumer-cmake" >/dev/null
  "$qemu" -L "/usr/$t" "$B/consumer-cmake/consumer" >/dev/null || die "$t: find_package consumer failed"
  pc=$(PKG_CONFIG_LIBDIR="$P/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$S" pkg-config --cflags --libs craneopt)
  case $pc in *"-I$P/include"*) ;; *) die "$t: pkg-config gave '$pc', not the sysroot's include dir" ;; esac
  # shellcheck disable=SC2086
  "$t-gcc" -std=c11 -Wall -Wextra -Werror tests/install/consumer/main.c $pc -o "$B/consumer-pkgconfig"
  "$qemu" -L "/usr/$t" "$B/consumer-pkgconfig" >/dev/null || die "$t: pkg-config consumer failed"
  say "$t: install sysroot + find_package and pkg-config consumers passed under qemu"
  summary+=("$t: $ntests ctest tests + sd_notify + inih/LCM smoke + 2 install consumers passed under qemu-user ($((SECONDS - start)) s)")
done

# The freestanding core: bare-metal Cortex-M7 image, link-map check, footprint and stack table.
if command -v arm-none-eabi-gcc >/dev/null; then
  bash tools/check_baremetal.sh "$ROOT/build-baremetal" > "$ROOT/build-baremetal.report.md.tmp" \
    || { cat "$ROOT/build-baremetal.report.md.tmp"; rm -f "$ROOT/build-baremetal.report.md.tmp"; die "bare-metal check failed"; }
  mv "$ROOT/build-baremetal.report.md.tmp" "$ROOT/build-baremetal/report.md"
  summary+=("cortex-m7 (bare metal): image links, no heap/stdio/OS calls, stack bounded (build-baremetal/report.md)")
else
  say "arm-none-eabi-gcc not installed: bare-metal check skipped (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)"
fi

printf 'cross: %s\n' "${summary[@]}"
echo "make test-cross: all cross suites passed"
