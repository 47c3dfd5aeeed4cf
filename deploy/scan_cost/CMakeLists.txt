# crane-scan-cost: the scan program's per-scan cost under callgrind (docs/DEPLOYMENT.md "Per scan").
# Needs valgrind's client-request header (valgrind, or valgrind-dev on some distributions).
include(CheckIncludeFile)
check_include_file(valgrind/callgrind.h CRANE_HAVE_CALLGRIND_H)
if(NOT CRANE_HAVE_CALLGRIND_H)
  message(STATUS "crane-scan-cost: skipped (no valgrind/callgrind.h)")
  return()
endif()
add_executable(crane-scan-cost scan_cost.c perfect_plant.c)
target_link_libraries(crane-scan-cost PRIVATE crane_runtime_core)
target_compile_definitions(crane-scan-cost PRIVATE CRANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
crane_strict(crane-scan-cost)
