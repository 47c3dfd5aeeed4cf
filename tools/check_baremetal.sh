#!/usr/bin/env bash
# Freestanding core check: builds lib/ (and, on the M7, the runtime's scan program: check_scan) into
# the bare-metal images of deploy/baremetal/ - Cortex-M7
# (FPv5-D16, double) and Cortex-M4F (FPv4-SP-D16, lib/ in float: CRANE_REAL=float) - proves from
# each linked image that it has no heap, no stdio and no OS calls, and prints the ROM/RAM footprint
# and the worst-case stack of every public function (docs/DEPLOYMENT.md).
#
#   tools/check_baremetal.sh [build-dir]          default build-baremetal/ (M7); the M4F image is
#                                                 built in <build-dir>-m4f, the M4 double control
#                                                 image in <build-dir>-m4d
#
# The checks, each fatal, on every image:
#   1. The image links against newlib-nano's libm without any syscall stubs (no -lnosys, no
#      _sbrk/_write of our own): any OS call would be an undefined symbol and fail the link.
#   2. No symbol of the heap, stdio, exit/abort/assert or the newlib syscall layer is defined or
#      referenced anywhere in the image (arm-none-eabi-nm), and no such archive member is named in
#      the link map.
#   3. lib/'s own objects reference nothing outside lib/ except an allow-list of libm functions and
#      memcpy/memset (struct copies): checked on the static library with nm -u. In float only the
#      single-precision libm functions (sinf, ...) are allowed.
#   4. Every public function has a bounded worst-case stack (no recursion, no dynamic frames, no
#      indirect calls) that fits the linker's stack reservation (deploy/baremetal/stack_report.py).
# and on the M4F image:
#   5. No software double routine of libgcc (__aeabi_d*, __adddf3, __aeabi_f2d, ...) is defined or
#      referenced in the image, and no libgcc double member (_arm_*df*) is named in the link map.
#      The same lib/ built in double for the M4 (<build-dir>-m4d) is the control: there the check
#      must find them, or it would prove nothing.
# and, with qemu-arm-static installed, the instructions one solve and one tick execute in each
# (deploy/baremetal/icount.py): what double costs on the M4F.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build-baremetal}
case $B in /*) ;; *) B=$PWD/$B ;; esac
STACK=${CRANE_STACK_SIZE:-8192}  # the overlap-lift search needs 4024 + 104 B on the M7 (docs/DEPLOYMENT.md)
for t in arm-none-eabi-gcc arm-none-eabi-nm arm-none-eabi-size arm-none-eabi-objdump; do
  command -v $t >/dev/null || { echo "baremetal: $t missing: apt-get install --no-install-recommends gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi" >&2; exit 1; }
done
[ -f /usr/lib/arm-none-eabi/newlib/thumb/v7e-m+dp/hard/libc_nano.a ] || [ -d /usr/lib/arm-none-eabi/lib ] \
  || { echo "baremetal: newlib missing: apt-get install libnewlib-arm-none-eabi" >&2; exit 1; }

SOFT_DOUBLE='^(__aeabi_(d[a-z0-9]+|[a-z0-9]+2d|cdcmp[a-z]*|cdrcmp[a-z]*)|__(add|sub|mul|div|neg)df3|__(extendsfdf2|truncdfsf2)|__(cmp|eq|ne|lt|le|gt|ge|unord)df2|__fix(uns)?df[sd]i|__float(un)?[sd]idf)$'
fail=0

# build_image NAME TOOLCHAIN REAL DIR: configure and build one image; sets ELF MAP LIB
build_image() {
  local name=$1 toolchain=$2 real=$3 dir=$4
  cmake -S "$ROOT/deploy/baremetal" -B "$dir" --toolchain "$ROOT/cmake/toolchains/$toolchain" \
    -DCRANE_STACK_SIZE="$STACK" -DCRANE_REAL="$real" >"$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
  mkdir -p "$dir"; mv "$dir.log" "$dir/configure.log"
  cmake --build "$dir" >"$dir/build.log" 2>&1 || { tail -40 "$dir/build.log"; echo "baremetal: $name build/link FAILED" >&2; exit 1; }
  ELF=$dir/crane_$name.elf
  MAP=$dir/crane_$name.map
  LIB=$dir/libcraneopt_$name.a
}

# soft_double ELF MAP: the libgcc double routines and members in an image, one line
soft_double() {
  { arm-none-eabi-nm "$1" | awk '{print $NF}' | grep -E "$SOFT_DOUBLE" || true
    sed -n '/^Archive member included/,/^Discarded input sections/p' "$2" | grep -oE 'libgcc\.a\([^)]*df[^)]*\)' || true
  } | sort -u | tr '\n' ' '
}

# check_image TITLE NAME REAL DIR: checks 2-4 and the report of one built image
check_image() {
  local title=$1 name=$2 real=$3 dir=$4
  # 2. forbidden symbols in the image, and forbidden archive members in the map
  FORBIDDEN='^_?(malloc|free|calloc|realloc|memalign|_malloc_r|_free_r|_calloc_r|_realloc_r|_?sbrk|_sbrk_r|__malloc_.*|printf|iprintf|fprintf|sprintf|snprintf|vprintf|vfprintf|_vfprintf_r|_printf_r|puts|putchar|fputs|fwrite|fopen|fclose|fflush|stdout|stderr|stdin|__sinit|_write|_write_r|_read|_read_r|_open|_close|_lseek|_fstat|_isatty|_kill|_getpid|_exit|exit|abort|__assert_func|_gettimeofday|_times|_link|_unlink|_system|_fork|_execve|_wait|signal|raise)$'
  local bad members badm
  bad=$(arm-none-eabi-nm "$ELF" | awk '{print $NF}' | grep -E "$FORBIDDEN" || true)
  if [ -n "$bad" ]; then echo "baremetal: $name: FORBIDDEN symbols in the image: $bad" >&2; fail=1; fi
  members=$(sed -n '/^Archive member included/,/^Discarded input sections/p' "$MAP" | grep -oE 'lib[a-z_]+\.a\([^)]+\)' | sort -u)
  FORBIDDEN_MEMBERS='\((lib_a-)?(malloc|mallocr|nano-mallocr|sbrk|sbrkr|printf|vfprintf|nano-vfprintf|puts|fwrite|stdio|findfp|writer|syscalls|exit|abort|assert)[a-z_]*\.o\)'
  badm=$(echo "$members" | grep -E "$FORBIDDEN_MEMBERS" || true)
  if [ -n "$badm" ]; then echo "baremetal: $name: FORBIDDEN archive members linked: $badm" >&2; fail=1; fi

  # 3. lib/'s external references: libm (of the real type) and the compiler's memcpy/memset only
  local ALLOWED='^(acos|asin|atan|atan2|cos|sin|tan|exp|log|log2|pow|sqrt|hypot|fabs|fmin|fmax|ceil|floor|memcpy|memset)$'
  [ "$real" = float ] && ALLOWED='^((acos|asin|atan|atan2|cos|sin|tan|exp|log|log2|pow|sqrt|hypot|fabs|fmin|fmax|ceil|floor)f|memcpy|memset)$'
  local defined undef extra
  defined=$(arm-none-eabi-nm --defined-only "$LIB" | awk 'NF==3{print $3}' | sort -u)
  undef=$(arm-none-eabi-nm -u "$LIB" | awk 'NF==2{print $2}' | sort -u | grep -vxF -f <(echo "$defined") || true)
  extra=$(echo "$undef" | grep -vE "$ALLOWED" | grep . || true)
  if [ -n "$extra" ]; then echo "baremetal: $name: lib/ references outside the allow-list: $extra" >&2; fail=1; fi

  echo "## Bare-metal $title image ($(arm-none-eabi-gcc -dumpversion), newlib-nano, -O2, lib/ in $real)"
  echo
  echo '```'
  arm-none-eabi-size "$ELF" | sed "s#$dir/##"
  echo '```'
  echo
  local text data bss stk libtext libdata
  text=$(arm-none-eabi-size -A "$ELF" | awk '$1==".isr_vector"||$1==".text"||$1==".ARM.exidx"||$1==".ARM.extab"||$1==".init_array"||$1==".fini_array"{s+=$2} END{print s}')
  data=$(arm-none-eabi-size -A "$ELF" | awk '$1==".data"{print $2}')
  bss=$(arm-none-eabi-size -A "$ELF" | awk '$1==".bss"{print $2}')
  stk=$(arm-none-eabi-size -A "$ELF" | awk '$1==".stack"{print $2}')
  libtext=$(arm-none-eabi-size -t "$LIB" | awk '/TOTALS/{print $1}')
  libdata=$(arm-none-eabi-size -t "$LIB" | awk '/TOTALS/{print $2 + $3}')
  echo "| | bytes |"
  echo "|---|---:|"
  echo "| ROM (flash): vectors + code + constants + .data image | $((text + data)) |"
  echo "| of which lib/ objects (.text + .rodata, from \`size -t libcraneopt_$name.a\`) | $libtext |"
  echo "| RAM: .data + .bss (lib/ itself: $libdata) | $((data + bss)) |"
  echo "| RAM: stack reservation (linker script) | $stk |"
  echo "| heap | 0 (no heap section; no allocator linked) |"
  echo
  echo "External references of lib/: $(echo "$undef" | tr '\n' ' ')"
  echo "Linked archive members: $(echo "$members" | sed 's/lib_a-//' | tr '\n' ' ')"
  echo
  echo "### Worst-case stack per public function, $title (GCC $(arm-none-eabi-gcc -dumpversion), -O2)"
  echo
  python3 "$ROOT/deploy/baremetal/stack_report.py" --build "$dir/CMakeFiles/craneopt_$name.dir" \
    --build "$dir/CMakeFiles/crane_$name.elf.dir" --elf "$ELF" --include "$ROOT/lib/include" \
    --stack-size "$stk" | tee "$dir/stack.md" || fail=1
  local warn
  warn=$(grep -c 'warning:' "$dir/build.log" || true)
  echo
  echo "Compiler warnings (not errors) in the build: $warn$( [ "$warn" != 0 ] && echo " ($(grep -o '\[-W[a-z=-]*\]' "$dir/build.log" | sort | uniq -c | tr -s ' ' | tr '\n' ' '))")"
  echo
  SUMMARY+=("| $title | $real | $((text + data)) | $libtext | $((data + bss)) | $(grep -oE '^Deepest public function: [0-9]+' "$dir/stack.md" | grep -oE '[0-9]+$') | $stk |")
}

# check_scan NAME DIR: the runtime's scan program (crane_runtime_scan) in its own image, lib/ in
# double: checks 1-4 on crane_scan_NAME.elf, the stack through the machine descriptors' function
# pointers bounded by the closed set of functions the descriptors point to.
check_scan() {
  local name=$1 dir=$2
  local elf=$dir/crane_scan_$name.elf map=$dir/crane_scan_$name.map slib=$dir/libcrane_runtime_scan_$name.a
  [ -f "$elf" ] || { echo "baremetal: $name: scan image $elf missing" >&2; fail=1; return; }
  local bad members badm
  bad=$(arm-none-eabi-nm "$elf" | awk '{print $NF}' | grep -E "$FORBIDDEN" || true)
  if [ -n "$bad" ]; then echo "baremetal: $name: FORBIDDEN symbols in the scan image: $bad" >&2; fail=1; fi
  members=$(sed -n '/^Archive member included/,/^Discarded input sections/p' "$map" | grep -oE 'lib[a-z_]+\.a\([^)]+\)' | sort -u)
  badm=$(echo "$members" | grep -E "$FORBIDDEN_MEMBERS" || true)
  if [ -n "$badm" ]; then echo "baremetal: $name: FORBIDDEN archive members in the scan image: $badm" >&2; fail=1; fi
  # the scan program references lib/, libm, memcpy/memset and libgcc's 64-bit integer to double
  # conversion (the cycle counter; the FPU converts only 32-bit integers)
  local allowed='^(acos|asin|atan|atan2|cos|sin|tan|exp|log|log2|pow|sqrt|hypot|fabs|fmin|fmax|ceil|floor|frexp|ldexp|memcpy|memset|__aeabi_ul2d)$'
  local defined undef extra
  defined=$( (arm-none-eabi-nm --defined-only "$slib"; arm-none-eabi-nm --defined-only "$dir/libcraneopt_$name.a") | awk 'NF==3{print $3}' | sort -u)
  undef=$(arm-none-eabi-nm -u "$slib" | awk 'NF==2{print $2}' | sort -u | grep -vxF -f <(echo "$defined") || true)
  extra=$(echo "$undef" | grep -vE "$allowed" | grep . || true)
  if [ -n "$extra" ]; then echo "baremetal: $name: the scan program references outside the allow-list: $extra" >&2; fail=1; fi
  local targets headers stk
  targets=$(grep -hE '^\s+\.[a-z_]+ = &[a-z_0-9]+,$' "$ROOT"/runtime/src/machine_*.c | sed 's/.*= &//; s/,$//' | sort -u | paste -sd, -)
  headers=$(for f in $(sed -n '/CRANE_RUNTIME_SCAN_FILES/,/)/p' "$ROOT/runtime/scan_sources.cmake" | grep -oE '[a-z_]+\.c'); do
              [ -f "$ROOT/runtime/include/craneruntime/${f%.c}.h" ] && echo "${f%.c}.h"; done | paste -sd, -)
  stk=$(arm-none-eabi-size -A "$elf" | awk '$1==".stack"{print $2}')
  echo "## Bare-metal scan program image, $name (crane_scan_$name.elf: the runtime's crane_runtime_scan over lib/ in double)"
  echo
  echo '```'
  arm-none-eabi-size "$elf" | sed "s#$dir/##"
  echo '```'
  echo
  echo "External references of the scan program: $(echo "$undef" | tr '\n' ' ')"
  echo
  python3 "$ROOT/deploy/baremetal/stack_report.py" --build "$dir/CMakeFiles/crane_runtime_scan_$name.dir" \
    --build "$dir/CMakeFiles/crane_scan_$name.elf.dir" --build "$dir/CMakeFiles/craneopt_$name.dir" --elf "$elf" \
    --include "$ROOT/runtime/include" --header-dir craneruntime --headers "$headers" --indirect-targets "$targets" \
    --stack-size "$stk" | tee "$dir/stack_scan.md" || fail=1
  echo
}

SUMMARY=()
build_image m7 arm-none-eabi-cortex-m7.cmake double "$B"
check_image "Cortex-M7 (FPv5-D16)" m7 double "$B"
check_scan m7 "$B"

build_image m4f arm-none-eabi-cortex-m4f.cmake float "$B-m4f"
check_image "Cortex-M4F (FPv4-SP-D16)" m4f float "$B-m4f"
# 5. no software double on the single-precision FPU, with the double build as the control
sd_float=$(soft_double "$ELF" "$MAP")
build_image m4f arm-none-eabi-cortex-m4f.cmake double "$B-m4d"
sd_double=$(soft_double "$ELF" "$MAP")
m4d_rom=$(arm-none-eabi-size -A "$ELF" | awk '$1==".isr_vector"||$1==".text"||$1==".ARM.exidx"||$1==".ARM.extab"||$1==".init_array"||$1==".fini_array"||$1==".data"{s+=$2} END{print s}')
m4d_lib=$(arm-none-eabi-size -t "$LIB" | awk '/TOTALS/{print $1}')
SUMMARY+=("| Cortex-M4F, control: lib/ in double (software double, not checked further) | double | $m4d_rom | $m4d_lib | | | |")
echo "### Software double on the Cortex-M4F"
echo
if [ -n "$sd_float" ]; then
  echo "baremetal: m4f: software double routines in the float image: $sd_float" >&2; fail=1
  echo "float image: FOUND $sd_float"
else
  echo "lib/ in float (\`crane_m4f.elf\`): **no** software double routine in \`nm\` or the link map."
fi
if [ -z "$sd_double" ]; then
  echo "baremetal: m4f: the double control image has no software double routine: the check is blind" >&2; fail=1
else
  echo "Control, the same lib/ in double for the M4 (\`$B-m4d\`, $(echo "$sd_double" | wc -w) routines): $sd_double" | sed "s#$ROOT/##"
fi
echo
echo "### Images side by side"
echo
echo "| image | lib/ real type | ROM [B] | of which lib/ [B] | RAM static [B] | deepest public function, stack [B] | stack reserved [B] |"
echo "|---|---|---:|---:|---:|---:|---:|"
printf '%s\n' "${SUMMARY[@]}"
echo
# 6. what double costs on the M4F, in instructions: one solve and one tick of each machine, traced
#    under qemu's user mode (deploy/baremetal/icount.py); skipped without qemu-arm-static.
M4FLAGS="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard"
if command -v qemu-arm-static >/dev/null; then
  echo "### Instructions executed (qemu-arm single-stepped trace, deploy/baremetal/icount.py)"
  echo
  python3 "$ROOT/deploy/baremetal/icount.py" \
    --lib "Cortex-M4F, lib/ in float:$B-m4f/libcraneopt_m4f.a:$M4FLAGS -DCRANE_REAL_FLOAT" \
    --lib "Cortex-M4F, lib/ in double (software double):$B-m4d/libcraneopt_m4f.a:$M4FLAGS" \
    --lib "Cortex-M7, lib/ in double (FPv5-D16):$B/libcraneopt_m7.a:-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard" \
    || fail=1
  echo
else
  echo "qemu-arm-static not installed: instruction counts skipped (apt-get install qemu-user-static)"
fi
if [ $fail != 0 ]; then echo "baremetal: FAILED" >&2; exit 1; fi
echo "baremetal: images link; no heap, stdio or OS calls; stack bounded and reserved; no software double in the M4F image"
