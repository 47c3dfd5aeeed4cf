# Stand-alone build of can/ for libFuzzer (used by tools/run_fuzz.sh), so the fuzz
# build depends on nothing outside can/ and builds with clang whatever else the
# top-level project contains.
cmake_minimum_required(VERSION 3.20)
project(cranecan_fuzz LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CRANE_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wpedantic -Werror)
function(crane_strict target)
  target_compile_options(${target} PRIVATE ${CRANE_WARNINGS})
endfunction()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CRANE_BUILD_TESTS OFF)
set(CRANE_CAN_FUZZ ON CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. can)
