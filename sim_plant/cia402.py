"""The simulated drives as CiA 402 drives (runtime.ini ``[can] profile = cia402``, docs/CAN.md).

One ``Cia402Drive`` per drive: the device side of the CiA 402 state machine (controlword 0x6040 in,
statusword 0x6041 out), the mode of operation (0x6060 / 0x6061; the trolley, jib and lever support
cyclic synchronous torque 10 only, the hoist cyclic synchronous position 8 only), and the
translation of its objects into the plant's per-cycle ``Setpoint`` (drives.py):

  CST: 0x6071 target torque [per-mille of 0x6076] -> force / torque at the output (``TorqueScale``,
       the one conversion of crane.ini's [bridge.trolley_drive] / [harbour.jib_drive] /
       [harbour.lever_drive], shared with the runtime's C side);
  CSP: 0x607A target position (rope length, 1 um position unit) and 0x60B1 velocity offset (the
       rope speed feed-forward) -> the hoist's length loop, as the native HoistSetpoint mode 1.

State -> what the drive does (the brake follows the state, docs/CAN.md "Brake"):
  operation enabled        follows the target (brake released);
  switched on / ready to switch on / switch on disabled
                           no torque, brake applied (the hoist holds);
  quick stop active        torque drives: torque off, brake applied at once (quick stop option
                           code 0x605A = 2 behaviour of a braked axis); hoist: the rope speed ramps
                           to 0 at QUICK_STOP_DECEL, then it holds (stays in quick stop active);
  fault                    as the native drive's fault (torque off, brake), error code 0x603F.

The objects live in ``objects`` (raw values); a python canopen LocalNode (canopen_node.py), when the
node layer is on, reads and writes the same dictionary through its callbacks, so an SDO access and
a PDO see one value.
"""
from __future__ import annotations

from dataclasses import dataclass

from .drives import Setpoint

# controlword 0x6040 bits
CW_SWITCH_ON, CW_ENABLE_VOLTAGE, CW_QUICK_STOP, CW_ENABLE_OPERATION, CW_FAULT_RESET = 0x01, 0x02, 0x04, 0x08, 0x80
# controlword commands (the values a master sends, CiA 402 table "device control commands")
CMD_SHUTDOWN, CMD_SWITCH_ON, CMD_ENABLE_OPERATION, CMD_QUICK_STOP, CMD_DISABLE_VOLTAGE = 0x06, 0x07, 0x0F, 0x02, 0x00
CMD_FAULT_RESET = 0x80

# states and their statusword bits (state bits of 0x6041; bit 4 voltage enabled, bit 9 remote)
NOT_READY, SWITCH_ON_DISABLED, READY, SWITCHED_ON, OPERATION_ENABLED, QUICK_STOP_ACTIVE, FAULT_REACTION, FAULT = range(8)
STATE_BITS = {NOT_READY: 0x0000, SWITCH_ON_DISABLED: 0x0040, READY: 0x0031, SWITCHED_ON: 0x0033,
              OPERATION_ENABLED: 0x0037, QUICK_STOP_ACTIVE: 0x0017, FAULT_REACTION: 0x001F, FAULT: 0x0018}
STATE_NAMES = {NOT_READY: "not ready to switch on", SWITCH_ON_DISABLED: "switch on disabled",
               READY: "ready to switch on", SWITCHED_ON: "switched on",
               OPERATION_ENABLED: "operation enabled", QUICK_STOP_ACTIVE: "quick stop active",
               FAULT_REACTION: "fault reaction active", FAULT: "fault"}
# (mask, value) of each state, as a master decodes the statusword
STATE_DECODE = ((0x4F, 0x00, NOT_READY), (0x4F, 0x40, SWITCH_ON_DISABLED), (0x6F, 0x21, READY),
                (0x6F, 0x23, SWITCHED_ON), (0x6F, 0x27, OPERATION_ENABLED), (0x6F, 0x07, QUICK_STOP_ACTIVE),
                (0x4F, 0x0F, FAULT_REACTION), (0x4F, 0x08, FAULT))
SW_WARNING, SW_REMOTE, SW_TARGET_REACHED, SW_LIMIT = 0x0080, 0x0200, 0x0400, 0x0800

MODE_CSP, MODE_CSV, MODE_CST = 8, 9, 10
QUICK_STOP_DECEL = 1.0      # [m/s^2] the hoist's quick stop deceleration (0x6085 of the simulated drive)
INT16_MIN, INT16_MAX = -32768, 32767

