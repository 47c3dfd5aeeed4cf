# Bare-metal Cortex-M7 image of the planner core (lib/): proves lib/ is freestanding-clean.
#
#   cmake -S deploy/baremetal -B build-m7 --toolchain cmake/toolchains/arm-none-eabi-cortex-m7.cmake
#   cmake --build build-m7        # or: tools/check_baremetal.sh (build + link-map check + tables)
#
# A separate project (not add_subdirectory(lib)): lib/CMakeLists.txt builds a host/Linux library
# (PIC, -lm as a link item, install rules). Here every lib/src/*.c is compiled with the same
# warnings-as-errors flags as everywhere else, plus -fstack-usage and -fcallgraph-info=su for the
# worst-case stack table, and linked with newlib-nano's libm but without any syscall stubs
# (no -lnosys, no -lc beyond what libm itself needs), so any OS call is an undefined symbol.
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

# The crane parameters, generated on the host exactly as lib/CMakeLists.txt does.
set(CRANE_DEFAULTS_C ${CMAKE_CURRENT_BINARY_DIR}/generated/crane_defaults.c)
add_custom_command(
  OUTPUT ${CRANE_DEFAULTS_C}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND ${Python3_EXECUTABLE} ${CRANE_ROOT}/tools/gen_crane_defaults.py
          ${CRANE_ROOT}/config/crane.ini ${CRANE_DEFAULTS_C}
  DEPENDS ${CRANE_ROOT}/tools/gen_crane_defaults.py ${CRANE_ROOT}/config/crane.ini)

file(GLOB CRANE_LIB_SOURCES CONFIGURE_DEPENDS ${CRANE_ROOT}/lib/src/*.c)
add_library(craneopt_m7 STATIC ${CRANE_LIB_SOURCES} ${CRANE_DEFAULTS_C})
target_include_directories(craneopt_m7 PUBLIC ${CRANE_ROOT}/lib/include PRIVATE ${CRANE_ROOT}/lib/src)
# -fno-math-errno: the library never reads errno (it checks finiteness itself), so sqrt/fabs/fmin
# become single FPU instructions instead of libm calls that would also drag in newlib's reent data.
target_compile_options(craneopt_m7 PRIVATE ${CRANE_WARNINGS} -fno-math-errno
  -fstack-usage -fcallgraph-info=su)
add_executable(crane_m7.elf startup.c main.c)
target_compile_options(crane_m7.elf PRIVATE ${CRANE_WARNINGS} -fno-math-errno
  -fstack-usage -fcallgraph-info=su)
target_link_libraries(crane_m7.elf PRIVATE craneopt_m7 m)
target_link_options(crane_m7.elf PRIVATE
  -T${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld -Wl,--defsym=CRANE_STACK_SIZE=${CRANE_STACK_SIZE}
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/crane_m7.map -Wl,--cref -Wl,--no-warn-rwx-segments)
set_target_properties(crane_m7.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld)
add_custom_command(TARGET crane_m7.elf POST_BUILD
  COMMAND ${CMAKE_SIZE} -A -x $<TARGET_FILE:crane_m7.elf> > ${CMAKE_CURRENT_BINARY_DIR}/crane_m7.size
  COMMAND ${CMAKE_SIZE} $<TARGET_FILE:crane_m7.elf>)
