# runtime/: crane-runtime, the PLC-style cyclic executive (docs/RUNTIME.md).
# Needs the CAN layer (can/), inih (libinih-dev) and LCM (the lcm wheel in the venv).
enable_testing()  # the top level enables testing only after add_subdirectory(runtime)

if(NOT TARGET crane_can)
  message(STATUS "runtime: skipped (needs the CAN layer, CRANE_WITH_CAN=ON)")
  return()
endif()

# LCM from the PyPI wheel: lcmConfig.cmake and lcm-gen live in the venv's site-packages.
if(CRANE_PYTHON)
  set(CRANE_RT_PYTHON ${CRANE_PYTHON})
else()
  set(CRANE_RT_PYTHON ${Python3_EXECUTABLE})
endif()
execute_process(
  COMMAND ${CRANE_RT_PYTHON} -c "import lcm,os;print(os.path.dirname(os.path.dirname(lcm.__file__)))"
  OUTPUT_VARIABLE CRANE_LCM_SITE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _lcm_rc)
if(NOT _lcm_rc EQUAL 0)
  message(FATAL_ERROR "runtime: python lcm not importable by ${CRANE_RT_PYTHON} (pip install lcm==1.5.3)")
endif()
list(APPEND CMAKE_PREFIX_PATH ${CRANE_LCM_SITE})
find_package(lcm REQUIRED)
find_program(CRANE_LCM_GEN lcm-gen PATHS ${CRANE_LCM_SITE}/bin NO_DEFAULT_PATH REQUIRED)
find_library(INIH_LIBRARY inih REQUIRED)
find_path(INIH_INCLUDE_DIR ini.h REQUIRED)

# LCM types: C for the runtime, Python for the tests, generated at build time.
set(CRANE_LCM_TYPES telemetry_t event_t command_t)
set(CRANE_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)
set(CRANE_LCM_C)
set(CRANE_LCM_LCM)
foreach(t ${CRANE_LCM_TYPES})
  list(APPEND CRANE_LCM_C ${CRANE_LCM_GEN_DIR}/c/craneruntime_${t}.c)
  list(APPEND CRANE_LCM_LCM ${CMAKE_CURRENT_SOURCE_DIR}/lcm/${t}.lcm)
endforeach()
add_custom_command(
  OUTPUT ${CRANE_LCM_C} ${CRANE_LCM_GEN_DIR}/python/craneruntime/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRANE_LCM_GEN_DIR}/c ${CRANE_LCM_GEN_DIR}/python
  COMMAND ${CRANE_LCM_GEN} -c --c-cpath ${CRANE_LCM_GEN_DIR}/c --c-hpath ${CRANE_LCM_GEN_DIR}/c ${CRANE_LCM_LCM}
  COMMAND ${CRANE_LCM_GEN} -p --ppath ${CRANE_LCM_GEN_DIR}/python ${CRANE_LCM_LCM}
  DEPENDS ${CRANE_LCM_LCM}
  COMMENT "lcm-gen: C and Python telemetry types"
  VERBATIM)
add_library(crane_runtime_lcmtypes STATIC ${CRANE_LCM_C})
target_include_directories(crane_runtime_lcmtypes PUBLIC ${CRANE_LCM_GEN_DIR}/c)
target_link_libraries(crane_runtime_lcmtypes PUBLIC lcm)
set_target_properties(crane_runtime_lcmtypes PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The scan program: everything but the OS, the CAN I/O, the configuration files and LCM. Pure C11
# over lib/ (no heap, no OS call), so deploy/baremetal builds the same sources for a Cortex-M.
# The layer of each file: tools/check_layers.py (docs/RUNTIME.md "Layers").
include(${CMAKE_CURRENT_SOURCE_DIR}/scan_sources.cmake)
list(TRANSFORM CRANE_RUNTIME_SCAN_FILES PREPEND src/ OUTPUT_VARIABLE CRANE_RUNTIME_SCAN_SOURCES)
add_library(crane_runtime_scan STATIC ${CRANE_RUNTIME_SCAN_SOURCES})
target_include_directories(crane_runtime_scan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(crane_runtime_scan PUBLIC craneopt crane_can_wire m)
crane_strict(crane_runtime_scan)

# Above the scan program: the CAN mapping, the shared scan cycle and the configuration parser
# (testable with the memory port).
add_library(crane_runtime_core STATIC src/canmap.c src/canmap_cia402.c src/cia402_master.c src/nmt_master.c src/sdo_client.c src/scan_cycle.c src/config_ini.c src/config.c)
target_include_directories(crane_runtime_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${INIH_INCLUDE_DIR})
target_link_libraries(crane_runtime_core PUBLIC crane_runtime_scan crane_can ${INIH_LIBRARY} m)
crane_strict(crane_runtime_core)
# config.c's key table, generated from config/schema.toml (config/config.cmake)
include(${PROJECT_SOURCE_DIR}/config/config.cmake)
crane_config_schema_sources(crane_runtime_core)

add_library(crane_runtime_io STATIC src/telemetry.c src/executive.c src/sd_notify.c src/memory_peer.c)
target_link_libraries(crane_runtime_io PUBLIC crane_runtime_core crane_runtime_lcmtypes)
crane_strict(crane_runtime_io)
set_source_files_properties(src/executive.c PROPERTIES COMPILE_DEFINITIONS _GNU_SOURCE)
set_source_files_properties(src/nmt_master.c PROPERTIES COMPILE_DEFINITIONS _POSIX_C_SOURCE=200809L)

add_executable(crane-runtime src/main.c)
target_link_libraries(crane-runtime PRIVATE crane_runtime_io)
target_compile_definitions(crane-runtime PRIVATE CRANE_VERSION="${PROJECT_VERSION}")
crane_strict(crane-runtime)
install(TARGETS crane-runtime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The per-scan cost driver (callgrind, docs/DEPLOYMENT.md).
if(EXISTS ${PROJECT_SOURCE_DIR}/deploy/scan_cost/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/deploy/scan_cost ${CMAKE_CURRENT_BINARY_DIR}/scan_cost)
endif()

if(CRANE_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/runtime/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/runtime ${CMAKE_CURRENT_BINARY_DIR}/tests)
endif()