OBJ_ERROR_CODE, OBJ_CONTROLWORD, OBJ_STATUSWORD = 0x603F, 0x6040, 0x6041
OBJ_MODE, OBJ_MODE_DISPLAY, OBJ_POSITION, OBJ_VELOCITY = 0x6060, 0x6061, 0x6064, 0x606C
OBJ_TARGET_TORQUE, OBJ_MAX_TORQUE, OBJ_RATED_TORQUE, OBJ_TORQUE = 0x6071, 0x6072, 0x6076, 0x6077
OBJ_TARGET_POSITION, OBJ_VELOCITY_OFFSET = 0x607A, 0x60B1


def decode_state(statusword: int) -> int:
    for mask, value, state in STATE_DECODE:
        if statusword & mask == value:
            return state
    return NOT_READY


@dataclass(frozen=True)
class TorqueScale:
    """Output effort (force [N] or torque [N m]) <-> target / actual torque [per-mille of rated].

    effort = per_mille / 1000 * rated_torque * ratio, ratio = gear_ratio / radius (trolley: a
    force) or gear_ratio (jib, lever: a torque). crane.ini holds the numbers (one place)."""
    ratio: float
    rated_torque: float     # [N m] 0x6076
    max_torque: int         # [per-mille] 0x6072

    def effort(self, per_mille: float) -> float:
        return per_mille / 1000.0 * self.rated_torque * self.ratio

    def per_mille(self, effort: float) -> float:
        return effort / (self.rated_torque * self.ratio) * 1000.0


def torque_scales(crane_cfg) -> dict[str, TorqueScale]:
    """The torque drives' scales from a craneconfig.CraneConfig (the sections of its machine)."""
    out = {}
    t = getattr(crane_cfg, "bridge_trolley_drive", None)
    if t is not None:
        out["trolley"] = TorqueScale(t.gear_ratio / t.radius, t.rated_torque, int(t.max_torque))
    for name, attr in (("jib", "harbour_jib_drive"), ("lever", "harbour_lever_drive")):
        d = getattr(crane_cfg, attr, None)
        if d is not None:
            out[name] = TorqueScale(d.gear_ratio, d.rated_torque, int(d.max_torque))
    return out


