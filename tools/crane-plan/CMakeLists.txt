# crane-plan: argument handling in its own library (fuzzed by fuzz/fuzz_crane_plan_args.c), main and
# output in crane_plan.c.
add_library(crane_plan_args STATIC crane_plan_args.c)
target_include_directories(crane_plan_args PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crane_plan_args PUBLIC craneopt)
crane_strict(crane_plan_args)

add_executable(crane-plan crane_plan.c)
target_link_libraries(crane-plan PRIVATE crane_plan_args craneopt)
# --scan-period: the runtime's own phase-entry checks and tc = auto search (craneruntime/plan.h)
if(TARGET crane_runtime_core)
  target_link_libraries(crane-plan PRIVATE crane_runtime_core)
  target_compile_definitions(crane-plan PRIVATE CRANE_PLAN_RUNTIME_CHECKS)
endif()
crane_strict(crane-plan)
install(TARGETS crane-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
