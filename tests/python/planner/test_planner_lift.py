"""The lift that overlaps the travel (crane-plan --lift overlap) against the 50-digit references.

The references of test_planner_mpmath.py (the paper's 8x8 exponential solve) and
test_planner_smooth.py (the 10x10 raw-exponential solve) are reused for the horizontal motion, which
the lift does not change; their vertical boundary-value solves (z^(6) = 0 with rest to z'' at both
ends, z^(8) = 0 with rest to z''') are repeated on the lift window [0, F tc] (transfer) or
[tc - F tc, tc] (return) instead of the paper's half, i.e. the window's polynomial is found by the
reference, not copied. Error measure and bound as there: each quantity over its own scale, 1e-9.

Then the non-linear trolley-pendulum of test_planner_nonlinear.py is driven open loop by the
overlap plan's F_d and hoist programme and must end at rest (residual sway < 1e-6 deg).
"""
from __future__ import annotations

import math
import types
from concurrent.futures import ThreadPoolExecutor

import mpmath as mp
import numpy as np
import pytest

from test_planner_mpmath import Reference as PaperRef, _poly_derivative as _pd_paper  # noqa: E402
from test_planner_smooth import Reference as SmoothRef  # noqa: E402
from test_planner_nonlinear import SETTLE, SWAY_TOL_DEG  # noqa: E402
from planner_reference import G, QUANTITIES, integrate, scales as _scales, vertical  # noqa: E402

TOL = 1e-9


def windowed(ref, fraction: float, order: int):
    """Re-solves the reference's vertical programme on the lift window by the same polynomial
    boundary-value solve, with rest to z^(order-1) at both ends: order 4 (z^(8) = 0, the septic) for
    the paper programme, order 5 (z^(10) = 0, the nonic) for the smooth one (docs/MATH.md: where the
    window's end is not T, x'' != 0 there and the lift must end one derivative smoother)."""
    with mp.workdps(ref.dps):
        tb = ref.tc * mp.mpf(fraction)
        transfer = ref.z_start == 0
        ref.z_start = mp.mpf(0) if transfer else ref.tc - tb
        ref.z_end = tb if transfer else ref.tc
        n = 2 * order
        zm = mp.matrix([[_pd_paper(p, k, u) for p in range(n)] for u in (mp.mpf(0), tb) for k in range(order)])
        ref.zcoef = mp.lu_solve(zm, mp.matrix([0] * order + [ref.zk] + [0] * (order - 1)))

    def z(self, t, k, side="right"):
        with self._prec():
            return vertical(self, t, k, side)
    ref.z = types.MethodType(z, ref)
    return ref



def _cases(n=10, seed=20261218):
    rng = np.random.default_rng(seed)
    cases = [dict(programme=p, tc=16.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, fraction=0.75, direction=d, dt=0.25)
             for p in ("paper", "smooth") for d in ("transfer", "return")]
    while len(cases) < 4 + 2 * n:
        programme = ("paper", "smooth")[len(cases) % 2]
        tc = float(rng.uniform(8.0, 50.0))
        fraction = float(rng.uniform(0.25, 1.0))
        zk = float(rng.uniform(-20.0, 25.0))
        peak = (84 * math.sqrt(5) / 25) if programme == "paper" else (8505 / (343 * math.sqrt(7)))
        if peak * abs(zk) / (fraction * tc) ** 2 >= 0.95 * G:
            continue
        cases.append(dict(programme=programme, tc=tc, xk=float(rng.uniform(1.0, 50.0) * rng.choice([-1.0, 1.0])),
                          zk=zk, x0=float(rng.uniform(-30, 30)), z0=float(rng.uniform(-30, 30)), fraction=fraction,
                          direction=str(rng.choice(["transfer", "return"])), dt=min(1.0, tc / 40.0)))
    return cases


def _errors(crane_plan, case):
    zt = case["z0"] + max(0.0, case["zk"]) + 12.0
    csv = crane_plan.csv("bridge", programme=case["programme"], lift="overlap", **{"lift-fraction": case["fraction"]},
                         tc=case["tc"], xk=case["xk"], zk=case["zk"], x0=case["x0"], z0=case["z0"], zt=zt,
                         direction=case["direction"], dt=case["dt"], g=G, obstacles="none", limits="report")
    cls, order = (PaperRef, 4) if case["programme"] == "paper" else (SmoothRef, 5)
    ref = windowed(cls(case["tc"], case["xk"], case["zk"], case["x0"], case["z0"], case["direction"]),
                   case["fraction"], order)
    edges = (float(ref.z_start), float(ref.z_end))
    scales = _scales(ref, edges)
    t = csv["t"]
    n = len(t)
    err = dict.fromkeys(QUANTITIES, 0.0)
    for i in range(n):
        st = ref.state(t[i], side="left" if i == n - 1 else "right")
        for q in QUANTITIES:
            err[q] = max(err[q], float(abs(mp.mpf(csv[q][i]) - st[q]) / scales[q]))
    return err


