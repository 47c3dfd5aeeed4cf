# An out-of-tree project that consumes the installed library the way a user's would.
cmake_minimum_required(VERSION 3.20)
project(craneopt_consumer LANGUAGES C)
find_package(craneopt REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE craneopt::craneopt)
