# lib/: the maths. Pure C11, no I/O, no heap, no state.
# The compiled-in defaults come from config/crane.ini through the one schema (config/config.cmake).
include(${PROJECT_SOURCE_DIR}/config/config.cmake)
set(CRANE_DEFAULTS_C ${CMAKE_CURRENT_BINARY_DIR}/generated/crane_defaults.c)
crane_config_lib_defaults(${CRANE_DEFAULTS_C})

add_library(craneopt STATIC
  src/status.c src/trajectory.c src/trajectory_smooth.c src/bridge.c src/harbour.c src/planner.c src/obstacles.c ${CRANE_DEFAULTS_C})
target_include_directories(craneopt
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(craneopt PUBLIC m)
crane_strict(craneopt)
set_target_properties(craneopt PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Single precision (craneopt/real.h). PUBLIC: the struct layouts change, so every consumer must
# compile with the same definition (craneopt.pc carries it as well). -Wdouble-promotion makes any
# double operation left in the float library a build error.
if(CRANE_REAL STREQUAL "float")
  target_compile_definitions(craneopt PUBLIC CRANE_REAL_FLOAT)
  target_compile_options(craneopt PRIVATE -Wdouble-promotion)
  # The generated defaults are plain decimal assignments written by config/gen_config.py for
  # either type; here its literals are read as float literals (each rounded once, as CRANE_R does).
  set_source_files_properties(${CRANE_DEFAULTS_C} PROPERTIES COMPILE_OPTIONS -fsingle-precision-constant)
  set(CRANE_PC_CFLAGS " -DCRANE_REAL_FLOAT" PARENT_SCOPE)
endif()

install(TARGETS craneopt EXPORT craneoptTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/craneopt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
