"""The shipped bridge feedback keeps its stability margins (docs/CONTROL.md "Stability margins",
"Noise design"): bench/control_margins.py's independent numpy model of the loop broken at the force,
with the observer and the one-cycle latency as the C code runs them."""
from __future__ import annotations

import importlib.util

import pytest

from cranebench.paths import ROOT

_spec = importlib.util.spec_from_file_location("control_margins", ROOT / "bench" / "control_margins.py")
cm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cm)

SHIPPED = ROOT / "config" / "runtime.ini"
GM_DB, PM_DEG = 6.0, 30.0   # the noise design's target (issue 14/15)


def _worst(w, crane, mass, lengths, period):
    crane = {**crane, "T": period}
    out = []
    for l in lengths:
        for f in (0.8, 1.0, 1.2):
            out.append(cm.margins(w, crane, mass, f * mass, l, nfreq=2000))
    return (min(r["gm_up_db"] for r in out), max(r["gm_dn_db"] for r in out), min(r["pm_deg"] for r in out),
            max(r["rho"] for r in out))


@pytest.mark.parametrize("period", [0.01, 0.02])
@pytest.mark.parametrize("which", ["full", "empty"])
def test_shipped_margins(period, which):
    w, crane = cm.load(str(SHIPPED))
    mass = crane["m"] if which == "full" else crane["empty"]
    # the table's ends (the hopper's 9 m, the lowest vessel end point's 21 m) and the vessel's 17 m
    up, dn, pm, rho = _worst(w, crane, mass, (crane["zt"] - 8.0, crane["zt"], crane["zt"] + 4.0), period)
    assert rho < 1.0
    assert up >= GM_DB and dn <= -GM_DB and pm >= PM_DEG, (up, dn, pm)


def test_fast_lqr_with_the_slow_observer_misses():
    """Negative control: the observer tuned to the noise under the previous, fast regulator (the
    real-cycle scenario's former angle_noise 0.06 with r_force 1e-7) loses the margins at 21 m."""
    w, crane = cm.load(str(SHIPPED))
    w = {**w, "angle_noise": 0.06, "r_force": 1.0e-7, "q_angle": 1.0e6, "q_rate": 1.0e5}
    up, dn, pm, _ = _worst(w, crane, crane["m"], (crane["zt"] + 4.0,), 0.01)
    assert up < GM_DB and pm < PM_DEG
