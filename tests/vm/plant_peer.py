"""A scripted controller for the simulated plant: streams the paper's bridge feedforward over CAN,
one cycle per SYNC, the way crane-runtime does (Command, setpoints, then SYNC), and reads back the
feedback frames of each cycle. Used by test_plant_vcan.py on a real vcan0; the planned profile
comes from crane-plan, so the plant is driven by the library's own setpoints.
"""
from __future__ import annotations

import csv
import io
import math
import subprocess

import can

CYCLE = 0.01


def planned_profile(crane_plan: str, tc: float = 20.0, dt: float = CYCLE / 2.0) -> dict[str, list[float]]:
    """The paper's example from crane-plan at half the cycle, so the midpoint of every cycle is a row."""
    out = subprocess.run([crane_plan, "bridge", "--xk", "9", "--zk", "8", "--tc", repr(tc), "--zt", "17",
                          "--m1", "15000", "--m", "12500", "--g", "9.81", "--dt", repr(dt)],
                         check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def setpoints_per_cycle(prof: dict[str, list[float]], hold_cycles: int) -> list[tuple[float, float, float]]:
    """(force, rope length, rope speed) per cycle k: the force and rope speed at the cycle's midpoint
    (the zero-order hold then errs by O(dt^2), not O(dt)), the rope length at its start (where the
    hoist's encoder reads it). After tc: zero force, the rope held."""
    n = (len(prof["t"]) - 1) // 2
    sp = [(prof["Fd"][2 * k + 1], prof["l"][2 * k], prof["ld"][2 * k + 1]) for k in range(n)]
    sp += [(0.0, prof["l"][-1], 0.0)] * hold_cycles
    return sp


def run(bus: can.BusABC, cat, setpoints, timeout: float = 5.0) -> list[dict]:
    """Streams the setpoints; returns per cycle the decoded feedback frames {name: values}."""
    per_cycle = []
    for k, (force, length, speed) in enumerate(setpoints):
        for name, values in (("Command", {"Mode": 2, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1,
                                          "Phase": 1, "Tick": k % 65536}),
                             ("TrolleySetpoint", {"Force": force}),
                             ("HoistSetpoint", {"Mode": 1, "Length": length, "Speed": speed})):
            arb, data = cat.encode(name, values)
            bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
        bus.send(can.Message(arbitration_id=0x080, data=[k % 240 + 1], is_extended_id=False))
        got: dict[str, dict] = {}
        want = {"TrolleyFeedback", "HoistFeedback", "RopeAngle"}
        while not want <= got.keys():
            m = bus.recv(timeout=timeout)
            if m is None:
                raise TimeoutError(f"cycle {k}: no feedback for {sorted(want - got.keys())}")
            d = cat.decode(m.arbitration_id, bytes(m.data))
            if d.name is not None and d.ok:
                got[d.name] = d.values
        per_cycle.append(got)
    return per_cycle


def residual_sway_deg(psi: list[float], psi_rate: list[float], rope_length: float, g: float) -> float:
    """Amplitude of the free pendulum swing at the end: sqrt(psi^2 + (psi'/omega)^2)."""
    w = math.sqrt(g / rope_length)
    return math.degrees(math.hypot(psi[-1], psi_rate[-1] / w))
