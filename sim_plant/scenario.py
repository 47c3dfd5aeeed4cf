"""Scenario files: disturbances, faults and plant-parameter overrides for one run.

TOML (``.toml``) or JSON (``.json``); every section and field is optional.  Example::

    seed = 7
    duration = 30.0                  # free-running mode: stop after this many seconds
    [payload]
    mass = 10000.0                   # true grab + cargo mass [kg] (plan: crane.ini m); empty grab
    [rope]
    length_error = 0.3               # true rope length - encoder reading [m]
    [wind]
    mean = 0.0                       # steady horizontal force on the payload [N]
    [[wind.gust]]
    start = 5.0
    duration = 4.0
    amplitude = 3000.0               # 1-cos gust peak [N], + towards the hopper
    [[drive_fault]]
    drive = "trolley"
    at = 12.0
    duration = 1.0                   # omit: permanent
    [can]
    drop_probability = 0.01
    corrupt_probability = 0.0
    delay_cycles = 0
    stop_responding_at = 25.0
    [friction]
    coulomb_coeff = 0.006
    viscous = 500.0
    [drives.trolley]
    tau = 0.02
    watchdog = 0.05
    [hoist]
    tau = 0.1
    [sensors.rope_angle]
    noise_std = 0.001
    quantum = 0.0002
    latency = 0.02
    [initial]
    psi = 0.02
    [[phase]]
    name = "transfer"
    t_end = 20.0
    x = 9.0
    z = 8.0
    [grab]                           # the grab cycle (grab.py); absent: constant payload mass
    empty_mass = 5000.0              # runtime.ini [cycle] empty_grab_mass [kg], required
    opening_time = 3.0               # discharge: cargo out over this time [s]
    discharge_at = [20.0]            # also open at these times (plant-only runs; else the phase)
    [grab.dig]                       # digging at the vessel; absent: the grab stays empty
    fill_min = 0.7                   # fill drawn per dig in [fill_min, fill_max] x rated cargo
    fill_max = 1.1
    closing_time = 3.0               # [s]
    at = []                          # also dig at these times [s]
    reach = 2.0                      # phase-driven dig only within this |x| of O [m]
    settle = false                   # re-initialise the pendulum at rest at the dig point
    x_min = -1.0                     # dig point = O + (dx, dz), dx in [x_min, x_max] [m]
    x_max = 1.0
    z_min = -1.0                     # dz in [z_min, z_max] [m]
    z_max = 0.0
    [sensors.load_cell]              # the load cell (sensors.py); absent: the default cell; enabled = false: none
    noise_std = 200.0                # [N]
    quantum = 10.0                   # [N]
    latency = 0.05                   # [s]
    gain = 1.0                       # calibration: reading / true force (1.05: 5 % high)
    [canopen]                        # the nodes' CiA 301 layer (canopen_node.py)
    enabled = true                   # false: the bare frame layer (no boot-up, NMT, SDO, EMCY)
    autostart = true                 # boot-up, then operational on their own (the runtime sends no
                                     # NMT); false: pre-operational until an NMT start

Errors raise ``ScenarioError`` with one message naming the file, the field (dotted path, list
index in brackets), the value and the allowed range or type, e.g.
``scn.toml: wind.gust[0].amplitude = 1000000.0 is out of range [-100000.0, 100000.0] N``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from pathlib import Path

from .canopen_node import CanopenConfig
from .disturbances import CanFaults, DriveFault, Disturbances, Gust, Phase, Wind
from .grab import DigConfig, GrabConfig
from .params import DriveParams, FrictionParams, HoistParams, PlantParams, SensorParams
from .plant import InitialState
from .sensors import LOAD_CELL_DEFAULT


class ScenarioError(ValueError):
    pass


# RK4 on a first-order lag y' = -y / tau is stable for h / tau <= 2.785 (the real-axis bound of its
# stability polynomial 1 + z + z^2/2 + z^3/6 + z^4/24); a drive lag beyond it grows without bound and
# the run ends in NaN or a math domain error, so such a scenario is refused at load.
RK4_LAG_LIMIT = 2.785


def check_resolvable(p: PlantParams, src: str = "<scenario>") -> None:
    """Every drive's (and the hoist's) time constant is resolvable by the integrator's substep
    h = cycle / substeps; else ScenarioError naming the smallest tau for the step and the substeps
    the given tau needs. Called once cycle and substeps are final (sim_plant's CLI applies its
    --cycle / --substeps after the scenario), before the plant is built."""
    h = p.cycle / p.substeps
    lags = [(f"drives.{n}.tau", d.tau) for n, d in p.drives.items()] + [("hoist.tau", p.hoist.tau)]
    for path, tau in lags:
        if h / tau > RK4_LAG_LIMIT:
            need = math.ceil(p.cycle / (RK4_LAG_LIMIT * tau))
            raise ScenarioError(
                f"{src}: {path} = {tau!r} s is too short for the integrator: with cycle {p.cycle!r} s and "
                f"substeps {p.substeps} (step {h:.4g} s) the smallest tau is {h / RK4_LAG_LIMIT:.4g} s; "
                f"tau {tau!r} s needs substeps >= {need}")


INF = math.inf
# (kind, lo, hi, unit) per leaf field; kind: "float", "int", "str", "float?" (number or absent)
NUM = lambda lo, hi, unit="": ("float", lo, hi, unit)  # noqa: E731

SCHEMA_TOP = {"seed": ("int", 0, 2**63 - 1, ""), "duration": NUM(0.0, 1e6, "s"),
              "cycle": NUM(1e-4, 1.0, "s"), "substeps": ("int", 1, 1000, "")}
SCHEMA = {
    "payload": {"mass": NUM(1.0, 1e6, "kg")},
    "rope": {"length_error": NUM(-10.0, 10.0, "m")},
    "wind": {"mean": NUM(-1e5, 1e5, "N")},
    "wind.gust": {"start": NUM(0.0, 1e6, "s"), "duration": NUM(1e-3, 1e4, "s"),
                  "amplitude": NUM(-1e5, 1e5, "N")},
    "drive_fault": {"drive": ("str", None, None, ""), "at": NUM(0.0, 1e6, "s"),
                    "duration": NUM(0.0, 1e6, "s")},
    "can": {"drop_probability": NUM(0.0, 1.0), "corrupt_probability": NUM(0.0, 1.0),
            "delay_cycles": ("int", 0, 1000, "cycles"), "stop_responding_at": NUM(0.0, 1e6, "s")},
    "friction": {"coulomb_coeff": NUM(0.0, 1.0), "viscous": NUM(0.0, 1e7, "N s/m")},
    "drives.*": {"tau": NUM(1e-4, 10.0, "s"), "watchdog": NUM(0.0, 60.0, "s"),
                 "brake_factor": NUM(0.0, 100.0), "brake_decel": NUM(0.0, 100.0, "m/s^2")},
    "hoist": {"tau": NUM(1e-3, 10.0, "s"), "kp": NUM(0.0, 1e3, "1/s"), "watchdog": NUM(0.0, 60.0, "s")},
    "sensors.*": {"noise_std": NUM(0.0, 1e3), "quantum": NUM(0.0, 1e3), "latency": NUM(0.0, 10.0, "s")},
    "initial": {"xi": NUM(-100.0, 100.0, "m"), "phi": NUM(-math.pi, math.pi, "rad"),
                "theta": NUM(-math.pi, math.pi, "rad"), "psi": NUM(-1.5, 1.5, "rad"),
                "psi_rate": NUM(-10.0, 10.0, "rad/s"), "rope_length": NUM(0.1, 200.0, "m")},
    "phase": {"name": ("str", None, None, ""), "t_end": NUM(0.0, 1e6, "s"),
              "x": NUM(-1e3, 1e3, "m"), "z": NUM(-1e3, 1e3, "m")},
}
REQUIRED = {"wind.gust": ("start", "duration", "amplitude"), "drive_fault": ("drive", "at"),
            "phase": ("name", "t_end", "x", "z")}
LISTS = {"wind.gust", "drive_fault", "phase"}

# The grab cycle and the load cell (issue 15): kinds as SCHEMA, plus "times" (a list of times [s])
# and "bool".  Ranges: opening / closing 0.1 to 60 s (typically 2 to 4 s); fills 0 to 2 x the rated
# cargo; dig-point offsets within +-20 m of O.
GRAB_SCHEMA = {
    "grab": {"empty_mass": NUM(1.0, 1e6, "kg"), "opening_time": NUM(0.1, 60.0, "s"),
             "discharge_at": ("times", 0.0, 1e6, "s")},
    "grab.dig": {"fill_min": NUM(0.0, 2.0), "fill_max": NUM(0.0, 2.0), "closing_time": NUM(0.1, 60.0, "s"),
                 "at": ("times", 0.0, 1e6, "s"), "reach": NUM(0.0, 1e3, "m"), "settle": ("bool", None, None, ""),
                 "x_min": NUM(-20.0, 20.0, "m"), "x_max": NUM(-20.0, 20.0, "m"),
                 "z_min": NUM(-20.0, 20.0, "m"), "z_max": NUM(-20.0, 20.0, "m")},
    "sensors.load_cell": {"noise_std": NUM(0.0, 1e5, "N"), "quantum": NUM(0.0, 1e5, "N"),
                          "latency": NUM(0.0, 10.0, "s"), "gain": NUM(0.5, 2.0),
                          "enabled": ("bool", None, None, "")},
}


def _check_grab_table(src, path, table, schema):
    if not isinstance(table, dict):
        raise ScenarioError(f"{src}: {path} must be a table")
    out = {}
    for k, v in table.items():
        if k not in schema:
            raise ScenarioError(f"{src}: unknown field {path}.{k} (allowed: {', '.join(schema)})")
        kind, lo, hi, unit = schema[k]
        if kind == "bool":
            if not isinstance(v, bool):
                raise ScenarioError(f"{src}: {path}.{k} = {v!r} must be true or false")
            out[k] = v
        elif kind == "times":
            if not isinstance(v, list):
                raise ScenarioError(f"{src}: {path}.{k} = {v!r} must be a list of times [s]")
            out[k] = tuple(_check_leaf(src, f"{path}.{k}[{i}]", x, NUM(lo, hi, unit)) for i, x in enumerate(v))
        else:
            out[k] = _check_leaf(src, f"{path}.{k}", v, schema[k])
    return out


def _ordered(src, path, t, lo_key, hi_key, lo_default, hi_default, unit=""):
    lo, hi = t.get(lo_key, lo_default), t.get(hi_key, hi_default)
    if lo > hi:
        raise ScenarioError(f"{src}: {path}.{lo_key} = {lo!r} must be <= {path}.{hi_key} = {hi!r}{unit}")


def _parse_grab(src, v, p, payload_mass_set):
    """[grab] and [grab.dig] -> GrabConfig (checked against crane.ini's rated mass m)."""
    if not isinstance(v, dict):
        raise ScenarioError(f"{src}: grab must be a table")
    g = dict(v)
    dig_table = g.pop("dig", None)
    t = _check_grab_table(src, "grab", g, GRAB_SCHEMA["grab"])
    if "empty_mass" not in t:
        raise ScenarioError(f"{src}: grab.empty_mass is required (runtime.ini [cycle] empty_grab_mass)")
    m_rated = p.crane.m
    if t["empty_mass"] >= m_rated:
        raise ScenarioError(f"{src}: grab.empty_mass = {t['empty_mass']!r} must be below the rated grab + "
                            f"cargo mass m = {m_rated} kg of crane.ini [{p.machine}]")
    dig = None
    if dig_table is not None:
        d = _check_grab_table(src, "grab.dig", dig_table, GRAB_SCHEMA["grab.dig"])
        ref = DigConfig()
        _ordered(src, "grab.dig", d, "fill_min", "fill_max", ref.fill_min, ref.fill_max)
        _ordered(src, "grab.dig", d, "x_min", "x_max", ref.x_min, ref.x_max, " m")
        _ordered(src, "grab.dig", d, "z_min", "z_max", ref.z_min, ref.z_max, " m")
        if payload_mass_set:
            raise ScenarioError(f"{src}: payload.mass and grab.dig both set the payload mass "
                                f"(with grab.dig it is empty_mass + the drawn fill x rated cargo)")
        dig = DigConfig(**d)
    return GrabConfig(dig=dig, **t)


CANOPEN_KEYS = ("enabled", "autostart")


def _parse_canopen(src, v) -> CanopenConfig:
    if not isinstance(v, dict):
        raise ScenarioError(f"{src}: canopen must be a table")
    for k, val in v.items():
        if k not in CANOPEN_KEYS:
            raise ScenarioError(f"{src}: unknown field canopen.{k} (allowed: {', '.join(CANOPEN_KEYS)})")
        if not isinstance(val, bool):
            raise ScenarioError(f"{src}: canopen.{k} = {val!r} must be true or false")
    return CanopenConfig(**v)


def _check_leaf(src, path, value, spec):
    kind, lo, hi, unit = spec
    u = f" {unit}" if unit else ""
    if kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(f"{src}: {path} = {value!r} must be a string")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        what = "an integer" if kind == "int" else "a number"
        raise ScenarioError(f"{src}: {path} = {value!r} must be {what}")
    if kind == "int" and not isinstance(value, int):
        raise ScenarioError(f"{src}: {path} = {value!r} must be an integer")
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"{src}: {path} = {value!r} must be finite")
    if not (lo <= value <= hi):
        raise ScenarioError(f"{src}: {path} = {value!r} is out of range [{lo}, {hi}]{u}")
    return int(value) if kind == "int" else float(value)


