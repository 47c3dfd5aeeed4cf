"""The harbour crane with a counterweight on the jib's tail (docs/MATH.md "Counterweight").

Three independent statements of the physics meet here:
* the reference: a Lagrangian written only from the geometry and the mass distribution, evaluated
  with mpmath at 40 digits. The jib is a continuous body with a linear mass per metre whose mass is
  m1 and whose centre of gravity is lc1 (its kinetic and potential energy are integrals over the
  jib, mp.quad), or, for jib_inertia = given, the configured J_A about A with m1 at lc1; the
  counterweight is a point mass at A + l_cw (cos phi, -sin phi); lever and payload as in
  test_plant_equations.py. No closed form of eq. 1a, of m1 l1 (lc1 - l1/6) or of m_cw l_cw^2 is used;
* the plant's closed form (sim_plant/models.py HarbourModel);
* lib's inverse dynamics (crane_harbour_eval through crane-plan's M_A, M_B columns).
The last test drives the plant open loop with lib's feedforward and checks that it ends at rest.
"""
from __future__ import annotations

import bisect
import dataclasses
import math
import os
import random
import subprocess
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PPoly, make_interp_spline

import craneconfig
from sim_plant.models import HarbourModel
from sim_plant.params import load_crane

ROOT = Path(__file__).resolve().parents[3]
mp.mp.dps = 40
M_EMPTY = 5000.0      # runtime.ini's empty grab: the balance uses the mean of full and empty
L_CW = 8.0            # the balanced example's tail arm [m]


def balanced(cr, jib_inertia="taper"):
    """cr with a counterweight that balances the jib, the lever and the mean payload (the sizing of
    config/crane-balanced.ini, restated from its definition)."""
    moment = cr.m1 * cr.lc1 + cr.m2 * cr.l1 + 0.5 * (cr.m + M_EMPTY) * cr.l1
    return dataclasses.replace(cr, m_cw=moment / L_CW, l_cw=L_CW, jib_inertia=jib_inertia)


# ----------------------------------------------------------------------------------- reference
def jib_density(cr):
    """rho(s) = a + b s on [0, l1] with int rho = m1 and int rho s = m1 lc1 (2x2 solve)."""
    l1 = mp.mpf(cr.l1)
    A = mp.matrix([[l1, l1 ** 2 / 2], [l1 ** 2 / 2, l1 ** 3 / 3]])
    a, b = mp.lu_solve(A, mp.matrix([cr.m1, cr.m1 * mp.mpf(cr.lc1)]))
    assert a >= 0 and a + b * l1 >= 0, "a linear mass per metre must stay non-negative"
    return lambda s: a + b * s


def reference_lagrangian(cr, m):
    l1, l2, g = mp.mpf(cr.l1), mp.mpf(cr.l2), mp.mpf(cr.g)
    if cr.jib_inertia == "taper":
        rho = jib_density(cr)
        jib_I = mp.quad(lambda s: rho(s) * s * s, [0, l1])      # int rho s^2 ds
        jib_S = mp.quad(lambda s: rho(s) * s, [0, l1])          # int rho s ds
    else:
        jib_I, jib_S = mp.mpf(cr.J_A), mp.mpf(cr.m1) * mp.mpf(cr.lc1)

    def points(q, l):
        phi, th, psi = q
        B = (-l1 * mp.cos(phi), l1 * mp.sin(phi))
        CW = (cr.l_cw * mp.cos(phi), -cr.l_cw * mp.sin(phi))
        G2 = (B[0] - cr.lc2 * mp.sin(th), B[1] - cr.lc2 * mp.cos(th))
        C = (B[0] - l2 * mp.sin(th), B[1] - l2 * mp.cos(th))
        P = (C[0] - l * mp.sin(psi), C[1] - l * mp.cos(psi))
        return [(mp.mpf(cr.m_cw), CW), (mp.mpf(cr.m2), G2), (mp.mpf(m), P)]

    def L(q, qd, l, ld):
        def at(eps):
            return points([q[i] + eps * qd[i] for i in range(3)], l + eps * ld)
        pts = at(0)
        T = jib_I * qd[0] ** 2 / 2 + mp.mpf(cr.J_c2) * qd[1] ** 2 / 2
        for i, (mass, _) in enumerate(pts):
            vx = mp.diff(lambda e: at(e)[i][1][0], 0)
            vz = mp.diff(lambda e: at(e)[i][1][1], 0)
            T += mass * (vx ** 2 + vz ** 2) / 2
        V = g * jib_S * mp.sin(q[0]) + sum(mass * g * p[1] for mass, p in pts)
        return T - V
    return L


