# C unit tests (cmocka) of lib/ (also built alone by a CRANE_REAL=float build).
add_subdirectory(unit)

# The CLI's input handling: exit status 2, nothing on stdout, one line on stderr.
add_test(NAME cli_errors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_errors.sh $<TARGET_FILE:crane-plan>)

# The installed package: find_package(craneopt) and pkg-config from an out-of-tree consumer.
# (Skipped in sanitizer builds: the consumer links without the sanitizer runtime.)
if(NOT CRANE_SANITIZE)
  add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR})
endif()

# Deployment: the sd_notify client against real AF_UNIX sockets, the systemd unit files.
if(TARGET crane-runtime)
  add_subdirectory(deploy)
endif()
