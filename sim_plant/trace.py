"""Trace of the true states (one row per cycle) and the end-of-phase summary.

Columns: ``Plant.true_state``.  With a grab cycle (scenario ``[grab]``) also payload_mass [kg],
payload_mass_rate [kg/s], grab_state (0 FULL, 1 OPENING, 2 EMPTY, 3 CLOSING), cargo_discharged
[kg] (total so far) and runtime_phase (the Command frame's phase, -1 before one arrived); with a
load cell (``[sensors.load_cell]``) load_cell [N], the reading sent in that cycle's feedback.
Without them the columns are exactly those of the constant-mass plant."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np


class Trace:
    def __init__(self):
        self.rows: list[dict] = []

    def add(self, row: dict):
        self.rows.append({k: float(v) for k, v in row.items()})

    def arrays(self) -> dict[str, np.ndarray]:
        if not self.rows:
            return {}
        keys = list(self.rows[0])
        return {k: np.array([r[k] for r in self.rows]) for k in keys}

    def save(self, path: str | Path):
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".npz":
            np.savez(path, **self.arrays())
        else:
            with open(path, "w", newline="") as f:
                w = csv.writer(f)
                keys = list(self.rows[0]) if self.rows else []
                w.writerow(keys)
                for r in self.rows:
                    w.writerow([repr(r[k]) for k in keys])


def summary(trace: Trace, phases, g: float) -> dict:
    """Per phase end: payload position error and residual sway.

    Residual sway amplitude at t_end: sqrt(psi^2 + (psi' / w)^2), w = sqrt(g / l), the amplitude
    of the free small-angle swing that remains (energy-equivalent); also the largest |psi| seen
    in one pendulum period after t_end (when the trace covers it)."""
    a = trace.arrays()
    out = {"phases": []}
    if not a:
        return out
    t = a["t"]
    for ph in phases:
        if t[-1] + 1e-12 < ph.t_end:
            out["phases"].append({"name": ph.name, "t_end": ph.t_end, "reached": False})
            continue
        i = int(np.argmin(np.abs(t - ph.t_end)))
        psi, psid, l = a["psi"][i], a["psi_rate"][i], a["rope_length"][i]
        w = math.sqrt(g / l)
        T = 2 * math.pi / w
        win = (t >= t[i]) & (t <= t[i] + T)
        out["phases"].append({
            "name": ph.name, "t_end": float(t[i]), "reached": True,
            "x_error": float(a["payload_x"][i] - ph.x), "z_error": float(a["payload_z"][i] - ph.z),
            "position_error": float(math.hypot(a["payload_x"][i] - ph.x, a["payload_z"][i] - ph.z)),
            "residual_sway_amplitude": float(math.hypot(psi, psid / w)),
            "max_abs_psi_next_period": float(np.max(np.abs(a["psi"][win]))),
            "period_covered": bool(t[-1] >= t[i] + T),
        })
        for col in ("payload_mass", "load_cell"):       # grab cycle / load cell runs only
            if col in a:
                out["phases"][-1][col] = float(a[col][i])
    if "cargo_discharged" in a:
        out["grab"] = {"cargo_discharged": float(a["cargo_discharged"][-1]),
                       "payload_mass_min": float(np.min(a["payload_mass"])),
                       "payload_mass_max": float(np.max(a["payload_mass"]))}
    return out


def save_summary(s: dict, path: str | Path):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(s, indent=2) + "\n")
