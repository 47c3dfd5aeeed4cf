# C unit tests (cmocka), one executable per library module. Built in both real types
# (CRANE_REAL=double|float); the tolerances follow the type (test_support.h).
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

foreach(name trajectory bridge harbour planner smooth lift)
  add_executable(test_${name} test_${name}.c)
  target_include_directories(test_${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_${name} PRIVATE craneopt ${CMOCKA_LIBRARY} m)
  crane_strict(test_${name})
  add_test(NAME unit_${name} COMMAND test_${name})
endforeach()
