# crane-offline-loop: the runtime's program + CAN mapping over the memory port, driven by
# tools/offline_loop.py with the Python plant (control tuning on a host without vcan; not the bench).
add_executable(crane-offline-loop offline_loop.c)
target_link_libraries(crane-offline-loop PRIVATE crane_runtime_core)
crane_strict(crane-offline-loop)
