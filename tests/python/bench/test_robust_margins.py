"""Issue 14's margin models (bench/control_margins.py): the bridge loop with the integral reduces to
the plain loop at wi = 0 and stays stable at the shipped corner; the harbour joint servo, sized on
the pose's inertia, is stable at the 20 ms hopper pose with the full grab."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from cranebench.paths import ROOT

_spec = importlib.util.spec_from_file_location("control_margins", ROOT / "bench" / "control_margins.py")
cm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cm)

SHIPPED = str(ROOT / "config" / "runtime.ini")


def _rho(m):
    return max(abs(np.linalg.eigvals(m)))


@pytest.mark.parametrize("l", [9.0, 21.0])
def test_bridge_map_without_integral_is_the_plain_loop(l):
    w, crane = cm.load(SHIPPED)
    m = crane["m"]
    M, _ = cm.bridge_map(w, crane, m, 1.2 * m, l, 0.0)
    Al, Bl, Cu, _ = cm.loop_ss(w, crane, m, 1.2 * m, l)
    closed = np.block([[Al, Bl], [Cu, np.zeros((1, 1))]])
    assert _rho(M) == pytest.approx(_rho(closed), rel=1e-9)


@pytest.mark.parametrize("period", [0.01, 0.02])
def test_bridge_integral_at_the_shipped_corner_is_stable(period):
    import configparser
    w, crane = cm.load(SHIPPED)
    rp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    rp.read(SHIPPED)
    wi = cm._num(rp["control"]["bridge_integral_bandwidth"])
    crane = {**crane, "T": period}
    m = crane["m"]
    for l in (9.0, 21.0):
        for f in (0.4, 1.0, 1.5):
            M, _ = cm.bridge_map(w, crane, m, f * m, l, wi)
            assert _rho(M) < 0.9995


def test_harbour_servo_has_margin_at_the_20ms_hopper_pose():
    h, c = cm.load_harbour(SHIPPED)
    phi0 = cm.h_pose(h, h["a"])
    rope = h["tip_height"] + h["b"]
    for f in (0.8, 1.0, 1.2):
        # the servo alone (the shipped default) and with both options
        for cascade, integral in ((False, False), (True, True)):
            M, keep = cm.h_loop(h, c, 0.02, phi0, rope, h["m"], f * h["m"], cascade=cascade, integral=integral)
            if not cascade:
                # the undamped pendulum's modes stay on the unit circle without the cascade: the joints' own loop
                idx = [keep.index(i) for i in (0, 1, 2, 3, 6, 7)]
                M = M[np.ix_(idx, idx)]
            assert _rho(M) < 0.999