check_leaf = _check_leaf     # public: cranebench's scenario runner checks its own keys the same way


def _check_table(src, path, table, schema, required=()):
    if not isinstance(table, dict):
        raise ScenarioError(f"{src}: {path} must be a table")
    out = {}
    for k, v in table.items():
        if k not in schema:
            raise ScenarioError(f"{src}: unknown field {path}.{k} (allowed: {', '.join(schema)})")
        out[k] = _check_leaf(src, f"{path}.{k}", v, schema[k])
    for k in required:
        if k not in out:
            raise ScenarioError(f"{src}: {path}.{k} is required")
    return out


@dataclasses.dataclass
class Scenario:
    params: PlantParams
    disturbances: Disturbances
    initial: InitialState
    phases: tuple[Phase, ...]
    duration: float | None = None
    canopen: CanopenConfig = dataclasses.field(default_factory=CanopenConfig)


def load_scenario_data(data: dict, params: PlantParams, src: str = "<scenario>") -> Scenario:
    """Validate ``data`` (a parsed TOML/JSON document) and apply it to a copy of ``params``."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{src}: the document must be a table")
    p = dataclasses.replace(params, drives=dict(params.drives), sensors=dict(params.sensors))
    top_tables = {k.split(".")[0] for k in SCHEMA} | {"grab", "canopen"}
    duration = None
    for k, v in data.items():
        if k in SCHEMA_TOP:
            val = _check_leaf(src, k, v, SCHEMA_TOP[k])
            if k == "duration":
                duration = val
            else:
                setattr(p, k, val)
        elif k not in top_tables:
            raise ScenarioError(f"{src}: unknown field {k} (allowed: "
                                f"{', '.join(list(SCHEMA_TOP) + sorted(top_tables))})")
    drive_names = p.drive_names
    gusts, faults, phases = [], [], []
    mean = 0.0
    initial = InitialState()
    can = CanFaults()
    grab, load_cell = None, LOAD_CELL_DEFAULT  # the plant has its load cell unless disabled
    canopen = CanopenConfig()
    for sect, v in data.items():
        if sect in SCHEMA_TOP:
            continue
        if sect == "wind":
            if not isinstance(v, dict):
                raise ScenarioError(f"{src}: wind must be a table")
            w = dict(v)
            glist = w.pop("gust", [])
            mean = _check_table(src, "wind", w, SCHEMA["wind"]).get("mean", 0.0)
            if not isinstance(glist, list):
                raise ScenarioError(f"{src}: wind.gust must be a list of tables ([[wind.gust]])")
            for i, g in enumerate(glist):
                gusts.append(Gust(**_check_table(src, f"wind.gust[{i}]", g, SCHEMA["wind.gust"],
                                                 REQUIRED["wind.gust"])))
        elif sect in ("drive_fault", "phase"):
            if not isinstance(v, list):
                raise ScenarioError(f"{src}: {sect} must be a list of tables ([[{sect}]])")
            for i, item in enumerate(v):
                t = _check_table(src, f"{sect}[{i}]", item, SCHEMA[sect], REQUIRED[sect])
                if sect == "drive_fault":
                    if t["drive"] not in drive_names:
                        raise ScenarioError(f"{src}: drive_fault[{i}].drive = {t['drive']!r} is not a "
                                            f"drive of the {p.machine} (allowed: {', '.join(drive_names)})")
                    faults.append(DriveFault(**t))
                else:
                    phases.append(Phase(**t))
        elif sect in ("drives", "sensors"):
            if not isinstance(v, dict):
                raise ScenarioError(f"{src}: {sect} must be a table")
            target = p.drives if sect == "drives" else p.sensors
            for name, sub in v.items():
                if sect == "sensors" and name == "load_cell":
                    t = _check_grab_table(src, "sensors.load_cell", sub, GRAB_SCHEMA["sensors.load_cell"])
                    on = t.pop("enabled", True)
                    load_cell = dataclasses.replace(LOAD_CELL_DEFAULT, **t) if on else None
                    continue
                if name not in target:
                    raise ScenarioError(f"{src}: unknown field {sect}.{name} (allowed: {', '.join(target)})")
                t = _check_table(src, f"{sect}.{name}", sub, SCHEMA[f"{sect}.*"])
                target[name] = dataclasses.replace(target[name], **t)
        elif sect == "canopen":
            canopen = _parse_canopen(src, v)
        elif sect == "grab":
            payload = data.get("payload")
            grab = _parse_grab(src, v, p, isinstance(payload, dict) and "mass" in payload)
        else:
            t = _check_table(src, sect, v, SCHEMA[sect])
            if sect == "payload" and "mass" in t:
                p.payload_mass = t["mass"]
            elif sect == "rope" and "length_error" in t:
                p.rope_length_error = t["length_error"]
            elif sect == "can":
                can = CanFaults(**t)
            elif sect == "friction":
                p.friction = dataclasses.replace(p.friction, **t)
            elif sect == "hoist":
                p.hoist = dataclasses.replace(p.hoist, **t)
            elif sect == "initial":
                bad = {"bridge": ("phi", "theta"), "harbour": ("xi",)}[p.machine]
                for k in t:
                    if k in bad:
                        raise ScenarioError(f"{src}: initial.{k} does not apply to the {p.machine}")
                initial = InitialState(**t)
    if not phases:
        cr = p.crane
        phases = [Phase("transfer", cr.tc, cr.xk, cr.zk)]
    return Scenario(p, Disturbances(Wind(mean, tuple(gusts)), tuple(faults), can, grab, load_cell),
                    initial, tuple(phases), duration, canopen)


def load_scenario(path: str | Path, params: PlantParams) -> Scenario:
    path = Path(path)
    src = str(path)
    try:
        text = path.read_bytes()
    except OSError as e:
        raise ScenarioError(f"{src}: cannot read scenario file ({e.strerror})") from None
    try:
        if path.suffix == ".json":
            data = json.loads(text)
        elif path.suffix == ".toml":
            data = tomllib.loads(text.decode("utf-8"))
        else:
            raise ScenarioError(f"{src}: unknown scenario format {path.suffix!r} (use .toml or .json)")
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{src}: syntax error: {e}") from None
    return load_scenario_data(data, params, src)


def default_scenario(params: PlantParams) -> Scenario:
    return load_scenario_data({}, params)
