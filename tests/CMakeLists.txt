# C unit tests (cmocka), one executable per library module.
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

foreach(name trajectory bridge harbour planner)
  add_executable(test_${name} unit/test_${name}.c)
  target_include_directories(test_${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_link_libraries(test_${name} PRIVATE craneopt ${CMOCKA_LIBRARY} m)
  crane_strict(test_${name})
  add_test(NAME unit_${name} COMMAND test_${name})
endforeach()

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
