# The scan program's sources (library crane_runtime_scan): the one list, read by runtime/CMakeLists.txt
# (host) and deploy/baremetal/CMakeLists.txt (Cortex-M images). Pure C11 over lib/: no heap, no OS.
set(CRANE_RUNTIME_SCAN_FILES
  status.c fb_linalg.c feedback.c servo.c shaper.c
  machine.c machine_bridge.c machine_harbour.c
  supervision.c load.c plan.c plan_search.c program_check.c program_start.c program.c)
