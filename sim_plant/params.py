"""Every parameter of the simulated plant, in one documented place.

Two kinds of parameters live here:

* The crane description (geometry, masses, drive limits) is NOT defined here: it is read at run time
  from the project's one shared file ``config/crane.ini`` through ``craneconfig`` and the one schema
  ``config/schema.toml`` (the same file and schema the C library's defaults and the runtime's
  configuration come from), so the plant cannot drift from the controller's model.  The
  dataclasses ``BridgeCrane`` and ``HarbourCrane`` only name the fields; every field must be present
  in the file, and a missing, non-numeric or out-of-range field is an error naming file, section,
  key and range.
* Plant-only parameters (friction, drive lags, brakes, watchdog, sensor noise / quantisation /
  latency, integration step, RNG seed) are defined below with their defaults and the reason for
  each value.  Scenario files and the CLI may override them (see ``scenario.py``).

SI units throughout: m, s, kg, N, N m, rad, kg m^2.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Mapping

import craneconfig
from craneconfig import ConfigError

#: The shared crane description: <repo>/config/crane.ini (override with $CRANE_CONFIG or --config).
DEFAULT_CONFIG = Path(__file__).resolve().parent.parent / "config" / "crane.ini"


# ConfigError (imported above, craneconfig's): the crane description file is missing, incomplete or
# has a bad value.


# ----------------------------------------------------------------------------------------------
# Crane description (field names only; values come from config/crane.ini)
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BridgeLimits:
    trolley_speed: float   # |xi'| [m/s]
    trolley_accel: float   # |xi''| [m/s^2]
    drive_force: float     # |F_d| [N]  (the trolley drive saturates here)
    rope_angle: float      # |psi| [rad]
    hoist_speed: float     # |l'| [m/s] (the hoist drive saturates here)


@dataclass(frozen=True)
class BridgeCrane:
    """Unloading bridge, section [bridge] of crane.ini."""
    zt: float    # height of the rope suspension point (trolley) above O [m]
    m1: float    # trolley mass [kg]
    m: float     # grab + cargo mass of the plan [kg]
    g: float     # gravity [m/s^2]
    xk: float    # vessel -> hopper distance [m]
    zk: float    # height of the discharge point above O [m]
    tc: float    # duration of one transfer [s]
    limits: BridgeLimits


@dataclass(frozen=True)
class HarbourLimits:
    sheave_speed: float    # [m/s]
    sheave_accel: float    # [m/s^2]
    jib_torque: float      # |M_A| [N m] (the jib drive saturates here)
    lever_torque: float    # |M_B| [N m] (the lever drive saturates here)
    rope_angle: float      # |psi| [rad]
    hoist_speed: float     # |l'| [m/s]


@dataclass(frozen=True)
class HarbourCrane:
    """Level-luffing harbour crane (jib AB, lever BC, rope CP), section [harbour] of crane.ini."""
    l1: float
    l2: float
    lc1: float
    lc2: float
    m1: float
    m2: float
    J_A: float
    J_c2: float
    a: float
    b: float
    tip_height: float
    m: float
    g: float
    xk: float
    zk: float
    tc: float
    min_cos_gamma: float
    limits: HarbourLimits
    m_cw: float = 0.0           # counterweight on the jib's tail [kg] (0: none, the paper's model)
    l_cw: float = 0.0           # A to the counterweight, beyond A on the jib line [m]
    jib_inertia: str = "given"  # "given": the J_A key; "taper": m1 l1 (lc1 - l1/6)

    def __post_init__(self):
        # derived once, where the schema describes it (config/schema.toml [[derived]], craneconfig)
        object.__setattr__(self, "_pivot", craneconfig.pivot_a(self))
        # the plant's own statement of the jib body's inertia about A (lib/: crane_harbour_jib_inertia)
        own = self.m1 * self.l1 * (self.lc1 - self.l1 / 6.0) if self.jib_inertia == "taper" else self.J_A
        object.__setattr__(self, "_J_jib", own + self.m_cw * self.l_cw * self.l_cw)

    @property
    def J_jib(self) -> float:
        """Inertia about A of the jib body: the jib's own plus the counterweight's m_cw l_cw^2."""
        return self._J_jib

    @property
    def jib_moment(self) -> float:
        """Static moment about A of the jib body per unit g cos(phi) [kg m]: m1 lc1 - m_cw l_cw."""
        return self.m1 * self.lc1 - self.m_cw * self.l_cw

    @property
    def pivot(self) -> tuple[float, float]:
        """Jib pivot A in the O frame: (x_A, z_A) = (xk + a, zk + b)."""
        return self._pivot


def load_crane(machine: str, path: str | os.PathLike | None = None):
    """Read the crane description of ``machine`` ('bridge' or 'harbour') from crane.ini."""
    path = Path(path or os.environ.get("CRANE_CONFIG") or DEFAULT_CONFIG)
    if machine == "bridge":
        cls, lcls = BridgeCrane, BridgeLimits
    elif machine == "harbour":
        cls, lcls = HarbourCrane, HarbourLimits
    else:
        raise ConfigError(f"unknown machine {machine!r} (allowed: bridge, harbour)")
    if not path.is_file():
        raise ConfigError(f"{path}: crane description file not found")
    cc = craneconfig.load_crane(path, machine=machine)
    sec, lsec = getattr(cc, machine), getattr(cc, f"{machine}_limits")
    lim = lcls(**{f.name: getattr(lsec, f.name) for f in fields(lcls)})
    return cls(limits=lim, **{f.name: getattr(sec, f.name) for f in fields(cls) if f.name != "limits"})


# ----------------------------------------------------------------------------------------------
# Plant-only parameters, with the rationale for every default
# ----------------------------------------------------------------------------------------------
@dataclass
class FrictionParams:
    """Trolley travel resistance: viscous plus Coulomb (stick/slip), configurable.

    coulomb_coeff: travel resistance of rail trolleys is 5..7 N per kN of wheel load (steel wheel on
    rail plus bearings); 0.006 is the middle.  The Coulomb level is coulomb_coeff * (m1 + m) * g (the
    nominal wheel load; the variation of the rope's vertical force with hoisting is neglected).
    viscous: gearbox churning and motor losses grow with speed; 500 N s/m makes the viscous part
    equal to the Coulomb part at about the trolley speed limit (1.6 kN at 3.5 m/s).
    """
    coulomb_coeff: float = 0.006   # [-]
    viscous: float = 500.0         # [N s/m]


@dataclass
class DriveParams:
    """A torque/force-controlled drive: first-order lag, saturation, watchdog, brake.

    tau: torque rise of a vector-controlled VFD incl. its speed/torque interface: 20 ms for the
    trolley, 50 ms for the big luffing drives.  The saturation limit is NOT here: it is the drive
    limit of crane.ini ([*.limits] drive_force / jib_torque / lever_torque).
    watchdog: like a CANopen RPDO event timer, 5 cycles of the 10 ms runtime (50 ms); 0 disables.
    brake: holding brakes are sized >= 1.5 x the rated drive torque (EN 13001 / FEM 1.001 practice),
    so brake_factor multiplies the saturation limit.  For the trolley (a travel drive) the brake is
    a friction brake decelerating the trolley + payload at ~1 m/s^2: brake force = brake_decel *
    (m1 + m).
    """
    tau: float = 0.02               # [s]
    watchdog: float = 0.05          # [s]
    brake_factor: float = 1.5       # [-] rotary drives: brake capacity = factor * limit
    brake_decel: float = 1.0        # [m/s^2] travel drive: brake force = decel * (m1 + m)


@dataclass
class HoistParams:
    """The hoist: a stiff speed-controlled drive with a rope-length position loop.

    The setpoint is a rope length (plus an optional speed feed-forward); the drive commands
    v = sat(v_ff + kp (l_set - l_measured), hoist_speed) and the rope speed follows v with a
    first-order lag tau (the speed loop of a hoist with its large rotor inertia: ~0.1 s).
    kp = 2 1/s keeps the position loop 2x slower than the speed loop.  The speed limit is crane.ini's
    hoist_speed.  On a watchdog trip or fault the hoist holds: v = 0 (brake), the lag then stops it.
    """
    tau: float = 0.1                # [s]
    kp: float = 2.0                 # [1/s]
    watchdog: float = 0.05          # [s]


@dataclass
class SensorParams:
    """One sensor: value = quantise(true(t - latency) + N(0, noise_std^2))."""
    noise_std: float = 0.0
    quantum: float = 0.0            # 0: no quantisation
    latency: float = 0.0            # [s]


def _default_sensors(machine: str) -> dict[str, SensorParams]:
    # Trolley: absolute encoder / laser distance meter, 1 mm steps, no noise beyond quantisation.
    # Rope length: hoist drum encoder, 1 mm of rope.
    # Rope angle: camera / inclinometer sway sensors: ~0.05 deg noise, 0.01 deg resolution, 20 ms
    #   image latency.
    # Jib / lever: 17-bit absolute encoders on the luffing gear: 2 pi / 2^17 rad.
    s = {
        "rope_length": SensorParams(0.0, 1e-3, 0.0),
        "rope_angle": SensorParams(math.radians(0.05), math.radians(0.01), 0.02),
    }
    if machine == "bridge":
        s["trolley_position"] = SensorParams(0.0, 1e-3, 0.0)
    else:
        s["jib_angle"] = SensorParams(0.0, 2.0 * math.pi / 2**17, 0.0)
        s["lever_angle"] = SensorParams(0.0, 2.0 * math.pi / 2**17, 0.0)
    return s


def _default_drives(machine: str) -> dict[str, DriveParams]:
    if machine == "bridge":
        return {"trolley": DriveParams(tau=0.02)}
    return {"jib": DriveParams(tau=0.05), "lever": DriveParams(tau=0.05)}


@dataclass
class PlantParams:
    """Everything the plant needs: the crane description plus the plant-only parameters."""
    machine: str
    crane: BridgeCrane | HarbourCrane
    #: Cycle of the runtime (one SYNC) [s] and RK4 substeps per cycle: 10 ms / 10 = 1 ms steps,
    #: ~ 1/100 of the fastest mechanical time constant (drive lag 20 ms) -> RK4 error ~ 1e-10.
    cycle: float = 0.01
    substeps: int = 10
    #: True payload mass [kg]; None = the plan's mass m of crane.ini (scenario: empty / full grab).
    payload_mass: float | None = None
    #: True rope length minus the length the hoist encoder reports [m] (scenario: rope length error).
    rope_length_error: float = 0.0
    friction: FrictionParams = field(default_factory=FrictionParams)
    drives: dict[str, DriveParams] = field(default_factory=dict)
    hoist: HoistParams = field(default_factory=HoistParams)
    sensors: dict[str, SensorParams] = field(default_factory=dict)
    #: Seed of the one RNG family (sensor noise, CAN faults): same seed -> bit-identical runs.
    seed: int = 1

    @property
    def mass(self) -> float:
        return self.crane.m if self.payload_mass is None else self.payload_mass

    @property
    def drive_names(self) -> tuple[str, ...]:
        return tuple(self.drives) + ("hoist",)

    def drive_limit(self, name: str) -> float:
        lim = self.crane.limits
        return {"trolley": getattr(lim, "drive_force", None), "jib": getattr(lim, "jib_torque", None),
                "lever": getattr(lim, "lever_torque", None), "hoist": lim.hoist_speed}[name]


def default_params(machine: str, config: str | os.PathLike | None = None, **overrides) -> PlantParams:
    """Crane description from crane.ini plus the documented plant-only defaults."""
    crane = load_crane(machine, config)
    p = PlantParams(machine=machine, crane=crane, drives=_default_drives(machine),
                    sensors=_default_sensors(machine))
    for k, v in overrides.items():
        if not hasattr(p, k):
            raise TypeError(f"unknown plant parameter {k!r}")
        setattr(p, k, v)
    return p


def replace(obj, **kw):
    return dataclasses.replace(obj, **kw)
