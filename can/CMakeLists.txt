# can/: message catalogue (crane.dbc), E2E-protected codec, SocketCAN port.
#
# The C signal code is generated at build time from crane.dbc with cantools
# (pinned in tools/requirements.txt), so the DBC is the only source of truth and
# no generated code is checked in (docs/CAN.md, "Generated code").
enable_testing()  # the top level enables testing only after add_subdirectory(can)

if(CRANE_PYTHON)
  set(CRANECAN_PYTHON ${CRANE_PYTHON})
else()
  set(CRANECAN_PYTHON ${Python3_EXECUTABLE})
endif()

set(CRANECAN_DBC ${CMAKE_CURRENT_SOURCE_DIR}/crane.dbc)
set(CRANECAN_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
# gen_can.py writes the rest of what follows from the DBC: the catalogue and node IDs, the
# checked codec wrappers, the runtime's wire limits and the Python layout (cranecan.layout
# finds it in build*/can/generated/python/ by the DBC's hash).
set(CRANECAN_GEN_SOURCES
  ${CRANECAN_GEN}/dbc/crane_dbc.c ${CRANECAN_GEN}/dbc/crane_dbc.h
  ${CRANECAN_GEN}/catalogue_gen.c ${CRANECAN_GEN}/cranecan/catalogue_gen.h
  ${CRANECAN_GEN}/codec_gen.c ${CRANECAN_GEN}/cranecan/wire_gen.h
  ${CRANECAN_GEN}/python/crane_dbc_layout.json)
add_custom_command(
  OUTPUT ${CRANECAN_GEN_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRANECAN_GEN}/dbc
  COMMAND ${CRANECAN_PYTHON} -m cantools generate_c_source ${CRANECAN_DBC}
          --database-name crane_dbc --use-round -o ${CRANECAN_GEN}/dbc
  COMMAND ${CRANECAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen/gen_can.py ${CRANECAN_DBC} ${CRANECAN_GEN}
  DEPENDS ${CRANECAN_DBC} ${CMAKE_CURRENT_SOURCE_DIR}/gen/gen_can.py
  COMMENT "cantools + gen_can.py: generating the CAN layer from crane.dbc"
  VERBATIM)

# The cia402 profile's drive PDOs (crane_cia402.dbc): cantools' bit placement and scaling, used by
# the CiA 402 codec (src/cia402.c, cranecan/cia402.h). No E2E: standard CiA 402 object mapping.
set(CRANECAN_DBC402 ${CMAKE_CURRENT_SOURCE_DIR}/crane_cia402.dbc)
list(APPEND CRANECAN_GEN_SOURCES ${CRANECAN_GEN}/dbc402/crane402_dbc.c ${CRANECAN_GEN}/dbc402/crane402_dbc.h)
add_custom_command(
  OUTPUT ${CRANECAN_GEN}/dbc402/crane402_dbc.c ${CRANECAN_GEN}/dbc402/crane402_dbc.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRANECAN_GEN}/dbc402
  COMMAND ${CRANECAN_PYTHON} -m cantools generate_c_source ${CRANECAN_DBC402}
          --database-name crane402_dbc --use-round -o ${CRANECAN_GEN}/dbc402
  DEPENDS ${CRANECAN_DBC402}
  COMMENT "cantools: generating the CiA 402 PDO layouts from crane_cia402.dbc"
  VERBATIM)
# The runtime's SDO boot configuration (PDO parameters and heartbeat times of the SYNC consumers)
# from the same computation over the DBC as the EDS files (gen_eds.py --c-out; docs/CAN.md).
set(CRANECAN_SDO_GEN ${CRANECAN_GEN}/sdo_config_gen.c ${CRANECAN_GEN}/cranecan/sdo_config_gen.h)
add_custom_command(
  OUTPUT ${CRANECAN_SDO_GEN}
  COMMAND ${CRANECAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen/gen_eds.py --dbc ${CRANECAN_DBC} --c-out ${CRANECAN_GEN}
  DEPENDS ${CRANECAN_DBC} ${CRANECAN_DBC402} ${CMAKE_CURRENT_SOURCE_DIR}/gen/gen_eds.py ${CMAKE_CURRENT_SOURCE_DIR}/../config/schema.toml
          ${CMAKE_CURRENT_SOURCE_DIR}/python/cranecan/profile.py
  COMMENT "gen_eds.py: the SDO boot configuration tables (native and cia402 profiles) from crane.dbc"
  VERBATIM)
list(APPEND CRANECAN_GEN_SOURCES ${CRANECAN_SDO_GEN})

# The generated files as a target of their own, so that the header-only wire limits below can be
# generated without building the CAN layer.
add_custom_target(crane_can_generate DEPENDS ${CRANECAN_GEN_SOURCES})
# The DBC's ranges and value tables as plain macros (cranecan/wire_gen.h, read through
# craneruntime/wire_limits.h): the runtime's freestanding scan program links this, not crane_can.
add_library(crane_can_wire INTERFACE)
target_include_directories(crane_can_wire INTERFACE $<BUILD_INTERFACE:${CRANECAN_GEN}>)
add_dependencies(crane_can_wire crane_can_generate)

add_library(crane_can STATIC
  src/status.c src/e2e.c src/codec.c src/can_port.c src/can_port_mem.c src/cia402.c
  ${CRANECAN_GEN}/dbc/crane_dbc.c ${CRANECAN_GEN}/catalogue_gen.c ${CRANECAN_GEN}/codec_gen.c
  ${CRANECAN_GEN}/dbc402/crane402_dbc.c ${CRANECAN_GEN}/sdo_config_gen.c)
target_include_directories(crane_can
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CRANECAN_GEN}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CRANECAN_GEN}/dbc ${CRANECAN_GEN}/dbc402 ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(crane_can PUBLIC m)
add_dependencies(crane_can crane_can_generate)
crane_strict(crane_can)
# The SocketCAN port needs the POSIX/Linux socket API (struct timespec, recvmsg
# control messages); the rest is plain C11.
set_source_files_properties(src/can_port.c PROPERTIES COMPILE_DEFINITIONS _GNU_SOURCE)
set_target_properties(crane_can PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(TARGETS crane_can EXPORT craneoptTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cranecan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CRANECAN_GEN}/cranecan/catalogue_gen.h ${CRANECAN_GEN}/cranecan/wire_gen.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cranecan)
install(FILES crane.dbc crane_cia402.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/craneopt)

# Command-line tool for the interop tests and for humans at a candump.
add_executable(crane-can-tool tools/crane_can_tool.c)
target_link_libraries(crane-can-tool PRIVATE crane_can)
crane_strict(crane-can-tool)
set_source_files_properties(tools/crane_can_tool.c PROPERTIES COMPILE_DEFINITIONS _GNU_SOURCE)
install(TARGETS crane-can-tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# libFuzzer target: only with clang (tools/run_fuzz.sh configures build-fuzz).
option(CRANE_CAN_FUZZ "Build the libFuzzer target (clang only)" OFF)
if(CRANE_CAN_FUZZ)
  add_executable(fuzz_can_decode fuzz/fuzz_decode.c)
  target_link_libraries(fuzz_can_decode PRIVATE crane_can)
  target_compile_options(fuzz_can_decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_can_decode PRIVATE -fsanitize=fuzzer,address,undefined)
  crane_strict(fuzz_can_decode)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../tests/can/CMakeLists.txt)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../tests/can ${CMAKE_CURRENT_BINARY_DIR}/tests)
endif()
