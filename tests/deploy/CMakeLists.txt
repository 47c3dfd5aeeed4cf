# Deployment tests: the sd_notify client (cmocka, real AF_UNIX sockets). Works as a subdirectory of
# the project (add_subdirectory(tests/deploy) after runtime/) or stand-alone:
#   cmake -S tests/deploy -B build-deploy && cmake --build build-deploy && ctest --test-dir build-deploy
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
  project(craneopt_deploy_tests LANGUAGES C)
  set(CMAKE_C_STANDARD 11)
  set(CMAKE_C_STANDARD_REQUIRED ON)
  set(CMAKE_C_EXTENSIONS OFF)
  enable_testing()
  function(crane_strict target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wconversion -Wshadow -Wpedantic -Werror)
  endfunction()
endif()
get_filename_component(CRANE_DEPLOY_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_library(CMOCKA_DEPLOY_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_DEPLOY_INCLUDE_DIR cmocka.h REQUIRED)

add_library(crane_sd_notify_under_test STATIC ${CRANE_DEPLOY_ROOT}/runtime/src/sd_notify.c)
target_include_directories(crane_sd_notify_under_test PUBLIC ${CRANE_DEPLOY_ROOT}/runtime/include)
crane_strict(crane_sd_notify_under_test)

add_executable(test_sd_notify test_sd_notify.c)
target_include_directories(test_sd_notify PRIVATE ${CMOCKA_DEPLOY_INCLUDE_DIR})
target_link_libraries(test_sd_notify PRIVATE crane_sd_notify_under_test ${CMOCKA_DEPLOY_LIBRARY})
crane_strict(test_sd_notify)
add_test(NAME deploy_sd_notify COMMAND test_sd_notify)

# The systemd unit and networkd files against the installed systemd (host only).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME deploy_units COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_units.sh)
endif()

# The runtime itself as a Type=notify service: READY, WATCHDOG pets, STATUS (host only).
if(TARGET crane-runtime AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME deploy_runtime_notify
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_runtime_notify.py $<TARGET_FILE:crane-runtime>
            ${CRANE_DEPLOY_ROOT}/config/runtime.ini)
endif()
