"""Disturbances and faults that the plant applies (the scenario file fills these in).

Payload mass and rope length error are plant parameters (``PlantParams.payload_mass`` /
``rope_length_error``); the time-dependent ones are here.  CAN faults (drop, delay, corruption,
stop responding) are applied by the CAN adapter, not by the physics.
The grab cycle (``grab``: discharge and digging, ``grab.py``) and the load cell (``load_cell``,
``sensors.py``) are scenario inputs of the plant too and travel here, so whatever builds the plant
from a scenario (CLI, offline loop) gets them; the grab None (a constant mass) and the load cell on (``LOAD_CELL_DEFAULT``) by default.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .grab import GrabConfig
from .params import SensorParams
from .sensors import LOAD_CELL_DEFAULT


@dataclass(frozen=True)
class Gust:
    """A '1 - cos' gust: F(t) = amplitude * (1 - cos(2 pi (t - start) / duration)) / 2 on
    [start, start + duration], a horizontal force on the payload [N], +x towards the hopper."""
    start: float
    duration: float
    amplitude: float

    def force(self, t: float) -> float:
        if self.start <= t <= self.start + self.duration:
            return 0.5 * self.amplitude * (1.0 - math.cos(2.0 * math.pi * (t - self.start) / self.duration))
        return 0.0


@dataclass(frozen=True)
class Wind:
    mean: float = 0.0                      # steady horizontal force on the payload [N]
    gusts: tuple[Gust, ...] = ()

    def force(self, t: float) -> float:
        return self.mean + sum(g.force(t) for g in self.gusts)


@dataclass(frozen=True)
class DriveFault:
    """Drive ``drive`` reports a fault (and brakes/holds) from ``at`` for ``duration`` s
    (None: until the end of the run).  After it ends, a fault reset clears it."""
    drive: str
    at: float
    duration: float | None = None

    def active(self, t: float) -> bool:
        return t >= self.at and (self.duration is None or t < self.at + self.duration)


@dataclass(frozen=True)
class CanFaults:
    drop_probability: float = 0.0          # each outgoing feedback frame is dropped with this p
    corrupt_probability: float = 0.0       # ... or sent with one payload bit flipped (E2E fails)
    delay_cycles: int = 0                  # feedback answers are sent this many cycles late
    stop_responding_at: float | None = None  # from this time on the plant sends nothing at all


@dataclass(frozen=True)
class Phase:
    """A phase end at which the summary reports residual sway and payload position error."""
    name: str
    t_end: float
    x: float
    z: float


@dataclass(frozen=True)
class Disturbances:
    wind: Wind = field(default_factory=Wind)
    drive_faults: tuple[DriveFault, ...] = ()
    can: CanFaults = field(default_factory=CanFaults)
    grab: GrabConfig | None = None            # None: constant payload mass
    # the plant's load cell, on by default; None: none ([sensors.load_cell] enabled = false)
    load_cell: SensorParams | None = field(default_factory=lambda: dataclasses.replace(LOAD_CELL_DEFAULT))
