# Bare-metal Cortex-M7 with the double-precision FPU (FPv5-D16, e.g. STM32F7/H7, i.MX RT).
# Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi
#   cmake -S deploy/baremetal -B build-m7 --toolchain cmake/toolchains/arm-none-eabi-cortex-m7.cmake
# Builds only static libraries and the one freestanding image; nothing runs on the host.
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(CRANE_BM_NAME m7)
set(CRANE_MCU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
