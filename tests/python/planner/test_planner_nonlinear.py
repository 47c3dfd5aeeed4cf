"""The bridge feedforward drives an independent NON-linear trolley-pendulum model.

Phase I plans the payload path with the linear model (eq. 2) and phase II inverts eq. (1b) for the
trolley force F_d. If both are right, the planned F_d fed open-loop into the full non-linear
dynamics of trolley + payload on a hoisted rope must reproduce the planned motion and leave no sway.

Model (written here from the Lagrangian, independent of lib/ and of sim_plant/). Generalised
coordinates: trolley position xi (mass m1, drive force F_d) and rope angle psi (psi > 0 when the
trolley leads the payload). The rope length l(t) is a driven (rheonomic) coordinate: the hoist
imposes l, l', l'' from the CSV programme, and the hoist force is the constraint force that does so,
so l gets no equation of its own. The payload (point mass m) is at

    x = xi - l sin(psi),   z = zt - l cos(psi)

    T = 1/2 (m1 + m) xi'^2 + 1/2 m (l'^2 + l^2 psi'^2) - m xi' (l' sin(psi) + l psi' cos(psi))
    V = m g (zt - l cos(psi))

Lagrange's equations, d/dt dT/dq' - dT/dq + dV/dq = Q (Q_xi = F_d, Q_psi = 0):

    (m1 + m) xi'' - m l cos(psi) psi'' = F_d + m (l'' sin(psi) + 2 l' psi' cos(psi) - l psi'^2 sin(psi))
    -cos(psi) xi'' + l psi''           = -2 l' psi' - g sin(psi)

(the second is the pendulum on an accelerating, hoisting suspension). Two checks of the model
itself come first: with F_d = 0 the horizontal momentum (m1 + m) xi' - m (l' sin psi + l psi' cos psi)
is conserved for any hoist programme, and with F_d = 0 and l constant the energy is.

Joints. F_d steps at t = 0 (x'''' and z''' start from non-zero values) and at tc; it also steps at
tau = tc/2, where z''' jumps and psi'' with it. The CSV's rows are right-hand limits on [0, tc) and
the left-hand limit at tc, so each smooth piece [0, tau) and [tau, tc] gets its own interpolant and
the integration restarts at every joint: [0, tau], [tau, tc], then [tc, tc + 12 s] with F_d = 0 and
the rope length held. The transfer times are multiples of 1/512 s and dt = 1/1024 s, so tau and tc
are exact ticks.

The smooth programme (--programme smooth) runs through the same pipeline: its F_d is continuous at
0, tau and tc (only its derivative has corners there, so the split at tau is kept), and its plan
found with a setpoint-rate limit keeps that limit on every tick, from the rest value before the
first tick to the rest value after the last.
"""
from __future__ import annotations

import bisect
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PPoly, make_interp_spline

G = 9.81
DT = 1.0 / 1024.0            # ~1 ms, binary exact, so every tick time is exact
SETTLE = 12.0                # [s] after tc: more than two periods of the free pendulum-trolley
SWAY_TOL_DEG = 1e-6          # the task's bound on the residual sway
RTOL = ATOL = 1e-12


class Piecewise:
    """Quintic interpolating splines of several CSV columns on one smooth piece, evaluated with a
    bisect + Horner loop (scipy's per-call overhead would dominate the ~10^5 right-hand sides)."""

    def __init__(self, t, columns, extrapolate_to=None):
        pps = [PPoly.from_spline(make_interp_spline(t, col, k=5)) for col in columns]
        self.x = list(pps[0].x)            # the same breakpoints for every column
        self.c = np.stack([pp.c for pp in pps], axis=-1)  # (6, intervals, n_columns)
        self.lo, self.hi = t[0], (t[-1] if extrapolate_to is None else extrapolate_to)

    def __call__(self, t):
        i = min(max(bisect.bisect_right(self.x, t) - 1, 0), self.c.shape[1] - 1)
        h = t - self.x[i]
        c = self.c[:, i, :]
        return ((((c[0] * h + c[1]) * h + c[2]) * h + c[3]) * h + c[4]) * h + c[5]