class Cia402Drive:
    """The CiA 402 device state machine and objects of one simulated drive."""

    def __init__(self, name: str, scale: TorqueScale | None):
        self.name = name
        self.scale = scale                       # None: the hoist (CSP)
        self.supported = MODE_CSP if scale is None else MODE_CST
        self.state = NOT_READY
        self.objects: dict[int, int] = {OBJ_CONTROLWORD: 0, OBJ_MODE: 0, OBJ_MODE_DISPLAY: 0, OBJ_ERROR_CODE: 0,
                                        OBJ_TARGET_TORQUE: 0, OBJ_TARGET_POSITION: 0, OBJ_VELOCITY_OFFSET: 0,
                                        OBJ_POSITION: 0, OBJ_VELOCITY: 0, OBJ_TORQUE: 0}
        if scale is not None:
            self.objects[OBJ_RATED_TORQUE] = int(round(scale.rated_torque * 1000.0))   # mN m
            self.objects[OBJ_MAX_TORQUE] = scale.max_torque
        self._last_cw = 0
        self.rx = False                          # a control RPDO arrived since the last cycle
        self.rx_valid = True
        self.qs_speed: float | None = None       # the hoist's quick stop ramp
        self.warning = False
        self.limit = False

    # -- objects ------------------------------------------------------------------------------
    def write(self, index: int, raw: int) -> None:
        self.objects[index] = int(raw)

    def receive(self, values: dict[int, int], valid: bool = True) -> None:
        """A control RPDO's mapped objects (raw values), or valid = False: it failed its checks."""
        self.rx = True
        self.rx_valid = valid
        if valid:
            self.objects.update(values)

    @property
    def statusword(self) -> int:
        w = STATE_BITS[self.state] | SW_REMOTE
        if self.warning:
            w |= SW_WARNING
        if self.limit:
            w |= SW_LIMIT
        if self.state == QUICK_STOP_ACTIVE and self.qs_speed == 0.0:
            w |= SW_TARGET_REACHED
        return w

    # -- the state machine ----------------------------------------------------------------------
    def _command(self, cw: int) -> None:
        s = self.state
        rising_reset = bool(cw & CW_FAULT_RESET) and not (self._last_cw & CW_FAULT_RESET)
        self._last_cw = cw
        if s in (FAULT, FAULT_REACTION):
            if rising_reset and s == FAULT:
                self.state = SWITCH_ON_DISABLED                  # 15
            return
        if cw & CW_FAULT_RESET:
            return                                               # no command while bit 7 is set
        if not cw & CW_ENABLE_VOLTAGE:                           # disable voltage: 7, 9, 10, 12
            self.state = SWITCH_ON_DISABLED if s != NOT_READY else s
            return
        if not cw & CW_QUICK_STOP:                               # quick stop
            if s == OPERATION_ENABLED:
                self.state = QUICK_STOP_ACTIVE                   # 11
            elif s in (READY, SWITCHED_ON):
                self.state = SWITCH_ON_DISABLED                  # 7, 10
            return
        low = cw & 0x0F
        if low & 0x07 == 0x06:                                   # shutdown: 2, 6, 8
            if s in (SWITCH_ON_DISABLED, SWITCHED_ON, OPERATION_ENABLED):
                self.state = READY
        elif low == 0x07:                                        # switch on: 3; disable operation: 5
            if s in (READY, OPERATION_ENABLED):
                self.state = SWITCHED_ON
        elif low == 0x0F:                                        # enable operation: 4, 16; 3+4
            if s in (READY, SWITCHED_ON, QUICK_STOP_ACTIVE):
                self.state = OPERATION_ENABLED

    def step(self, faulted: bool, hoist_speed: float, dt: float) -> Setpoint | None:
        """One cycle: the controlword of this cycle, then the Setpoint for the drive logic (None:
        no control RPDO since the last cycle, the drive watchdog counts). faulted: the drive logic's
        latched fault (watchdog, injected); hoist_speed: the measured rope speed."""
        if self.state == NOT_READY:
            self.state = SWITCH_ON_DISABLED                      # 1: automatic after the self-test
        if faulted and self.state not in (FAULT, FAULT_REACTION):
            self.state = FAULT                                   # 13 + 14
        was_fault = self.state == FAULT
        # level-triggered (but the fault reset edge): the last controlword holds between RPDOs,
        # and one written by SDO acts as one received in a PDO
        self._command(int(self.objects[OBJ_CONTROLWORD]))
        mode = int(self.objects[OBJ_MODE])
        if mode == self.supported:
            self.objects[OBJ_MODE_DISPLAY] = mode
        in_mode = self.objects[OBJ_MODE_DISPLAY] == self.supported
        if self.state != QUICK_STOP_ACTIVE:
            self.qs_speed = None
        rx, valid = self.rx, self.rx_valid
        self.rx, self.rx_valid = False, True
        self.warning = not (rx and valid)
        if not rx:
            return None
        if not valid:
            return Setpoint(0.0, valid=False)
        reset = was_fault and self.state == SWITCH_ON_DISABLED
        if self.scale is not None:
            value = self.scale.effort(self.objects[OBJ_TARGET_TORQUE])
            on = self.state == OPERATION_ENABLED and in_mode
            return Setpoint(value if on else 0.0, mode=1 if on else 0, enable=on, fault_reset=reset)
        length = self.objects[OBJ_TARGET_POSITION] * 1e-6
        if self.state == QUICK_STOP_ACTIVE:
            if self.qs_speed is None:
                self.qs_speed = hoist_speed
            step = QUICK_STOP_DECEL * dt
            self.qs_speed = 0.0 if abs(self.qs_speed) <= step else self.qs_speed - step * (1 if self.qs_speed > 0 else -1)
            if self.qs_speed == 0.0:
                return Setpoint(length, mode=0, enable=True, fault_reset=reset)
            return Setpoint(length, speed=self.qs_speed, mode=2, enable=True, fault_reset=reset)
        on = self.state == OPERATION_ENABLED and in_mode
        return Setpoint(length, speed=self.objects[OBJ_VELOCITY_OFFSET] * 1e-6 if on else 0.0,
                        mode=1 if on else 0, enable=on, fault_reset=reset)

    def actual(self, position: float, velocity: float, effort: float, limit: bool, error_code: int,
               position_unit: float, velocity_unit: float) -> None:
        """The cycle's actual values into 0x6064 / 0x606C / 0x6077 / 0x603F."""
        self.objects[OBJ_POSITION] = int(round(position / position_unit))
        self.objects[OBJ_VELOCITY] = int(round(velocity / velocity_unit))
        if self.scale is not None:
            self.objects[OBJ_TORQUE] = max(INT16_MIN, min(INT16_MAX, int(round(self.scale.per_mille(effort)))))
        self.objects[OBJ_ERROR_CODE] = error_code
        self.limit = limit
