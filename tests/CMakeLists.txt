# C unit tests (cmocka) of lib/ (also built alone by a CRANE_REAL=float build).
add_subdirectory(unit)

# The CLI's input handling: exit status 2, nothing on stdout, one line on stderr.
add_test(NAME cli_errors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_errors.sh $<TARGET_FILE:crane-plan>)
# ~60 crane-plan runs, a dozen of them tc = auto searches: 6 s on the host, but minutes under
# qemu-arm user emulation on a loaded machine (it timed out at the qemu runner's 300 s default once)
set_tests_properties(cli_errors PROPERTIES TIMEOUT 900)

# The installed package: find_package(craneopt) and pkg-config from an out-of-tree consumer.
# (Skipped in sanitizer builds: the consumer links without the sanitizer runtime.)
if(NOT CRANE_SANITIZE)
  add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR})
endif()

# Deployment: the sd_notify client against real AF_UNIX sockets, the systemd unit files.
if(TARGET crane-runtime)
  add_subdirectory(deploy)
endif()

# Tests that need a private vcan bus (label vcan; the host runs exclude it, CMakePresets.json).
# tools/coverage.sh runs them inside the project's VM with `ctest -L vcan`, so ctest stays the one
# runner of the C tests. Outside such a bus the cmocka cases skip and the script exits 77.
if(TARGET test_can_can_port AND TARGET crane-runtime)
  add_test(NAME can_port_vcan COMMAND test_can_can_port)
  add_test(NAME runtime_lockstep_vcan
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_runtime_lockstep_vcan.sh
                   $<TARGET_FILE:crane-runtime> ${PROJECT_SOURCE_DIR}/config)
  set_tests_properties(can_port_vcan runtime_lockstep_vcan PROPERTIES LABELS vcan SKIP_RETURN_CODE 77)
endif()