def rhs_factory(m1, m, g, inputs):
    """inputs(t) -> (F_d, l, l', l''). State y = (xi, xi', psi, psi')."""

    def rhs(t, y):
        _, v, psi, w = y
        fd, l0, l1, l2 = inputs(t)
        s, c = math.sin(psi), math.cos(psi)
        # [[m1 + m, -m l c], [-c, l]] [xi'', psi''] = [b1, b2]
        b1 = fd + m * (l2 * s + 2.0 * l1 * w * c - l0 * w * w * s)
        b2 = -2.0 * l1 * w - g * s
        det = (m1 + m) * l0 - m * l0 * c * c
        acc = (l0 * b1 + m * l0 * c * b2) / det
        ang = ((m1 + m) * b2 + c * b1) / det
        return [v, acc, w, ang]

    return rhs


def integrate(case, csv):
    """Open-loop response of the non-linear model to the CSV's F_d and hoist programme."""
    t = csv["t"]
    tc, tau = case["tc"], case["tc"] / 2
    k_tau = int(np.searchsorted(t, tau))
    assert t[k_tau] == tau and t[-1] == tc
    cols = ["Fd", "l", "ld", "ldd"]
    first = Piecewise(t[:k_tau], [csv[c][:k_tau] for c in cols], extrapolate_to=tau)  # [0, tau)
    second = Piecewise(t[k_tau:], [csv[c][k_tau:] for c in cols])                     # [tau, tc]
    l_end = csv["l"][-1]
    rest = lambda _t: (0.0, l_end, 0.0, 0.0)  # noqa: E731  (drive off, hoist stopped)
    y = [csv["xi"][0], 0.0, 0.0, 0.0]
    pieces = []
    for (a, b, f) in ((0.0, tau, first), (tau, tc, second), (tc, tc + SETTLE, rest)):
        sol = solve_ivp(rhs_factory(case["m1"], case["m"], G, f), (a, b), y, method="DOP853",
                        rtol=RTOL, atol=ATOL, dense_output=True)
        assert sol.success, sol.message
        pieces.append(sol)
        y = sol.y[:, -1]
    return pieces


CASES = [
    dict(name="paper transfer", tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, zt=17.0, m1=15000.0, m=12500.0,
         direction="transfer"),
    dict(name="paper return", tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, zt=17.0, m1=15000.0, m=12500.0,
         direction="return"),
]


def _random_cases(n=5, seed=4242):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        tc = round(float(rng.uniform(8.0, 40.0)) * 512) / 512
        zk = float(rng.uniform(-15.0, 20.0))
        if 10.0 / math.sqrt(3.0) * abs(zk) / (tc / 2) ** 2 >= 0.9 * G:
            continue
        z0 = float(rng.uniform(-10, 10))
        out.append(dict(name=f"random {len(out)}", tc=tc, xk=float(rng.uniform(2, 40) * rng.choice([-1, 1])), zk=zk,
                        x0=float(rng.uniform(-20, 20)), z0=z0, zt=z0 + max(zk, 0.0) + float(rng.uniform(3, 20)),
                        m1=float(rng.uniform(5e3, 3e4)), m=float(rng.uniform(3e3, 3e4)),
                        direction=["transfer", "return"][len(out) % 2]))
    return out


CASES += _random_cases()


def _plan(crane_plan, case, programme="paper"):
    return crane_plan.csv("bridge", tc=case["tc"], xk=case["xk"], zk=case["zk"], x0=case["x0"], z0=case["z0"],
                          zt=case["zt"], m1=case["m1"], m=case["m"], g=G, direction=case["direction"], dt=DT,
                          programme=programme,
                          limits="report")  # random transfers beyond the default drive limits: dynamics only


SEPTIC_PEAK = 84 * math.sqrt(5) / 25   # the smooth lift's max |z''| tau^2 / |zk| (docs/MATH.md)
RUNS = [("paper", c) for c in CASES] + [("smooth", c) for c in CASES
                                         if SEPTIC_PEAK * abs(c["zk"]) / (c["tc"] / 2) ** 2 < 0.9 * G]