def reference_M_f(cr, m, q, qd, l, ld, ldd, Q):
    """M = d2L/dqd2, f = Q - (d2L/dqd dq) qd - (d2L/dqd dl) l' - (d2L/dqd dl') l'' + dL/dq."""
    L = reference_lagrangian(cr, m)
    args = [mp.mpf(v) for v in list(q) + list(qd) + [l, ld]]

    def d(orders):
        return mp.diff(lambda *a: L(a[:3], a[3:6], a[6], a[7]), args, orders)
    M = np.zeros((3, 3))
    f = np.zeros(3)
    for i in range(3):
        acc = mp.mpf(Q[i])
        for j in range(3):
            o = [0] * 8; o[3 + i] += 1; o[3 + j] += 1
            M[i, j] = float(d(o))
            o = [0] * 8; o[3 + i] += 1; o[j] += 1
            acc -= d(o) * qd[j]
        o = [0] * 8; o[3 + i] += 1; o[6] += 1
        acc -= d(o) * ld
        o = [0] * 8; o[3 + i] += 1; o[7] += 1
        acc -= d(o) * ldd
        o = [0] * 8; o[i] += 1
        acc += d(o)
        f[i] = float(acc)
    return M, f


def random_states(k, seed):
    rnd = random.Random(seed)
    for _ in range(k):
        q = [rnd.uniform(0.2, 1.2), rnd.uniform(-0.5, 1.4), rnd.uniform(-0.6, 0.6)]
        qd = [rnd.uniform(-0.2, 0.2), rnd.uniform(-0.3, 0.3), rnd.uniform(-0.5, 0.5)]
        Q = [rnd.uniform(-1e7, 1e7), rnd.uniform(-3e6, 3e6), 0.0]
        yield q, qd, rnd.uniform(5, 30), rnd.uniform(-2, 2), rnd.uniform(-1, 1), Q


@pytest.fixture(scope="module")
def shipped():
    return load_crane("harbour")


class _CranePlan:
    """crane-plan of the build under test ($CRANE_BUILD, default <repo>/build), CSV as columns."""

    def __init__(self, exe):
        self.exe = exe

    def csv(self, machine, **opts):
        args = [str(self.exe), machine]
        for key, val in opts.items():
            args += [f"--{key}", val if isinstance(val, str) else repr(float(val))]
        proc = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
        assert proc.returncode == 0, f"{args} failed ({proc.returncode}): {proc.stderr}"
        lines = proc.stdout.strip().split("\n")
        data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
        return {name: data[:, i] for i, name in enumerate(lines[0].split(","))}


@pytest.fixture(scope="module")
def crane_plan():
    build = Path(os.environ.get("CRANE_BUILD", ROOT / "build"))
    exe = (build if build.is_absolute() else ROOT / build) / "bin" / "crane-plan"
    if not exe.is_file():
        pytest.fail(f"{exe} not found: build first (make build) or point CRANE_BUILD at the build directory")
    return _CranePlan(exe)


# ------------------------------------------------------------------------------ plant vs reference
@pytest.mark.parametrize("jib_inertia", ["given", "taper"])
def test_plant_with_counterweight_matches_numerical_lagrangian(shipped, jib_inertia):
    cr = balanced(shipped, jib_inertia)
    model = HarbourModel(cr, cr.m * 0.7)
    for q, qd, l, ld, ldd, Q in random_states(2, 17):
        M_ref, f_ref = reference_M_f(cr, model.m, q, qd, l, ld, ldd, Q)
        M = model.mass_matrix(q, l)
        f = model.forces(q, qd, l, ld, ldd, np.array(Q))
        assert np.abs(M - M_ref).max() <= 1e-12 * np.abs(M_ref).max(), (M, M_ref)
        assert np.abs(f - f_ref).max() <= 1e-11 * max(np.abs(f_ref).max(), 1.0), (f, f_ref)


def test_taper_inertia_is_the_integral_and_uniform_jib_is_the_papers(shipped):
    """The plant's tapered J_A is int rho s^2; at lc1 = l1/2 it is the shipped m1 l1^2/3 (= J_A key)."""
    cr = dataclasses.replace(shipped, jib_inertia="taper")
    rho = jib_density(cr)
    assert cr.J_jib == pytest.approx(float(mp.quad(lambda s: rho(s) * s * s, [0, cr.l1])), rel=1e-14)
    uniform = dataclasses.replace(shipped, jib_inertia="taper", lc1=shipped.l1 / 2)
    assert uniform.J_jib == pytest.approx(shipped.J_A, rel=1e-14)
    # the shipped J_A is the uniform beam's: too large for a centre of gravity at lc1 < l1/2
    assert cr.J_jib < shipped.J_A


