"""The shape options (crane-plan --time-unit, --lift cruise) against independent 50-digit references.

Time unit. The smooth programme with the cost
    J = int 1/2 (x''^2 + theta^2 x'''^2 + theta^4 x''''^2 + theta^6 x'''''^2) dt
has the Euler-Lagrange equation x^(4) - theta^2 x^(6) + theta^4 x^(8) - theta^6 x^(10) = 0. The
reference finds the roots of its characteristic polynomial from THESE coefficients (mpmath's
polynomial solver, not the unit roots divided by theta, which is what the library relies on) and
solves the 10x10 raw-exponential boundary-value problem of test_planner_smooth.py with them.

Cruise lift. Each speed blend is its own boundary-value solve: z of degree 2m with z(a) given,
z'(a), z'(b) the blend's end speeds and z'' .. z^(m) zero at both ends (m = 3 for the paper
programme, 4 for the smooth one), the cruise arc in between, and the reference checks that its lift
ends at zk. Error measure and bound as in the other reference tests: each quantity over its own
scale, 1e-9. Then the ideal non-linear trolley-pendulum driven open loop by a shaped plan must end at
rest (residual sway < 1e-6 deg).
"""
from __future__ import annotations

import math
import types

import mpmath as mp
import numpy as np
import pytest

from test_planner_smooth import Reference as SmoothRef, _row  # noqa: E402
from test_planner_mpmath import Reference as PaperRef, _poly_derivative as _pd  # noqa: E402
from test_planner_nonlinear import SETTLE, SWAY_TOL_DEG  # noqa: E402
from planner_reference import G, QUANTITIES, integrate, scales as _scales  # noqa: E402

TOL = 1e-9


def _weighted_roots(theta):
    """The six non-zero roots of -1 + theta^2 s^2 - theta^4 s^4 + theta^6 s^6, sorted as in
    test_planner_smooth._roots."""
    th = mp.mpf(theta)
    roots = mp.polyroots([-1, 0, th ** 2, 0, -th ** 4, 0, th ** 6], maxsteps=400, extraprec=200, asc=True)
    return sorted(roots, key=lambda r: (round(float(mp.re(r)), 6), round(float(mp.im(r)), 6)))


def with_time_unit(ref, theta):
    with mp.workdps(ref.dps):
        ref.roots = _weighted_roots(theta)
        m = mp.matrix([_row(mp.mpf(0), k, ref.roots) for k in range(5)] + [_row(ref.tc, k, ref.roots) for k in range(5)])
        ref.coef = mp.lu_solve(m, mp.matrix([0] * 5 + [ref.xk] + [0] * 4))
    return ref


def with_cruise(ref, fraction, blend, order):
    """The reference's own cruise lift on [0, t_b] (transfer) or its time reversal on [tc - t_b, tc]:
    blend polynomials from boundary-value solves, order = m + 1 derivatives pinned (z .. z^(m))."""
    with mp.workdps(ref.dps):
        tb = ref.tc * mp.mpf(fraction)
        ta = tb * mp.mpf(blend)
        vc = ref.zk / (tb - ta)
        m = order
        deg = 2 * m + 1                      # coefficients of a degree-2m polynomial

        def solve(z_a, v_a, v_b, h):
            rows, rhs = [], []
            rows.append([_pd(p, 0, mp.mpf(0)) for p in range(deg)]); rhs.append(z_a)
            for u, v in ((mp.mpf(0), v_a), (h, v_b)):
                rows.append([_pd(p, 1, u) for p in range(deg)]); rhs.append(v)
                for k in range(2, m + 1):
                    rows.append([_pd(p, k, u) for p in range(deg)]); rhs.append(mp.mpf(0))
            return mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))

        up = solve(mp.mpf(0), mp.mpf(0), vc, ta)
        z_ta = mp.fsum(up[p] * _pd(p, 0, ta) for p in range(deg))
        cruise_end = z_ta + vc * (tb - 2 * ta)
        down = solve(cruise_end, vc, mp.mpf(0), ta)
        z_end = mp.fsum(down[p] * _pd(p, 0, ta) for p in range(deg))
        assert abs(z_end - ref.zk) <= mp.mpf(10) ** -40 * max(1, abs(ref.zk)), "the cruise lift misses zk"
        transfer = ref.z_start == 0
        ref.lift = (up, down, ta, tb, vc, z_ta)
        ref.z_start = mp.mpf(0) if transfer else ref.tc - tb
        ref.z_end = tb if transfer else ref.tc
        ref.transfer = transfer

    def forward(self, s, k, left):
        # left: the limit from below (the return's right-hand limit is the forward's left-hand one)
        up, down, ta, tb, vc, z_ta = self.lift
        if (s <= ta) if left else (s < ta):
            return mp.fsum(up[p] * _pd(p, k, s) for p in range(deg))
        if (s <= tb - ta) if left else (s < tb - ta):
            return [z_ta + vc * (s - ta), vc][k] if k < 2 else mp.mpf(0)
        return mp.fsum(down[p] * _pd(p, k, s - (tb - ta)) for p in range(deg))

    def z(self, t, k, side="right"):
        with self._prec():
            t = mp.mpf(t)
            inside = (self.z_start <= t < self.z_end) if side == "right" else (self.z_start < t <= self.z_end)
            if inside and self.transfer:
                v = forward(self, t, k, side == "left")
            elif inside:
                # the return lowers by the time reversal of the lift of -zk: r(t) = zk + f(tc - t)
                v = -((-1) ** k) * forward(self, self.tc - t, k, side == "right")
                v = v + self.zk if k == 0 else v
            elif k == 0:
                v = self.zk if t >= self.z_end else mp.mpf(0)
            else:
                v = mp.mpf(0)
            return v + self.z0 if k == 0 else v
    ref.z = types.MethodType(z, ref)
    return ref


