/*
 * craneruntime/wire_limits.h - the wire (DBC) ranges and enumerations the program must respect,
 * restated so that the program module stays free of the CAN layer. runtime/src/canmap.c checks at
 * compile time that they equal cranecan/codec.h's values; the ranges are can/crane.dbc's.
 */
#ifndef CRANERUNTIME_WIRE_LIMITS_H
#define CRANERUNTIME_WIRE_LIMITS_H

#define CRANE_WIRE_FORCE_MAX 200000.0        /**< TrolleySetpoint.Force [N] */
#define CRANE_WIRE_TORQUE_MAX 20000000.0     /**< Slew/LuffSetpoint.Torque [N m] */
#define CRANE_WIRE_HOIST_SPEED_MAX 5.0       /**< HoistSetpoint.Speed [m/s] */
#define CRANE_WIRE_HOIST_LENGTH_MIN 0.0      /**< HoistSetpoint.Length [m] */
#define CRANE_WIRE_HOIST_LENGTH_MAX 60.0

#define CRANE_WIRE_MODE_DISABLED ((uint8_t)0U)   /**< Command.Mode (CRANE_MODE_*) */
#define CRANE_WIRE_MODE_MANUAL ((uint8_t)1U)
#define CRANE_WIRE_MODE_AUTOMATIC ((uint8_t)2U)
#define CRANE_WIRE_HOIST_HOLD ((uint8_t)0U)      /**< HoistSetpoint.Mode (CRANE_HOIST_*) */
#define CRANE_WIRE_HOIST_LENGTH ((uint8_t)1U)
#define CRANE_WIRE_HOIST_SPEED ((uint8_t)2U)

#endif /* CRANERUNTIME_WIRE_LIMITS_H */
