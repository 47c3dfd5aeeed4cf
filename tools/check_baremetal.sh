#!/usr/bin/env bash
# Freestanding core check: builds lib/ into the bare-metal Cortex-M7 image (deploy/baremetal/),
# proves from the linked image that it has no heap, no stdio and no OS calls, and prints the ROM/RAM
# footprint and the worst-case stack of every public function (docs/DEPLOYMENT.md).
#
#   tools/check_baremetal.sh [build-dir]          default build-baremetal/
#
# The checks, each fatal:
#   1. The image links against newlib-nano's libm without any syscall stubs (no -lnosys, no
#      _sbrk/_write of our own): any OS call would be an undefined symbol and fail the link.
#   2. No symbol of the heap, stdio, exit/abort/assert or the newlib syscall layer is defined or
#      referenced anywhere in the image (arm-none-eabi-nm), and no such archive member is named in
#      the link map.
#   3. lib/'s own objects reference nothing outside lib/ except an allow-list of libm functions and
#      memcpy/memset (struct copies): checked on the static library with nm -u.
#   4. Every public function has a bounded worst-case stack (no recursion, no dynamic frames, no
#      indirect calls) that fits the linker's stack reservation (deploy/baremetal/stack_report.py).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build-baremetal}
case $B in /*) ;; *) B=$PWD/$B ;; esac
STACK=${CRANE_STACK_SIZE:-4096}
for t in arm-none-eabi-gcc arm-none-eabi-nm arm-none-eabi-size arm-none-eabi-objdump; do
  command -v $t >/dev/null || { echo "baremetal: $t missing: apt-get install --no-install-recommends gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi" >&2; exit 1; }
done
[ -f /usr/lib/arm-none-eabi/newlib/thumb/v7e-m+dp/hard/libc_nano.a ] || [ -d /usr/lib/arm-none-eabi/lib ] \
  || { echo "baremetal: newlib missing: apt-get install libnewlib-arm-none-eabi" >&2; exit 1; }

cmake -S "$ROOT/deploy/baremetal" -B "$B" --toolchain "$ROOT/cmake/toolchains/arm-none-eabi-cortex-m7.cmake" \
  -DCRANE_STACK_SIZE="$STACK" >"$B.log" 2>&1 || { cat "$B.log"; exit 1; }
mkdir -p "$B"; mv "$B.log" "$B/configure.log"
cmake --build "$B" >"$B/build.log" 2>&1 || { tail -40 "$B/build.log"; echo "baremetal: build/link FAILED" >&2; exit 1; }
ELF=$B/crane_m7.elf
MAP=$B/crane_m7.map
LIB=$B/libcraneopt_m7.a
fail=0

# 2. forbidden symbols in the image, and forbidden archive members in the map
FORBIDDEN='^_?(malloc|free|calloc|realloc|memalign|_malloc_r|_free_r|_calloc_r|_realloc_r|_?sbrk|_sbrk_r|__malloc_.*|printf|iprintf|fprintf|sprintf|snprintf|vprintf|vfprintf|_vfprintf_r|_printf_r|puts|putchar|fputs|fwrite|fopen|fclose|fflush|stdout|stderr|stdin|__sinit|_write|_write_r|_read|_read_r|_open|_close|_lseek|_fstat|_isatty|_kill|_getpid|_exit|exit|abort|__assert_func|_gettimeofday|_times|_link|_unlink|_system|_fork|_execve|_wait|signal|raise)$'
bad=$(arm-none-eabi-nm "$ELF" | awk '{print $NF}' | grep -E "$FORBIDDEN" || true)
if [ -n "$bad" ]; then echo "baremetal: FORBIDDEN symbols in the image: $bad" >&2; fail=1; fi
members=$(sed -n '/^Archive member included/,/^Discarded input sections/p' "$MAP" | grep -oE 'lib[a-z_]+\.a\([^)]+\)' | sort -u)
badm=$(echo "$members" | grep -E '\((lib_a-)?(malloc|mallocr|nano-mallocr|sbrk|sbrkr|printf|vfprintf|nano-vfprintf|puts|fwrite|stdio|findfp|writer|syscalls|exit|abort|assert)[a-z_]*\.o\)' || true)
if [ -n "$badm" ]; then echo "baremetal: FORBIDDEN archive members linked: $badm" >&2; fail=1; fi

# 3. lib/'s external references: libm and the compiler's memcpy/memset only
ALLOWED='^(acos|asin|atan|atan2|cos|sin|tan|exp|log|log2|pow|sqrt|hypot|fabs|fmin|fmax|ceil|floor|memcpy|memset)$'
defined=$(arm-none-eabi-nm --defined-only "$LIB" | awk 'NF==3{print $3}' | sort -u)
undef=$(arm-none-eabi-nm -u "$LIB" | awk 'NF==2{print $2}' | sort -u | grep -vxF -f <(echo "$defined") || true)
extra=$(echo "$undef" | grep -vE "$ALLOWED" | grep . || true)
if [ -n "$extra" ]; then echo "baremetal: lib/ references outside the allow-list: $extra" >&2; fail=1; fi

echo "## Bare-metal Cortex-M7 image ($(arm-none-eabi-gcc -dumpversion), newlib-nano, -O2)"
echo
echo '```'
arm-none-eabi-size "$ELF" | sed "s#$B/##"
echo '```'
echo
text=$(arm-none-eabi-size -A "$ELF" | awk '$1==".isr_vector"||$1==".text"||$1==".ARM.exidx"||$1==".ARM.extab"||$1==".init_array"||$1==".fini_array"{s+=$2} END{print s}')
data=$(arm-none-eabi-size -A "$ELF" | awk '$1==".data"{print $2}')
bss=$(arm-none-eabi-size -A "$ELF" | awk '$1==".bss"{print $2}')
stk=$(arm-none-eabi-size -A "$ELF" | awk '$1==".stack"{print $2}')
libtext=$(arm-none-eabi-size -t "$LIB" | awk '/TOTALS/{print $1}')
libdata=$(arm-none-eabi-size -t "$LIB" | awk '/TOTALS/{print $2 + $3}')
echo "| | bytes |"
echo "|---|---:|"
echo "| ROM (flash): vectors + code + constants + .data image | $((text + data)) |"
echo "| of which lib/ objects (.text + .rodata, from \`size -t libcraneopt_m7.a\`) | $libtext |"
echo "| RAM: .data + .bss (lib/ itself: $libdata) | $((data + bss)) |"
echo "| RAM: stack reservation (linker script) | $stk |"
echo "| heap | 0 (no heap section; no allocator linked) |"
echo
echo "External references of lib/: $(echo "$undef" | tr '\n' ' ')"
echo "Linked archive members: $(echo "$members" | sed 's/lib_a-//' | tr '\n' ' ')"
echo
echo "### Worst-case stack per public function (GCC $(arm-none-eabi-gcc -dumpversion), -O2)"
echo
python3 "$ROOT/deploy/baremetal/stack_report.py" --build "$B" --elf "$ELF" --include "$ROOT/lib/include" \
  --stack-size "$stk" || fail=1
warn=$(grep -c 'warning:' "$B/build.log" || true)
echo
echo "Compiler warnings (not errors) in the build: $warn$( [ "$warn" != 0 ] && echo " ($(grep -o '\[-W[a-z=-]*\]' "$B/build.log" | sort | uniq -c | tr -s ' ' | tr '\n' ' '))")"
if [ $fail != 0 ]; then echo "baremetal: FAILED" >&2; exit 1; fi
echo
echo "baremetal: image links; no heap, stdio or OS calls; stack bounded and reserved"
