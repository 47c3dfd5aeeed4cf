# The bare-metal arm-none-eabi settings the Cortex-M toolchain files share; each sets
# CMAKE_SYSTEM_PROCESSOR, CRANE_BM_NAME and CRANE_MCU_FLAGS (its CPU and FPU) and includes this.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar CACHE FILEPATH "cross ar")
set(CMAKE_RANLIB arm-none-eabi-ranlib CACHE FILEPATH "cross ranlib")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "cross size")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "cross nm")

set(CMAKE_C_FLAGS_INIT "${CRANE_MCU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${CRANE_MCU_FLAGS}")
# newlib-nano's specs, no startup files (deploy/baremetal brings its own), no host libraries
set(CMAKE_EXE_LINKER_FLAGS_INIT "${CRANE_MCU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")
# The compiler check links a test program; a static library needs no startup code or linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
