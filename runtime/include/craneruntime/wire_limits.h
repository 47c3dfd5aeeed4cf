/*
 * craneruntime/wire_limits.h - the wire (DBC) ranges and enumerations the program must respect.
 *
 * CRANE_WIRE_* are generated at build time from the ranges and value tables of the can/crane.dbc
 * signals that carry a WireName attribute (can/gen/gen_can.py -> cranecan/wire_gen.h), as plain
 * macros, so the program module stays free of the CAN layer's types. They are checked at compile
 * time: the value tables against cantools' generated codec and codec.h (codec_gen.c), each range
 * against the bits of its signal (codec_gen.c), and the enumerations against codec.h (canmap.c).
 *
 *   CRANE_WIRE_FORCE_{MIN,MAX}          TrolleySetpoint.Force [N]
 *   CRANE_WIRE_TORQUE_{MIN,MAX}         Slew/LuffSetpoint.Torque [N m]
 *   CRANE_WIRE_HOIST_SPEED_{MIN,MAX}    HoistSetpoint.Speed [m/s]
 *   CRANE_WIRE_HOIST_LENGTH_{MIN,MAX}   HoistSetpoint.Length [m]
 *   CRANE_WIRE_MODE_*                   Command.Mode (CRANE_MODE_*)
 *   CRANE_WIRE_HOIST_{HOLD,LENGTH,SPEED} HoistSetpoint.Mode (CRANE_HOIST_*)
 */
#ifndef CRANERUNTIME_WIRE_LIMITS_H
#define CRANERUNTIME_WIRE_LIMITS_H

#include "cranecan/wire_gen.h"

/*
 * A configured drive limit may not exceed what the wire can carry. For a configuration key whose
 * maximum is a compile-time constant (a double literal, e.g. the schema's range of
 * bridge.limits.drive_force), write CRANE_WIRE_ASSERT_CFG_MAX(<that maximum>, CRANE_WIRE_FORCE_MAX); next to it (the
 * compiler's message shows both operands). C11 admits floating constants in a static assertion only
 * as the immediate operands of casts, so the comparison is in whole units of the signal (N, N m,
 * m/s); the program's run-time fmin() against the same macro stays the exact guard.
 */
#define CRANE_WIRE_ASSERT_CFG_MAX(cfg_max, wire_max) \
    _Static_assert((long long)(cfg_max) <= (long long)(wire_max), "a configured maximum exceeds the wire range")

#endif /* CRANERUNTIME_WIRE_LIMITS_H */