@pytest.mark.parametrize("programme,case", RUNS, ids=[f"{p} {c['name']}" for p, c in RUNS])
def test_feedforward_leaves_no_residual_sway(crane_plan, programme, case):
    csv = _plan(crane_plan, case, programme)
    pieces = integrate(case, csv)
    tc = case["tc"]

    # during the transfer the model follows the plan (rope angle and payload position)
    t = csv["t"]
    err_psi, err_x = 0.0, 0.0
    for sol, lo, hi in ((pieces[0], 0.0, tc / 2), (pieces[1], tc / 2, tc)):
        sel = (t >= lo) & (t <= hi)
        y = sol.sol(t[sel])
        x_model = y[0] - csv["l"][sel] * np.sin(y[2])
        err_psi = max(err_psi, float(np.max(np.abs(y[2] - csv["psi"][sel]))))
        err_x = max(err_x, float(np.max(np.abs(x_model - csv["x"][sel]))))

    # after tc: drive off, rope held; the sway that remains is the residual sway
    after = pieces[2]
    ts = np.linspace(tc, tc + SETTLE, 4001)
    y = after.sol(ts)
    l_end = csv["l"][-1]
    sway_deg = math.degrees(float(np.max(np.abs(y[2]))))
    x_payload = y[0] - l_end * np.sin(y[2])
    x_end = case["x0"] + case["xk"]
    pos_err = float(np.max(np.abs(x_payload - x_end)))
    drift = float(np.max(np.abs(y[1])))
    print(f"\n{programme} {case['name']}: residual sway {sway_deg:.2e} deg, |x - (x0 + xk)| {pos_err:.2e} m, "
          f"trolley drift {drift:.2e} m/s, tracking psi {err_psi:.2e} rad, x {err_x:.2e} m")

    assert sway_deg < SWAY_TOL_DEG
    # Position bound: the integrator's local error per step is <= rtol*|y| + atol ~ 1e-11 m here, and
    # a few thousand steps accumulate to ~1e-8 m at worst; interpolating F_d with a quintic spline at
    # h ~ 1 ms adds O(h^6 |F_d^(6)| / (m1 + m)) ~ 1e-18 m/s^2. 1e-7 m (0.1 micrometre) is that
    # budget with margin and some 10^6 times tighter than any real positioning requirement.
    assert pos_err < 1e-7
    assert drift < 1e-8           # the trolley stops (no momentum left over)
    assert err_psi < 1e-9         # the non-linear rope angle follows the planned psi
    assert err_x < 1e-7


# --- the model itself ---------------------------------------------------------------------------
def test_model_conserves_horizontal_momentum_with_hoisting():
    m1, m = 15000.0, 12500.0

    def hoist(t):  # an arbitrary smooth hoist programme, F_d = 0
        return 0.0, 9.0 + 2.0 * math.sin(0.7 * t), 1.4 * math.cos(0.7 * t), -0.98 * math.sin(0.7 * t)

    sol = solve_ivp(rhs_factory(m1, m, G, hoist), (0.0, 20.0), [0.0, 0.3, 0.2, -0.1], method="DOP853",
                    rtol=RTOL, atol=ATOL, dense_output=True)
    ts = np.linspace(0, 20, 200)
    xi, v, psi, w = sol.sol(ts)
    _, l0, l1, _ = np.array([hoist(t) for t in ts]).T
    p = (m1 + m) * v - m * (l1 * np.sin(psi) + l0 * w * np.cos(psi))
    assert np.ptp(p) < 1e-8 * np.max(np.abs(p))
    assert np.ptp(psi) > 0.1  # it did swing


