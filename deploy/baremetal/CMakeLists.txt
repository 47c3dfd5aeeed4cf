# Bare-metal images of the planner core (lib/) and, in double, of the runtime's scan program
# (crane_scan_<name>.elf): prove both are freestanding-clean.
#
#   cmake -S deploy/baremetal -B build-m7 --toolchain cmake/toolchains/arm-none-eabi-cortex-m7.cmake
#   cmake -S deploy/baremetal -B build-m4f --toolchain cmake/toolchains/arm-none-eabi-cortex-m4f.cmake -DCRANE_REAL=float
#   cmake --build build-m7        # or: tools/check_baremetal.sh (both images + link-map checks + tables)
#
# A separate project (not add_subdirectory(lib)): lib/CMakeLists.txt builds a host/Linux library
# (PIC, -lm as a link item, install rules). Here every lib/src/*.c is compiled with the same
# warnings-as-errors flags as everywhere else, plus -fstack-usage and -fcallgraph-info=su for the
# worst-case stack table, and linked with newlib-nano's libm but without any syscall stubs
# (no -lnosys, no -lc beyond what libm itself needs), so any OS call is an undefined symbol.
# The toolchain file names the image (CRANE_BM_NAME: m7, m4f); CRANE_REAL picks lib/'s real type.
cmake_minimum_required(VERSION 3.20)
project(craneopt_baremetal LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

get_filename_component(CRANE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(CRANE_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wpedantic -Werror)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(CRANE_STACK_SIZE 4096 CACHE STRING "stack reserved by the linker script [bytes]")
if(NOT CRANE_BM_NAME)
  set(CRANE_BM_NAME m7)
endif()
set(CRANE_REAL double CACHE STRING "Real type of lib/ (craneopt/real.h): double or float")
if(NOT CRANE_REAL MATCHES "^(double|float)$")
  message(FATAL_ERROR "CRANE_REAL must be double or float, not '${CRANE_REAL}'")
endif()
# In float every double operation is an error (-Wdouble-promotion): on a single-precision FPU it
# would be a call into libgcc's software double.
if(CRANE_REAL STREQUAL "float")
  set(CRANE_REAL_DEFS CRANE_REAL_FLOAT)
  list(APPEND CRANE_WARNINGS -Wdouble-promotion)
else()
  set(CRANE_REAL_DEFS)
endif()

# The crane parameters, generated on the host exactly as lib/CMakeLists.txt does.
set(CRANE_DEFAULTS_C ${CMAKE_CURRENT_BINARY_DIR}/generated/crane_defaults.c)
include(${CRANE_ROOT}/config/config.cmake)
crane_config_lib_defaults(${CRANE_DEFAULTS_C})

file(GLOB CRANE_LIB_SOURCES CONFIGURE_DEPENDS ${CRANE_ROOT}/lib/src/*.c)
set(LIB craneopt_${CRANE_BM_NAME})
set(ELF crane_${CRANE_BM_NAME}.elf)
add_library(${LIB} STATIC ${CRANE_LIB_SOURCES} ${CRANE_DEFAULTS_C})
target_include_directories(${LIB} PUBLIC ${CRANE_ROOT}/lib/include PRIVATE ${CRANE_ROOT}/lib/src)
target_compile_definitions(${LIB} PUBLIC ${CRANE_REAL_DEFS})
if(CRANE_REAL STREQUAL "float")
  # the generated defaults' decimal literals read as float literals (as in lib/CMakeLists.txt)
  set_source_files_properties(${CRANE_DEFAULTS_C} PROPERTIES COMPILE_OPTIONS -fsingle-precision-constant)
endif()
# -fno-math-errno: the library never reads errno (it checks finiteness itself), so sqrt/fabs/fmin
# become single FPU instructions instead of libm calls that would also drag in newlib's reent data.
target_compile_options(${LIB} PRIVATE ${CRANE_WARNINGS} -fno-math-errno
  -fstack-usage -fcallgraph-info=su)
add_executable(${ELF} startup.c main.c)
target_compile_options(${ELF} PRIVATE ${CRANE_WARNINGS} -fno-math-errno
  -fstack-usage -fcallgraph-info=su)
target_link_libraries(${ELF} PRIVATE ${LIB} m)
target_link_options(${ELF} PRIVATE
  -T${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld -Wl,--defsym=CRANE_STACK_SIZE=${CRANE_STACK_SIZE}
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/crane_${CRANE_BM_NAME}.map -Wl,--cref -Wl,--no-warn-rwx-segments)
set_target_properties(${ELF} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld)
add_custom_command(TARGET ${ELF} POST_BUILD
  COMMAND ${CMAKE_SIZE} -A -x $<TARGET_FILE:${ELF}> > ${CMAKE_CURRENT_BINARY_DIR}/crane_${CRANE_BM_NAME}.size
  COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${ELF}>)

# The scan program of runtime/ (crane_runtime_scan, runtime/scan_sources.cmake) in its own image,
# lib/ in double only: the runtime is double throughout. Built with lib/'s flags, its own stack
# reservation (the phase entry's plan and gain table live on the stack).
if(CRANE_REAL STREQUAL "double")
  include(${CRANE_ROOT}/runtime/scan_sources.cmake)
  list(TRANSFORM CRANE_RUNTIME_SCAN_FILES PREPEND ${CRANE_ROOT}/runtime/src/ OUTPUT_VARIABLE CRANE_SCAN_SOURCES)
  set(SCAN crane_runtime_scan_${CRANE_BM_NAME})
  set(SCAN_ELF crane_scan_${CRANE_BM_NAME}.elf)
  set(CRANE_SCAN_STACK_SIZE 16384 CACHE STRING "stack reserved in the scan image [bytes]")
  # The DBC's wire limits (cranecan/wire_gen.h), generated on the host as can/CMakeLists.txt does
  # (gen_can.py needs cantools: the project's venv).
  if(EXISTS ${CRANE_ROOT}/.venv/bin/python)
    set(CRANE_GEN_PYTHON ${CRANE_ROOT}/.venv/bin/python CACHE FILEPATH "Python with cantools")
  else()
    set(CRANE_GEN_PYTHON ${Python3_EXECUTABLE} CACHE FILEPATH "Python with cantools")
  endif()
  set(CRANE_CAN_GEN ${CMAKE_CURRENT_BINARY_DIR}/can-generated)
  add_custom_command(OUTPUT ${CRANE_CAN_GEN}/cranecan/wire_gen.h
    COMMAND ${CRANE_GEN_PYTHON} ${CRANE_ROOT}/can/gen/gen_can.py ${CRANE_ROOT}/can/crane.dbc ${CRANE_CAN_GEN}
    DEPENDS ${CRANE_ROOT}/can/crane.dbc ${CRANE_ROOT}/can/gen/gen_can.py
    COMMENT "gen_can.py: the wire limits of crane.dbc" VERBATIM)
  add_custom_target(crane_can_wire_${CRANE_BM_NAME} DEPENDS ${CRANE_CAN_GEN}/cranecan/wire_gen.h)
  add_library(${SCAN} STATIC ${CRANE_SCAN_SOURCES})
  add_dependencies(${SCAN} crane_can_wire_${CRANE_BM_NAME})
  target_include_directories(${SCAN} PUBLIC ${CRANE_ROOT}/runtime/include ${CRANE_CAN_GEN})
  target_link_libraries(${SCAN} PUBLIC ${LIB})
  target_compile_options(${SCAN} PRIVATE ${CRANE_WARNINGS} -fno-math-errno -fstack-usage -fcallgraph-info=su)
  add_executable(${SCAN_ELF} startup.c scan_main.c ${CRANE_ROOT}/deploy/scan_cost/perfect_plant.c)
  target_include_directories(${SCAN_ELF} PRIVATE ${CRANE_ROOT}/deploy/scan_cost)
  target_compile_options(${SCAN_ELF} PRIVATE ${CRANE_WARNINGS} -fno-math-errno -fstack-usage -fcallgraph-info=su)
  target_link_libraries(${SCAN_ELF} PRIVATE ${SCAN} ${LIB} m)
  target_link_options(${SCAN_ELF} PRIVATE
    -T${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld -Wl,--defsym=CRANE_STACK_SIZE=${CRANE_SCAN_STACK_SIZE}
    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/crane_scan_${CRANE_BM_NAME}.map -Wl,--cref -Wl,--no-warn-rwx-segments)
  set_target_properties(${SCAN_ELF} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld)
endif()