CASES = [
    # programme, tc, xk, zk, fraction, blend, theta, direction
    ("smooth", 9.5, 9.0, 8.0, 0.675, 0.33125, 0.8, "transfer"),
    ("smooth", 9.5, 9.0, 8.0, 0.675, 0.33125, 0.8, "return"),
    ("smooth", 13.2, 20.0, 8.0, 0.5, 0.359375, 0.8, "transfer"),
    ("smooth", 30.0, -25.0, 12.0, 0.9, 0.1, 2.5, "transfer"),
    ("smooth", 12.0, 7.0, -6.0, 0.4, 0.5, 0.35, "return"),
    ("smooth", 20.0, 9.0, 8.0, 0.5, 0.02, 0.0, "transfer"),
    ("paper", 11.0, 9.0, 8.0, 0.7, 0.25, 0.0, "transfer"),
    ("paper", 16.0, -12.0, 5.0, 0.93, 0.45, 0.0, "return"),  # joints off the ticks (a tick on one is a tie of roundings)
]


def _errors(crane_plan, case):
    programme, tc, xk, zk, fraction, blend, theta, direction = case
    x0, z0 = (0.0, 0.0) if direction == "transfer" else (-xk, -zk)
    opts = dict(programme=programme, lift="cruise", tc=tc, xk=xk, zk=zk, x0=x0, z0=z0, direction=direction,
                dt=tc / 40.0, g=G, obstacles="none", limits="report", zt=z0 + max(0.0, zk) + 12.0,
                **{"lift-fraction": fraction, "cruise-blend": blend})
    if theta:
        opts["time-unit"] = theta
    csv = crane_plan.csv("bridge", **opts)
    cls, order = (PaperRef, 3) if programme == "paper" else (SmoothRef, 4)
    ref = cls(tc, xk, zk, x0, z0, direction)
    if theta:
        ref = with_time_unit(ref, theta)
    ref = with_cruise(ref, fraction, blend, order)
    tb, ta = tc * fraction, tc * fraction * blend
    joints = [ta, tb - ta, tb] if direction == "transfer" else [tc - tb, tc - tb + ta, tc - ta]
    scales = _scales(ref, joints)
    t = csv["t"]
    err = dict.fromkeys(QUANTITIES, 0.0)
    for i in range(len(t)):
        st = ref.state(t[i], side="left" if i == len(t) - 1 else "right")
        for q in QUANTITIES:
            err[q] = max(err[q], float(abs(mp.mpf(csv[q][i]) - st[q]) / scales[q]))
    return err


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-{c[7]}-tc{c[1]}-theta{c[6]}" for c in CASES])
def test_shape_matches_50_digit_reference(crane_plan, case):
    err = _errors(crane_plan, case)
    print("\n" + " ".join(f"{q}={v:.1e}" for q, v in err.items()))
    bad = {q: v for q, v in err.items() if not v <= TOL}
    assert not bad, bad


