# cmocka tests of the runtime: program (state machine, every transition and fault reaction with its
# cycle count) against the CAN memory double, configuration validation, and the CLI.
find_library(CMOCKA_RT_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_RT_INCLUDE_DIR cmocka.h REQUIRED)
foreach(name program config feedback shaper)
  add_executable(test_runtime_${name} test_runtime_${name}.c)
  target_include_directories(test_runtime_${name} PRIVATE ${CMOCKA_RT_INCLUDE_DIR})
  target_link_libraries(test_runtime_${name} PRIVATE crane_runtime_core ${CMOCKA_RT_LIBRARY} m)
  target_compile_definitions(test_runtime_${name} PRIVATE CRANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  crane_strict(test_runtime_${name})
  add_test(NAME runtime_${name} COMMAND test_runtime_${name})
endforeach()
add_test(NAME runtime_check_config
  COMMAND $<TARGET_FILE:crane-runtime> --check-config --config ${PROJECT_SOURCE_DIR}/config/runtime.ini)
add_test(NAME runtime_memory_run
  COMMAND $<TARGET_FILE:crane-runtime> --config ${PROJECT_SOURCE_DIR}/config/runtime.ini --interface memory
          --no-lcm --cycles 200 --timebase realtime --quiet)
