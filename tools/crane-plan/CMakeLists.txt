add_executable(crane-plan crane_plan.c)
target_link_libraries(crane-plan PRIVATE craneopt)
crane_strict(crane-plan)
install(TARGETS crane-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
