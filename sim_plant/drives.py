"""Drive-side logic that is not mechanics: command handling, saturation, status word, watchdog.

The continuous part of a drive (the first-order lag of its force/torque, the hoist's speed loop) is
integrated together with the mechanics in ``plant.py``; this module decides, once per cycle, what
the drive is trying to do.

Watchdog (like a CANopen RPDO event timer): armed by the first valid setpoint.  Every cycle without a
valid setpoint (missing, or present but flagged invalid by the CAN layer's E2E / range check) adds
the cycle time to a counter; a valid setpoint clears it.  When the counter reaches the timeout the
drive trips: torque off (the lag state is set to 0, STO), brake applied / hoist holds, FAULT and
WATCHDOG bits latched.  Until the trip the drive keeps the last valid setpoint.  A valid setpoint
with fault_reset set clears a latched fault (not an injected fault that is still active).
Time is counted in integer nanoseconds, so "exactly N ms" is exact.
"""
from __future__ import annotations

from dataclasses import dataclass

# Status word bits (the CAN adapter maps them onto the DBC's status signals).
ST_READY = 1 << 0           # no fault
ST_ENABLED = 1 << 1         # following setpoints (operation enabled, brake released)
ST_FAULT = 1 << 2           # a fault is latched
ST_WATCHDOG = 1 << 3        # fault cause: setpoint timeout
ST_BRAKE = 1 << 4           # brake applied (travel/rotary drives) / hold (hoist)
ST_LIMIT = 1 << 5           # command saturated at the drive limit
ST_INJECTED = 1 << 6        # fault cause: injected drive fault (scenario)
ST_SP_INVALID = 1 << 7      # the last setpoint was missing or invalid (watchdog counting)

STATUS_BITS = {"READY": ST_READY, "ENABLED": ST_ENABLED, "FAULT": ST_FAULT,
               "WATCHDOG": ST_WATCHDOG, "BRAKE": ST_BRAKE, "LIMIT": ST_LIMIT,
               "INJECTED": ST_INJECTED, "SP_INVALID": ST_SP_INVALID}


@dataclass(frozen=True)
class Setpoint:
    """One drive's setpoint for one cycle.

    value: force [N] (trolley), torque [N m] (jib, lever) or rope length [m] (hoist).
    speed: hoist only, rope speed feed-forward [m/s].
    valid: False when a frame arrived but failed its E2E / range check (counts as missing).
    """
    value: float
    speed: float = 0.0
    mode: int = 1           # hoist only (DBC HoistSetpoint.Mode): 0 hold, 1 follow length, 2 speed
    enable: bool = True
    fault_reset: bool = False
    valid: bool = True


def to_ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


class DriveLogic:
    """Per-cycle state machine of one drive."""

    def __init__(self, name: str, limit: float, watchdog_s: float, initial_command: float = 0.0):
        self.name = name
        self.limit = float(limit)
        self.timeout_ns = to_ns(watchdog_s)
        self.armed = False
        self.missing_ns = 0
        self.command = float(initial_command)   # last valid value (held while missing)
        self.speed = 0.0
        self.mode = 1
        self.enabled = True        # before the first setpoint the drive holds its initial output
        self.fault_watchdog = False
        self.fault_injected = False
        self.injected_active = False
        self.sp_invalid = False
        self.just_tripped = False  # set for the cycle in which a fault latched (plant: STO)

    @property
    def faulted(self) -> bool:
        return self.fault_watchdog or self.fault_injected

    @property
    def braking(self) -> bool:
        return self.faulted or not self.enabled or self.mode == 0

    def inject_fault(self, active: bool):
        if active and not self.injected_active:
            if not self.faulted:
                self.just_tripped = True
            self.fault_injected = True
        self.injected_active = active

    def update(self, sp: Setpoint | None, dt_ns: int):
        """Process this cycle's setpoint (None = no frame arrived)."""
        was_faulted = self.faulted
        if sp is not None and sp.valid:
            self.armed = True
            self.missing_ns = 0
            self.sp_invalid = False
            if sp.fault_reset:
                self.fault_watchdog = False
                if not self.injected_active:
                    self.fault_injected = False
            self.command = float(sp.value)
            self.speed = float(sp.speed)
            self.mode = int(sp.mode)
            self.enabled = bool(sp.enable)
        else:
            self.sp_invalid = True
            if self.armed and self.timeout_ns > 0:
                self.missing_ns += dt_ns
                if self.missing_ns >= self.timeout_ns:
                    self.fault_watchdog = True
        self.just_tripped = self.just_tripped or (self.faulted and not was_faulted)

    def saturated_command(self) -> float:
        return max(-self.limit, min(self.limit, self.command))

    def status(self, limit_active: bool) -> int:
        w = 0
        if not self.faulted:
            w |= ST_READY
        if self.enabled and not self.faulted:
            w |= ST_ENABLED
        if self.faulted:
            w |= ST_FAULT
        if self.fault_watchdog:
            w |= ST_WATCHDOG
        if self.fault_injected:
            w |= ST_INJECTED
        if self.braking:
            w |= ST_BRAKE
        if limit_active:
            w |= ST_LIMIT
        if self.sp_invalid:
            w |= ST_SP_INVALID
        return w
