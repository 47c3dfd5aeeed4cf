"""Phase II under time reversal: the return trip from the hopper is the transfer played backwards.

The return from the end point (x0 + xk, z0 + zk) by (-xk, -zk) visits the transfer's states in
reverse order. Every quantity is a function of the payload state, so under t -> tc - t the even
derivatives (positions, accelerations, psi, S, rope length, trolley/sheave position and
acceleration, F_d, the harbour angles and torques - eq. (1a) has only accelerations and squared
velocities) are unchanged and the odd ones change sign. Right-hand limits map to left-hand limits,
so the row at tau (a right-hand limit on both sides) is compared only for the quantities that are
continuous there.
"""
from __future__ import annotations

import numpy as np
import pytest

EVEN = ["x", "xdd", "xdddd", "z", "zdd", "zdddd", "psi", "psidd", "S", "xi", "xidd", "l", "ldd"]
ODD = ["xd", "xddd", "zd", "zddd", "psid", "Sd", "xid", "ld"]
MACHINE_EVEN = {"bridge": ["Fd"], "harbour": ["phi", "phidd", "theta", "thetadd", "M_A", "M_B"]}
MACHINE_ODD = {"bridge": [], "harbour": ["phid", "thetad"]}
JUMP_AT_TAU = {"zddd", "zdddd", "psidd", "Sd", "xidd", "ldd", "Fd", "phidd", "thetadd", "M_A", "M_B"}


@pytest.mark.parametrize("machine,xk,zk,tc", [("bridge", 9.0, 8.0, 20.0), ("bridge", -23.0, -6.0, 31.0),
                                              ("harbour", 20.0, 8.0, 20.0), ("harbour", 14.0, 3.0, 26.0)])
def test_return_is_the_time_reversal_of_the_transfer(crane_plan, machine, xk, zk, tc):
    dt = tc / 256  # rows k and 256 - k are mirror instants, exactly
    fwd = crane_plan.csv(machine, xk=xk, zk=zk, tc=tc, dt=dt)
    back = crane_plan.csv(machine, x0=xk, z0=zk, xk=-xk, zk=-zk, tc=tc, dt=dt, direction="return")
    n = len(fwd["t"])
    assert n == 257 and np.array_equal(back["t"][::-1], tc - fwd["t"])
    mid = n // 2
    for name in EVEN + ODD + MACHINE_EVEN[machine] + MACHINE_ODD[machine]:
        sign = -1.0 if name in ODD + MACHINE_ODD[machine] else 1.0
        a, b = fwd[name], sign * back[name][::-1]
        keep = np.ones(n, bool)
        if name in JUMP_AT_TAU:
            keep[mid] = False
        scale = max(np.max(np.abs(a)), 1e-300)
        err = np.max(np.abs(a[keep] - b[keep])) / scale
        assert err < 1e-9, (name, err)
    # the quantities that jump at tau really do jump (so excluding that row hides nothing else)
    assert abs(fwd["zddd"][mid] - fwd["zddd"][mid - 1]) > 0.1 * np.max(np.abs(fwd["zddd"]))


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_shortest_safe_tc_is_the_same_both_ways(crane_plan, machine):
    p = crane_plan.json(machine)["parameters"]
    fwd = crane_plan.json(machine, tc="auto")
    back = crane_plan.json(machine, tc="auto", direction="return", x0=p["xk"], z0=p["zk"], xk=-p["xk"], zk=-p["zk"])
    assert back["binding_limit"] == fwd["binding_limit"]
    assert back["tc"] == pytest.approx(fwd["tc"], abs=2e-3)  # the CLI's search tolerance is 1e-3 s
    for name, peak in fwd["peaks"].items():
        assert back["peaks"][name]["value"] == pytest.approx(peak["value"], rel=1e-6), name
