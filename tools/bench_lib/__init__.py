"""Analysis of closed-loop runs (tools/closed_loop.py): metrics from the plant's true-state trace and
the runtime's LCM telemetry, plots. Used by tools/demo.py and bench/bench_control.py."""