def test_model_conserves_energy_at_fixed_rope():
    m1, m, l = 15000.0, 12500.0, 9.0
    sol = solve_ivp(rhs_factory(m1, m, G, lambda t: (0.0, l, 0.0, 0.0)), (0.0, 20.0), [0.0, 0.0, 0.5, 0.0],
                    method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    xi, v, psi, w = sol.sol(np.linspace(0, 20, 200))
    energy = (0.5 * (m1 + m) * v**2 + 0.5 * m * l**2 * w**2 - m * v * l * w * np.cos(psi) - m * G * l * np.cos(psi))
    assert np.ptp(energy) < 1e-9 * m * G * l
    assert np.ptp(psi) > 0.5  # it did swing, at large amplitude (non-linear regime)


def test_model_small_angle_frequency():
    """Linearised, the free trolley-pendulum swings at omega^2 = g (m1 + m) / (m1 l)."""
    m1, m, l = 15000.0, 12500.0, 9.0
    sol = solve_ivp(rhs_factory(m1, m, G, lambda t: (0.0, l, 0.0, 0.0)), (0.0, 20.0), [0.0, 0.0, 1e-4, 0.0],
                    method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    ts = np.linspace(0, 20, 200001)
    s = np.sign(sol.sol(ts)[2])
    crossings = ts[1:][s[1:] != s[:-1]]
    period = 2 * np.mean(np.diff(crossings))
    omega = math.sqrt(G * (m1 + m) / (m1 * l))
    assert period == pytest.approx(2 * math.pi / omega, rel=1e-4)


def test_the_check_has_teeth(crane_plan):
    """The same pipeline with one interpolant across tau (i.e. ignoring the F_d step there, 32 N of
    5.1 kN in the paper's example) leaves several times the allowed sway; a 1 % error in F_d leaves
    more than allowed too."""
    case = CASES[0]
    csv = _plan(crane_plan, case)
    smooth = Piecewise(csv["t"], [csv[c] for c in ("Fd", "l", "ld", "ldd")])
    sol = solve_ivp(rhs_factory(case["m1"], case["m"], G, smooth), (0.0, case["tc"]), [0.0, 0.0, 0.0, 0.0],
                    method="DOP853", rtol=RTOL, atol=ATOL)
    psi, w = sol.y[2, -1], sol.y[3, -1]
    omega = math.sqrt(G * (case["m1"] + case["m"]) / (case["m1"] * csv["l"][-1]))
    assert math.degrees(math.hypot(psi, w / omega)) > 3 * SWAY_TOL_DEG

    scaled = dict(csv, Fd=csv["Fd"] * 1.01)
    after = integrate(case, scaled)[2]
    sway = np.max(np.abs(after.sol(np.linspace(case["tc"], case["tc"] + SETTLE, 2001))[2]))
    # a proportional F_d error mostly rescales the (rest-to-rest) trolley motion, so the sway it
    # leaves is small: 1 % still exceeds the bound, which is why the tracking bound on psi (1e-9 rad
    # during the transfer) is the sharper of the two checks
    assert math.degrees(sway) > SWAY_TOL_DEG


# --- the smooth programme's setpoint rate -------------------------------------------------------
def _tick_rates(fd, dt, rest_before, rest_after):
    """|dF_d| / dt between consecutive ticks, from the rest value before 0 to the rest value after tc."""
    seq = np.concatenate([[rest_before], fd, [rest_after]])
    return np.abs(np.diff(seq)) / dt


def test_smooth_plan_keeps_the_rate_bound_on_every_tick(crane_plan):
    """crane-plan --programme smooth --tc auto --max-force-rate R: every tick of the plan (10 ms,
    the runtime's scan, and 1 ms) changes F_d by at most R dt, the first from F_d = 0 at rest and
    the last to F_d = 0 at rest (the bridge's static force). The paper programme's first tick alone
    breaks that bound by orders of magnitude."""
    free = crane_plan.json("bridge", programme="smooth")
    rate = free["setpoint_rates"]["drive_force_rate"]["value"]
    limit = 0.5 * rate
    plan = crane_plan.json("bridge", programme="smooth", tc="auto", **{"max-force-rate": limit})
    assert plan["binding_limit"] == "drive_force_rate"
    assert plan["tc"] > free["tc"] * 0.5  # a real search result, not a degenerate one
    tc = plan["tc"]
    for dt in (tc / 2000, 0.01, 1.0 / 1024):
        csv = crane_plan.csv("bridge", programme="smooth", tc=tc, dt=dt, **{"max-force-rate": limit})
        t = csv["t"]
        fd = csv["Fd"]
        # the step into the first tick and out of the last take one scan; the last row (tc) may be
        # closer than dt to the one before it
        steps = np.concatenate([[dt], np.diff(t), [dt]])
        rates = _tick_rates(fd, 1.0, 0.0, 0.0) / steps
        assert np.max(rates) <= limit * (1 + 1e-4), (dt, float(np.max(rates)), limit)
        assert abs(fd[0]) <= limit * dt and abs(fd[-1]) <= limit * dt  # continuous at the ends
    paper = crane_plan.csv("bridge", tc=tc, dt=0.01)
    assert abs(paper["Fd"][0]) / 0.01 > 20 * limit
