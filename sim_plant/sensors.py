"""Sensors: value = quantise(true(t - latency) + noise).

Latency: the sensor reports the true value sampled at the latest cycle end t_s <= t - latency
(zero-order hold on the cycle grid; before enough history exists, the initial value).  Noise:
Gaussian, from the sensor's own generator (spawned from the plant seed, so switching one sensor's
noise on or off does not change the others').  Quantisation: round to the nearest multiple of the
quantum.

Load cell (issue 15, on by default; ``[sensors.load_cell] enabled = false``: none): the rope force [N] at
the payload (the plant's true rope tension, ``Plant.rope_force``), as a load pin in the trolley's
rope sheave or a strain-gauge rope anchor measures it.  Defaults (``LOAD_CELL_DEFAULT``) of a
load pin of ~ 500 kN range: noise 200 N rms (0.04 % of range, a strain-gauge amplifier at this
bandwidth), 16-bit over +-330 kN -> 10 N steps, 50 ms latency (the amplifier's low-pass filter
and the sensor bus).  Its generator is its own ([seed, 0x10AD]): switching it on changes no other
sensor's noise.  ``gain`` (``[sensors.load_cell] gain``, default 1): the cell's calibration error,
value = quantise(gain * true(t - latency) + noise), e.g. 1.05 for a cell reading 5 % high (a load
pin calibrated against a wrong test weight, or its amplifier's span drifted); the runtime cannot
tell it from a heavier payload.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .params import SensorParams


@dataclass
class LoadCellParams(SensorParams):
    """The load cell: a sensor with a calibration gain (module doc)."""
    gain: float = 1.0               # [-] reading / true force


#: [sensors.load_cell] keys not given in the scenario (rationale in the module doc)
LOAD_CELL_DEFAULT = LoadCellParams(noise_std=200.0, quantum=10.0, latency=0.05)


def load_cell_rng(seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x10AD])))


class Sensor:
    def __init__(self, name: str, p: SensorParams, rng: np.random.Generator, initial: float):
        if p.noise_std < 0 or p.quantum < 0 or p.latency < 0:
            raise ValueError(f"sensor {name}: noise_std, quantum and latency must be >= 0")
        self.name, self.p, self.rng = name, p, rng
        self.latency_ns = int(round(p.latency * 1e9))
        self.gain = float(getattr(p, "gain", 1.0))
        if not (math.isfinite(self.gain) and self.gain > 0.0):
            raise ValueError(f"sensor {name}: gain must be finite and > 0, got {self.gain}")
        self.hist: deque[tuple[int, float]] = deque([(0, float(initial))])

    def sample(self, t_ns: int, true_value: float) -> float:
        self.hist.append((t_ns, float(true_value)))
        target = t_ns - self.latency_ns
        while len(self.hist) > 1 and self.hist[1][0] <= target:
            self.hist.popleft()
        v = self.hist[0][1]
        if self.gain != 1.0:
            v *= self.gain
        if self.p.noise_std > 0.0:
            v += self.p.noise_std * float(self.rng.standard_normal())
        if self.p.quantum > 0.0:
            x = v / self.p.quantum
            # round() is half-to-even like np.round, without numpy's per-call cost; copysign keeps
            # np.round's sign of zero, so the value is the same in every bit
            v = self.p.quantum * (math.copysign(float(round(x)), x) if math.isfinite(x) else x)
        return v
