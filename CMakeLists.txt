cmake_minimum_required(VERSION 3.20)
project(craneopt VERSION 0.1.0 LANGUAGES C)

# Strict C11 everywhere; warnings are errors in every target this project owns.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CRANE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (test build)" OFF)
option(CRANE_BUILD_TESTS "Build the cmocka unit tests" ON)

# The library's real type (craneopt/real.h; docs/DEPLOYMENT.md section 3): double, or float for
# controllers whose FPU has single precision only. can/, runtime/, crane-plan and the benches hold
# the library's values in double, so a float build is lib/ and its unit tests only.
set(CRANE_REAL double CACHE STRING "Real type of lib/: double (default) or float")
set_property(CACHE CRANE_REAL PROPERTY STRINGS double float)
if(NOT CRANE_REAL MATCHES "^(double|float)$")
  message(FATAL_ERROR "CRANE_REAL must be double or float, not '${CRANE_REAL}'")
endif()
if(CRANE_REAL STREQUAL "float")
  set(CRANE_DOUBLE_PARTS OFF)
else()
  set(CRANE_DOUBLE_PARTS ON)
endif()
option(CRANE_BUILD_TOOLS "Build the host tools (crane-plan)" ${CRANE_DOUBLE_PARTS})
option(CRANE_WITH_CAN "Build the CAN layer (can/)" ${CRANE_DOUBLE_PARTS})
option(CRANE_WITH_RUNTIME "Build the runtime (runtime/, needs can/)" ${CRANE_DOUBLE_PARTS})
if((CRANE_REAL STREQUAL "float") AND (CRANE_BUILD_TOOLS OR CRANE_WITH_CAN OR CRANE_WITH_RUNTIME))
  message(FATAL_ERROR "CRANE_REAL=float builds lib/ and its unit tests only: can/, runtime/ and "
    "crane-plan are double-only (docs/DEPLOYMENT.md section 3). Configure a fresh build directory, "
    "or pass -DCRANE_WITH_CAN=OFF -DCRANE_WITH_RUNTIME=OFF -DCRANE_BUILD_TOOLS=OFF.")
endif()

set(CRANE_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wpedantic -Werror)
set(CRANE_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# Applies the project's warning (and, when enabled, sanitizer) flags to a target.
function(crane_strict target)
  target_compile_options(${target} PRIVATE ${CRANE_WARNINGS})
  if(CRANE_SANITIZE)
    target_compile_options(${target} PRIVATE ${CRANE_SANITIZE_FLAGS})
    target_link_options(${target} PRIVATE ${CRANE_SANITIZE_FLAGS})
  endif()
endfunction()

find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The interpreter for build-time generators: the project's venv when the Makefile passes it
# (cantools lives there); the stdlib-only generators work with any Python 3.
set(CRANE_PYTHON ${Python3_EXECUTABLE} CACHE FILEPATH "Python interpreter for build-time code generation")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(GNUInstallDirs)
add_subdirectory(lib)
if(CRANE_WITH_CAN AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)
endif()
if(CRANE_WITH_RUNTIME AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/CMakeLists.txt)
  add_subdirectory(runtime)
endif()
if(CRANE_BUILD_TOOLS)
  add_subdirectory(tools/crane-plan)
  if(TARGET crane_runtime_core)
    add_subdirectory(tools/offline-loop)
  endif()
endif()
if(CRANE_DOUBLE_PARTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(CRANE_BUILD_TESTS)
  enable_testing()
  if(CRANE_DOUBLE_PARTS)
    add_subdirectory(tests)
  else()
    add_subdirectory(tests/unit)
  endif()
endif()

# Package export: find_package(craneopt) and pkg-config craneopt.
include(CMakePackageConfigHelpers)
install(EXPORT craneoptTargets NAMESPACE craneopt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/craneopt)
configure_package_config_file(cmake/craneoptConfig.cmake.in
  ${CMAKE_BINARY_DIR}/craneoptConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/craneopt)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/craneoptConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/craneoptConfig.cmake ${CMAKE_BINARY_DIR}/craneoptConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/craneopt)
configure_file(cmake/craneopt.pc.in ${CMAKE_BINARY_DIR}/craneopt.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/craneopt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
