# 32-bit ARM Linux controllers with a hardware FPU (ARMv7-A, Cortex-A7/A8/A9, e.g. many PLC-class
# boards). Debian's armhf ABI: -march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard (the compiler default).
#   cmake -S . -B build-armhf --toolchain cmake/toolchains/arm-linux-gnueabihf.cmake
# Needs: apt-get install gcc-arm-linux-gnueabihf libc6-dev-armhf-cross qemu-user-static
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CRANE_CROSS_TRIPLET arm-linux-gnueabihf)
set(CRANE_CROSS_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