@pytest.mark.parametrize("programme,column", [("smooth", "Fd"), ("paper", "psid")])
def test_cruise_setpoints_continuous_at_its_joints(crane_plan, programme, column):
    """Smooth programme: F_d continuous across t_a, t_b - t_a and t_b (the blends end with z'', z''',
    z'''' zero). Paper programme: psi' continuous there (z''' zero), as its own window lift needs; its
    F_d steps at 0 and tc anyway. Measured as the step across the joint's tick against the typical
    step of the grid (a setpoint step would be orders of magnitude above it)."""
    tc, fraction, blend = 12.0, 0.75, 0.25     # joints 2.25, 6.75, 9 s: multiples of dt
    opts = dict(programme=programme, lift="cruise", tc=tc, dt=1.0 / 256.0, obstacles="none", limits="report",
                **{"lift-fraction": fraction, "cruise-blend": blend})
    csv = crane_plan.csv("bridge", **opts)
    t, fd = csv["t"], csv[column]
    peak = float(np.max(np.abs(fd)))
    # continuity: the jump across a joint is of the order of the neighbouring steps, not a step
    steps = np.abs(np.diff(fd))
    typical = float(np.median(steps))
    for joint in (2.25, 6.75, 9.0):
        i = int(np.searchsorted(t, joint))
        assert t[i] == joint
        assert steps[i - 1] <= 20 * typical + 1e-9 * peak, (joint, steps[i - 1], typical)


RUNS = [("smooth", "transfer", 0.8), ("smooth", "return", 0.8), ("paper", "transfer", 0.0)]


@pytest.mark.parametrize("programme,direction,theta", RUNS, ids=[f"{p} {d} theta {th}" for p, d, th in RUNS])
def test_shaped_feedforward_leaves_no_residual_sway(crane_plan, programme, direction, theta):
    """The paper's bridge with the cruise lift (and the 0.8 s time unit), open loop on the ideal
    non-linear trolley-pendulum: at rest after tc. The lift's joints are binary-exact ticks; the
    integration restarts at each, where the hoist's higher derivatives have corners (the paper
    programme's F_d steps there: its blends end with z''' = 0 only)."""
    tc, fraction, blend, dt = 10.0, 0.6875, 0.25, 1.0 / 1024.0
    tb = fraction * tc
    x0, z0, xk, zk = (0.0, 0.0, 9.0, 8.0) if direction == "transfer" else (9.0, 8.0, -9.0, -8.0)
    opts = dict(programme=programme, lift="cruise", tc=tc, direction=direction, x0=x0, z0=z0, xk=xk, zk=zk, dt=dt,
                obstacles="none", limits="report", **{"lift-fraction": fraction, "cruise-blend": blend})
    if theta:
        opts["time-unit"] = theta
    csv = crane_plan.csv("bridge", **opts)
    ta = blend * tb
    joints = [ta, tb - ta, tb] if direction == "transfer" else [tc - tb, tc - tb + ta, tc - ta]
    pieces = integrate(csv, 15000.0, 12500.0, joints, tc)
    ts = np.linspace(tc, tc + SETTLE, 4001)
    y = pieces[-1].sol(ts)
    sway_deg = math.degrees(float(np.max(np.abs(y[2]))))
    x_payload = y[0] - csv["l"][-1] * np.sin(y[2])
    pos_err = float(np.max(np.abs(x_payload - (x0 + xk))))
    print(f"\n{programme} {direction} cruise theta {theta}: residual sway {sway_deg:.2e} deg, position error {pos_err:.2e} m")
    assert sway_deg < SWAY_TOL_DEG
    assert pos_err < 1e-6


def test_default_options_are_todays_plan(crane_plan):
    """--time-unit 1 with the overlap lift is the unit-weight plan bit for bit (CSV rows equal)."""
    base = dict(programme="smooth", lift="overlap", tc=12.0, dt=0.05, obstacles="none", limits="report", **{"lift-fraction": 0.8})
    a = crane_plan.csv("bridge", **base)
    b = crane_plan.csv("bridge", **base, **{"time-unit": 1.0})
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_shaped_search_is_feasible_and_not_longer(crane_plan, machine):
    """--tc auto with the cruise lift and the time unit chosen: every limit kept, obstacles cleared,
    and never longer than the overlap search (its own lift is tried first at each tc)."""
    old = crane_plan.json(machine, tc="auto", programme="smooth", lift="overlap")
    new = crane_plan.json(machine, tc="auto", programme="smooth", lift="cruise", **{"time-unit": "auto"})
    assert new["tc"] <= old["tc"] + 1e-9
    assert new["utilisation"] <= 1.0
    assert new["clearance"]["value"] >= 0.0
    assert new["time_unit"] in (0.8, 1.0)
