/* Must NOT compile (ctest can_wire_cfg_assert_fires, WILL_FAIL): crane.ini's drive_force
 * range as config.c states it today (max 1e8 N) exceeds the wire's 200 kN. The same macro with
 * a maximum inside the range compiles in test_generated.c. */
#include "craneruntime/wire_limits.h"

CRANE_WIRE_ASSERT_CFG_MAX(1.0e8, CRANE_WIRE_FORCE_MAX);
