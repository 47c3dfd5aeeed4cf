# 64-bit ARM Linux controllers (Cortex-A53/A72 class boards, ARM industrial PCs).
#   cmake -S . -B build-aarch64 --toolchain cmake/toolchains/aarch64-linux-gnu.cmake
# Needs: apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user-static
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CRANE_CROSS_TRIPLET aarch64-linux-gnu)
set(CRANE_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
