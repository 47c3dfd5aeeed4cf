# bench/: micro-benchmarks of the planning library (make bench runs bench/bench_planner.py).
add_executable(bench_planner bench_planner.c)
target_link_libraries(bench_planner PRIVATE craneopt)
crane_strict(bench_planner)
