# Stand-alone libFuzzer build of the runtime's configuration loader and crane-plan's argument
# handling (tools/run_fuzz_all.sh configures it in build-fuzz-all/ with clang). The project itself
# is a subdirectory, built with the flags the script passes (-fsanitize=fuzzer-no-link,address,
# undefined in CMAKE_C_FLAGS: every library is coverage-instrumented for libFuzzer); the fuzz
# executables add the libFuzzer driver. The CAN decoder's target stays in can/fuzz/.
cmake_minimum_required(VERSION 3.20)
project(craneopt_fuzz LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CRANE_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(CRANE_BUILD_TOOLS ON CACHE BOOL "" FORCE)
set(CRANE_WITH_CAN ON CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. craneopt)

set(CRANE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)

add_executable(fuzz_runtime_config fuzz_runtime_config.c)
target_link_libraries(fuzz_runtime_config PRIVATE crane_runtime_core)
add_executable(fuzz_crane_plan_args fuzz_crane_plan_args.c)
target_link_libraries(fuzz_crane_plan_args PRIVATE crane_plan_args)
foreach(t fuzz_runtime_config fuzz_crane_plan_args)
  crane_strict(${t})
  target_compile_options(${t} PRIVATE ${CRANE_FUZZ_FLAGS})
  target_link_options(${t} PRIVATE ${CRANE_FUZZ_FLAGS})
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
