"""cranebench: craneopt's closed-loop bench, demo and scenario runner (installed by tools/setup.sh).

- cranebench.scenario      the public scenario runner (``crane-scenario run FILE --out DIR``)
- cranebench.closed_loop   crane-runtime + sim_plant over real vcan, lock-step, LCM captured
- cranebench.offline_loop  the same run over build/bin/crane-offline-loop and the in-process plant
- cranebench.runini        the runtime.ini (and crane.ini copy) of one run
- cranebench.analysis      per-phase metrics and plots of a run
- cranebench.demo, .bench_control, .fault_matrix, .plots   make demo / bench-control / fault-matrix
"""
