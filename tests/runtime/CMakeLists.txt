# cmocka tests of the runtime: program (state machine, every transition and fault reaction with its
# cycle count) against the CAN memory double, configuration validation, a third machine defined in
# the test only (test_runtime_machine.c: the descriptor is the seam), and the CLI.
find_library(CMOCKA_RT_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_RT_INCLUDE_DIR cmocka.h REQUIRED)
# The shaper's tests link the scan program alone (no CAN layer, no inih): the layers are one-way.
foreach(name program config feedback shaper checks machine opcmd plan plan_lift estimate nmt sdo fresh cia402)
  add_executable(test_runtime_${name} test_runtime_${name}.c)
  target_include_directories(test_runtime_${name} PRIVATE ${CMOCKA_RT_INCLUDE_DIR})
  if(name STREQUAL "shaper")
    target_link_libraries(test_runtime_${name} PRIVATE crane_runtime_scan ${CMOCKA_RT_LIBRARY} m)
  else()
    target_link_libraries(test_runtime_${name} PRIVATE crane_runtime_core ${CMOCKA_RT_LIBRARY} m)
  endif()
  target_compile_definitions(test_runtime_${name} PRIVATE CRANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  crane_strict(test_runtime_${name})
  add_test(NAME runtime_${name} COMMAND test_runtime_${name})
endforeach()
# mkstemp, chdir, getcwd
set_source_files_properties(test_runtime_checks.c PROPERTIES COMPILE_DEFINITIONS _POSIX_C_SOURCE=200809L)
# The executive's helpers and the LCM telemetry module (LCM's in-process memq:// provider only).
add_executable(test_runtime_exec test_runtime_exec.c)
target_include_directories(test_runtime_exec PRIVATE ${CMOCKA_RT_INCLUDE_DIR})
target_link_libraries(test_runtime_exec PRIVATE crane_runtime_io ${CMOCKA_RT_LIBRARY} m)
crane_strict(test_runtime_exec)
add_test(NAME runtime_exec COMMAND test_runtime_exec)
set_source_files_properties(test_runtime_exec.c PROPERTIES COMPILE_DEFINITIONS _POSIX_C_SOURCE=200809L)
set_tests_properties(runtime_exec PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")
add_test(NAME runtime_check_config
  COMMAND $<TARGET_FILE:crane-runtime> --check-config --config ${PROJECT_SOURCE_DIR}/config/runtime.ini)
add_test(NAME runtime_memory_run
  COMMAND $<TARGET_FILE:crane-runtime> --config ${PROJECT_SOURCE_DIR}/config/runtime.ini --interface memory
          --no-lcm --cycles 200 --timebase realtime --quiet)
# The command line: usage/configuration/run-time errors, scripts, stdin, statistics, histogram,
# SIGTERM, LCM on memq:// (tests/cli/test_runtime_cli.sh).
add_test(NAME runtime_cli
  COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/test_runtime_cli.sh $<TARGET_FILE:crane-runtime> ${PROJECT_SOURCE_DIR}/config
          ${CRANE_RT_PYTHON})
# tc = auto: the phase-entry scan's instruction count (callgrind; Release builds: valgrind cannot run
# the sanitizer build) within the bound of docs/RUNTIME.md "tc = auto".
find_program(CRANE_VALGRIND valgrind)
# Instruction counts mean the optimised host build only: not the coverage (-O0) or cross builds
# (`ctest --test-dir build -L cost`).
if(CRANE_VALGRIND AND TARGET crane-scan-cost AND NOT CRANE_SANITIZE AND NOT CMAKE_CROSSCOMPILING
   AND (CMAKE_BUILD_TYPE STREQUAL "Release"))
  add_test(NAME runtime_tc_auto_cost
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tc_auto_cost.sh $<TARGET_FILE:crane-scan-cost> ${PROJECT_SOURCE_DIR} 200000000)
  set_tests_properties(runtime_tc_auto_cost PROPERTIES LABELS cost TIMEOUT 600) # ~2 min under valgrind
  # The planning state: every scan of a cycle with tc = auto, both lifts (docs/RUNTIME.md "Planning state").
  add_test(NAME runtime_plan_step_cost
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plan_step_cost.sh $<TARGET_FILE:crane-scan-cost> ${PROJECT_SOURCE_DIR} 20000000)
  set_tests_properties(runtime_plan_step_cost PROPERTIES LABELS cost TIMEOUT 1800) # ~5 min of CPU under valgrind
endif()