def test_counterweight_off_is_the_papers_model_bit_for_bit(shipped):
    """m_cw = 0 and jib_inertia = given (the defaults) leave every term of the closed form unchanged."""
    assert (shipped.m_cw, shipped.l_cw, shipped.jib_inertia) == (0.0, 0.0, "given")
    assert shipped.J_jib == shipped.J_A
    assert shipped.jib_moment == shipped.m1 * shipped.lc1


# ------------------------------------------------------------------------------ lib vs reference
def test_lib_eq_1a_with_counterweight_matches_numerical_lagrangian(crane_plan, shipped):
    """Along a planned transfer, lib's M_A, M_B are the generalised forces that the reference
    Lagrangian needs for the CSV's own accelerations, and the payload's equation needs none: on three
    rows against the reference itself, on every row against the plant's closed form (which the test
    above holds to the reference)."""
    cr = balanced(shipped, "given")
    csv = crane_plan.csv("harbour", dt=0.5, m_cw=cr.m_cw, l_cw=cr.l_cw, limits="report")
    scale = max(np.abs(csv["M_A"]).max(), np.abs(csv["M_B"]).max())
    model = HarbourModel(cr, cr.m)
    n = len(csv["t"])
    for k in range(n):
        q = [csv["phi"][k], csv["theta"][k], csv["psi"][k]]
        qd = [csv["phid"][k], csv["thetad"][k], csv["psid"][k]]
        qdd = np.array([csv["phidd"][k], csv["thetadd"][k], csv["psidd"][k]])
        args = (q, qd, csv["l"][k], csv["ld"][k], csv["ldd"][k])
        if k in (0, n // 2 + 1, n - 1):
            M, f0 = reference_M_f(cr, cr.m, *args, [0.0, 0.0, 0.0])
        else:
            M, f0 = model.mass_matrix(q, args[2]), model.forces(*args, np.zeros(3))
        Q = M @ qdd - f0
        assert Q[0] == pytest.approx(csv["M_A"][k], abs=1e-9 * scale), k
        assert Q[1] == pytest.approx(csv["M_B"][k], abs=1e-9 * scale), k
        assert abs(Q[2]) <= 1e-9 * cr.m * cr.g * csv["l"][k], k


# ------------------------------------------------------------------ feedforward on the plant: at rest
class Piecewise:
    """Quintic interpolating splines of CSV columns on one smooth piece (bisect + Horner)."""

    def __init__(self, t, columns, extrapolate_to=None):
        pps = [PPoly.from_spline(make_interp_spline(t, col, k=5)) for col in columns]
        self.x = list(pps[0].x)
        self.c = np.stack([pp.c for pp in pps], axis=-1)
        self.hi = t[-1] if extrapolate_to is None else extrapolate_to

    def __call__(self, t):
        i = min(max(bisect.bisect_right(self.x, t) - 1, 0), self.c.shape[1] - 1)
        h = t - self.x[i]
        c = self.c[:, i, :]
        return ((((c[0] * h + c[1]) * h + c[2]) * h + c[3]) * h + c[4]) * h + c[5]


def run_open_loop(model, csv, torque_scale=1.0):
    """The plant from rest at the CSV's start pose under its M_A, M_B and rope programme, to tc.
    Each smooth piece [0, tau) and [tau, tc] has its own interpolant (the torques step at tau)."""
    t = csv["t"]
    tc = float(t[-1])
    tau = tc / 2.0
    k_tau = int(np.searchsorted(t, tau))
    cols = ("M_A", "M_B", "l", "ld", "ldd")
    pieces = [(Piecewise(t[:k_tau], [csv[c][:k_tau] for c in cols], extrapolate_to=tau), 0.0, tau),
              (Piecewise(t[k_tau:], [csv[c][k_tau:] for c in cols]), tau, tc)]

    def rhs_of(inputs):
        def rhs(tt, y):
            ma, mb, l, ld, ldd = inputs(tt)
            q, qd = y[:3], y[3:]
            M = np.array(model.mass_rows(q, l))
            f = model.force_list(q, qd, l, ld, ldd, (torque_scale * ma, torque_scale * mb, 0.0))
            return np.concatenate([qd, np.linalg.solve(M, f)])
        return rhs
    y = np.array([csv["phi"][0], csv["theta"][0], 0.0, 0.0, 0.0, 0.0])
    for inputs, t0, t1 in pieces:
        sol = solve_ivp(rhs_of(inputs), (t0, t1), y, method="DOP853", rtol=1e-12, atol=1e-12)
        assert sol.success, sol.message
        y = sol.y[:, -1]
    return y


def sway_amplitude_deg(y, l, g):
    """Free swing amplitude once the joints are braked at tc (sheave fixed, rope held)."""
    w = math.sqrt(g / l)
    return math.degrees(math.hypot(y[2], y[5] / w))


@pytest.fixture(scope="module")
def balanced_run(crane_plan, shipped):
    cr = balanced(shipped, "taper")
    csv = crane_plan.csv("harbour", dt=1.0 / 512.0, m_cw=cr.m_cw, l_cw=cr.l_cw, J_A=cr.J_jib - cr.m_cw * cr.l_cw ** 2,
                         limits="report")
    return cr, csv


def test_feedforward_with_counterweight_leaves_no_residual_sway(balanced_run):
    cr, csv = balanced_run
    model = HarbourModel(cr, cr.m)
    y = run_open_loop(model, csv)
    l_end = float(csv["l"][-1])
    assert sway_amplitude_deg(y, l_end, cr.g) < 1e-6
    # and the joints arrive where and as the plan says (at rest)
    assert abs(y[0] - csv["phi"][-1]) < 1e-8 and abs(y[1] - csv["theta"][-1]) < 1e-8
    assert abs(y[3]) < 1e-8 and abs(y[4]) < 1e-8


@pytest.mark.parametrize("plant_change", [{"m_cw_factor": 1.001}, {"jib_inertia": "given"}])
def test_the_rest_check_has_teeth(balanced_run, plant_change):
    """The same plan on a plant whose counterweight is 0.1 % heavier than lib's, or whose jib has the
    uniform beam's inertia (the shipped J_A) instead of the tapered one, swings visibly."""
    cr, csv = balanced_run
    if "m_cw_factor" in plant_change:
        other = dataclasses.replace(cr, m_cw=cr.m_cw * plant_change["m_cw_factor"])
    else:
        other = dataclasses.replace(cr, jib_inertia=plant_change["jib_inertia"])
    y = run_open_loop(HarbourModel(other, cr.m), csv)
    assert sway_amplitude_deg(y, float(csv["l"][-1]), cr.g) > 1e-3


# ------------------------------------------------------------------------ the balanced example file
def test_balanced_example_differs_from_crane_ini_only_where_it_says():
    base = craneconfig.load_crane(ROOT / "config" / "crane.ini")
    bal = craneconfig.load_crane(ROOT / "config" / "crane-balanced.ini")
    changed = {("harbour", "jib_inertia"), ("harbour", "m_cw"), ("harbour", "l_cw"),
               ("harbour_limits", "jib_torque")}
    seen = set()
    for sec in ("bridge", "bridge_limits", "bridge_obstacles", "harbour", "harbour_limits", "harbour_obstacles"):
        a, b = getattr(base, sec), getattr(bal, sec)
        for fld in dataclasses.fields(a):
            va, vb = getattr(a, fld.name), getattr(b, fld.name)
            if (sec, fld.name) in changed:
                seen.add((sec, fld.name))
                assert va != vb, (sec, fld.name)
            else:
                assert va == vb, (sec, fld.name, va, vb)
    assert seen == changed
    # its counterweight is the documented balance: dead load plus the mean of full and empty grab
    cr = load_crane("harbour", ROOT / "config" / "crane-balanced.ini")
    assert cr.m_cw * cr.l_cw == pytest.approx(balanced(load_crane("harbour")).m_cw * L_CW, rel=1e-12)


def test_balanced_static_torque_is_the_live_load_out_of_balance(shipped):
    """Static M_A of the balanced crane = +-(m - m_mean) g l1 cos(phi) at every outreach."""
    cr = balanced(shipped)
    for phi in (0.3, 0.8134, 1.2):
        for m in (cr.m, M_EMPTY):
            ma = HarbourModel(cr, m).static_forces((phi, 1.0, 0.0), 0.0)[0]
            expect = (m - 0.5 * (cr.m + M_EMPTY)) * cr.l1 * cr.g * math.cos(phi)
            assert ma == pytest.approx(expect, rel=1e-9, abs=1e-6 * cr.m * cr.g * cr.l1)
