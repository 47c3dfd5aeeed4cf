# Bare-metal Cortex-M4F: single-precision FPU only (FPv4-SP-D16, e.g. STM32F4, Kinetis K, SAM4E);
# double is emulated there in software, so this target builds lib/ in float (-DCRANE_REAL=float).
# Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi
#   cmake -S deploy/baremetal -B build-m4f --toolchain cmake/toolchains/arm-none-eabi-cortex-m4f.cmake -DCRANE_REAL=float
# Builds only static libraries and the one freestanding image; nothing runs on the host.
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)
set(CRANE_BM_NAME m4f)
set(CRANE_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