@pytest.fixture(scope="module")
def sweep(crane_plan):
    cases = _cases()
    with ThreadPoolExecutor(max_workers=2) as pool:
        return cases, list(pool.map(lambda c: _errors(crane_plan, c), cases))


def test_overlap_matches_50_digit_reference(sweep):
    cases, errs = sweep
    assert {c["programme"] for c in cases} == {"paper", "smooth"}
    assert {c["direction"] for c in cases} == {"transfer", "return"}
    assert min(c["fraction"] for c in cases) < 0.4 and max(c["fraction"] for c in cases) > 0.9
    worst = {q: max(e[q] for e in errs) for q in QUANTITIES}
    print("\noverlap lift, max normalised error over the sweep:")
    for q in QUANTITIES:
        print(f"  {q:6s} {worst[q]:.3e}")
    bad = {q: v for q, v in worst.items() if not v <= TOL}
    assert not bad, bad


@pytest.mark.parametrize("programme", ["paper", "smooth"])
@pytest.mark.parametrize("direction", ["transfer", "return"])
def test_window_boundary_conditions_on_the_cli_rows(crane_plan, programme, direction):
    """At both ends of the window (ticks there): z at its end values, z', z'', z''' zero (and z''''
    for the smooth programme), to 1e-9 of zk / t_b^k."""
    tc, fraction, zk = 16.0, 0.75, 8.0
    tb = fraction * tc
    x0, z0, xk, zkk = (0.0, 0.0, 9.0, zk) if direction == "transfer" else (9.0, zk, -9.0, -zk)
    csv = crane_plan.csv("bridge", programme=programme, lift="overlap", **{"lift-fraction": fraction}, tc=tc,
                         direction=direction, x0=x0, z0=z0, xk=xk, zk=zkk, dt=0.25, obstacles="none", limits="report")
    a, b = (0.0, tb) if direction == "transfer" else (tc - tb, tc)
    t = csv["t"]
    cols = ["zd", "zdd", "zddd"] + (["zdddd"] if programme == "smooth" else [])
    for edge, z_expected in ((a, z0), (b, z0 + zkk)):
        i = int(np.argmin(np.abs(t - edge)))
        assert t[i] == edge
        rows = [i] + ([i - 1] if i > 0 else [])   # the tick on the edge and the one before
        assert abs(csv["z"][i] - z_expected) <= TOL * zk
        for k, c in enumerate(cols, start=1):
            assert abs(csv[c][i]) * tb ** k / zk <= TOL, (edge, c, csv[c][i])
        assert all(np.isfinite(csv["z"][r]) for r in rows)


RUNS = [(p, d) for p in ("paper", "smooth") for d in ("transfer", "return")]


@pytest.mark.parametrize("programme,direction", RUNS, ids=[f"{p} {d}" for p, d in RUNS])
def test_overlap_feedforward_leaves_no_residual_sway(crane_plan, programme, direction):
    """The paper's bridge with an overlapping lift (window 27/32 of tc, the joint a binary-exact
    tick), driven open loop: at rest after tc."""
    tc, fraction, dt = 11.0, 0.84375, 1.0 / 1024.0
    tb = fraction * tc
    x0, z0, xk, zk = (0.0, 0.0, 9.0, 8.0) if direction == "transfer" else (9.0, 8.0, -9.0, -8.0)
    csv = crane_plan.csv("bridge", programme=programme, lift="overlap", **{"lift-fraction": fraction}, tc=tc,
                         direction=direction, x0=x0, z0=z0, xk=xk, zk=zk, dt=dt, obstacles="none", limits="report")
    joint = tb if direction == "transfer" else tc - tb
    pieces = integrate(csv, 15000.0, 12500.0, [joint], tc)
    ts = np.linspace(tc, tc + SETTLE, 4001)
    y = pieces[-1].sol(ts)
    sway_deg = math.degrees(float(np.max(np.abs(y[2]))))
    x_payload = y[0] - csv["l"][-1] * np.sin(y[2])
    pos_err = float(np.max(np.abs(x_payload - (x0 + xk))))
    print(f"\n{programme} {direction} overlap: residual sway {sway_deg:.2e} deg, position error {pos_err:.2e} m")
    assert sway_deg < SWAY_TOL_DEG
    assert pos_err < 1e-7
    assert float(np.max(np.abs(y[1]))) < 1e-8
