# cmocka unit tests of can/ (included from can/CMakeLists.txt). The integration
# tests on real vcan are pytest (test_vcan_*.py), run by tools/run_can_tests.sh.
if(NOT CRANE_BUILD_TESTS)
  return()
endif()
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

foreach(name e2e codec generated can_port_mem can_port cia402)
  add_executable(test_can_${name} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.c)
  target_include_directories(test_can_${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(test_can_${name} PRIVATE crane_can ${CMOCKA_LIBRARY} m)
  crane_strict(test_can_${name})
endforeach()
add_test(NAME can_e2e COMMAND test_can_e2e ${CMAKE_CURRENT_SOURCE_DIR}/vectors/e2e_vectors.txt)
add_test(NAME can_codec COMMAND test_can_codec)
add_test(NAME can_generated COMMAND test_can_generated)
add_test(NAME can_cia402 COMMAND test_can_cia402)
target_include_directories(test_can_generated PRIVATE ${PROJECT_SOURCE_DIR}/runtime/include)
# CRANE_WIRE_ASSERT_CFG_MAX really stops the build: a file that exceeds the wire must not compile.
add_test(NAME can_wire_cfg_assert_fires
         COMMAND ${CMAKE_C_COMPILER} -std=c11 -fsyntax-only -I${PROJECT_SOURCE_DIR}/runtime/include
                 -I${CMAKE_CURRENT_BINARY_DIR}/../generated ${CMAKE_CURRENT_SOURCE_DIR}/wire_cfg_exceeds.c)
set_tests_properties(can_wire_cfg_assert_fires PROPERTIES WILL_FAIL TRUE)
add_test(NAME can_port_mem COMMAND test_can_can_port_mem)
# The SocketCAN port: argument checks everywhere; its vcan cases skip where no vcan0 exists and run
# inside the project's VM from tools/coverage.sh (docs/RELIABILITY.md, "Coverage").
add_test(NAME can_port COMMAND test_can_can_port)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_can_port.c PROPERTIES COMPILE_DEFINITIONS _GNU_SOURCE)
# crane-can-tool's command line: help, usage errors, a missing interface (no CAN kernel needed).
add_test(NAME can_tool_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../cli/test_can_tool_cli.sh
         $<TARGET_FILE:crane-can-tool> ${CMAKE_CURRENT_SOURCE_DIR}/../../can/crane.dbc)
