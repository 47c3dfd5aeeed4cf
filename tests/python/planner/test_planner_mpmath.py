"""Phase I against an independent 50-digit reference: the paper's ORIGINAL 8x8 boundary-value system.

The reference solves, in mpmath at 50 significant digits, the problem exactly as the paper states it:

    x(t) = (A e^{at} + B e^{-at}) cos(t/2) + (C e^{at} + D e^{-at}) sin(t/2) + E t^3 + F t^2 + G t + H,
    a = sqrt(3)/2,  x(0) = x'(0) = x''(0) = x'''(0) = 0,  x(tc) = xk,  x'(tc) = x''(tc) = x'''(tc) = 0,

in the raw exponential basis (eight unknowns, eight rows, LU with partial pivoting). It does NOT use
the odd symmetry about tc/2 that the library's 4x4 basis relies on: tau = x^{-1}(xk/2) is found by
root finding on the reference and shown to be tc/2 (test_tau_is_half_tc), which is what licenses
the library's construction.

The vertical reference is the quintic of the singular arc, found here as a 6x6 boundary-value
solve (z, z', z'' at both ends of the moving half) rather than from the closed form
10u^3 - 15u^4 + 6u^5; for the return trip (hopper -> vessel) the quintic sits on [tau, tc] and z is
constant before it, i.e. the problem is posed directly, not obtained by reversing the transfer.

psi, psi', psi'', S and S' follow from eq. (2): psi = atan2(x'', z'' + g), S = |(x'', z'' + g)|, with
their time derivatives written out below (and checked against mpmath's numerical differentiation).

Error measure. Most of the compared quantities cross zero (x'', x''', psi, ...), so a pointwise
relative error is meaningless near the crossings. Each quantity's error is therefore normalised by
that quantity's own scale: the maximum |value| of the reference over the whole transfer (a dense
grid plus every joint, both one-sided limits). For the positions the scale is that of the
displacement from the start point (max |x - x0|, max |z - z0|), so a large random start point cannot
hide an error in the motion. The bound 1e-9 is far above the ~1e-14 that float64 evaluation of a
well-conditioned basis reaches and far below anything a wrong root, basis, sign or joint convention
would produce (those are O(1) in this measure).
"""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import mpmath as mp
from mpmath.calculus.quadrature import GaussLegendre
import numpy as np
import pytest

from planner_reference import G, QUANTITIES, payload_state, poly_derivative, scales, vertical  # noqa: E402

DPS = 50
TOL = 1e-9
N_CASES = 200
SEED = 20130517  # FME Transactions 2013: the paper's acceptance month


# ---------------------------------------------------------------------------------------------
# The reference (mpmath, raw exponential basis)
# ---------------------------------------------------------------------------------------------
_poly_derivative = poly_derivative


def _row(t, k):
    """k-th derivatives at t of the eight basis functions, in the order A..H of the paper.

    e^{at} cos(t/2) = Re e^{rho t}, e^{at} sin(t/2) = Im e^{rho t} with rho = a + i/2, and
    e^{-at} cos(t/2), e^{-at} sin(t/2) likewise with sigma = -a + i/2, so that
    d^k/dt^k = Re/Im of rho^k e^{rho t}: exact analytic derivatives of the raw basis."""
    a = mp.sqrt(3) / 2
    rho, sig = mp.mpc(a, 0.5), mp.mpc(-a, 0.5)
    e1 = mp.exp(rho * t) * rho ** k
    e2 = mp.exp(sig * t) * sig ** k
    return [e1.real, e2.real, e1.imag, e2.imag] + [_poly_derivative(p, k, t) for p in (3, 2, 1, 0)]


class Reference:
    """One transfer (x0, z0, xk, zk, tc, direction) solved in the paper's own formulation."""

    def __init__(self, tc, xk, zk, x0=0.0, z0=0.0, direction="transfer", g=G, dps=DPS):
        self.dps = dps
        with mp.workdps(dps):
            self.tc, self.xk, self.zk = mp.mpf(tc), mp.mpf(xk), mp.mpf(zk)
            self.x0, self.z0, self.g = mp.mpf(x0), mp.mpf(z0), mp.mpf(g)
            self.direction = direction
            m = mp.matrix([_row(mp.mpf(0), k) for k in range(4)] + [_row(self.tc, k) for k in range(4)])
            rhs = mp.matrix([0, 0, 0, 0, self.xk, 0, 0, 0])
            self.matrix = m
            self.coef = mp.lu_solve(m, rhs)  # A, B, C, D, E, F, G, H
            self.residual = mp.norm(m * self.coef - rhs, mp.inf)
            # tau = x^{-1}(xk/2), by root finding on the 8x8 solution (x is monotone, see the tests)
            self.tau = mp.findroot(lambda t: self.x(t, 0) - self.x0 - self.xk / 2, self.tc / 2 * mp.mpf("1.01"))
            self.tau_nominal = self.tc / 2
            # the quintic of the moving half: [0, tau] for the transfer, [tau, tc] for the return
            self.z_start = mp.mpf(0) if direction == "transfer" else self.tau_nominal
            self.z_end = self.tau_nominal if direction == "transfer" else self.tc
            h = self.z_end - self.z_start
            zm = mp.matrix([[_poly_derivative(p, k, u) for p in range(6)]
                            for u in (mp.mpf(0), h) for k in range(3)])
            self.zcoef = mp.lu_solve(zm, mp.matrix([0, 0, 0, self.zk, 0, 0]))

    def _prec(self):
        """Evaluate at the reference's precision, or the caller's when higher (mp.diff raises it)."""
        return mp.workdps(max(self.dps, mp.mp.dps))

    def x(self, t, k):
        """k-th derivative of the horizontal reference (absolute position for k = 0)."""
        with self._prec():
            v = mp.fsum(c * r for c, r in zip(self.coef, _row(mp.mpf(t), k)))
            return v + self.x0 if k == 0 else v

    def z(self, t, k, side="right"):
        """k-th derivative of the vertical reference; the one-sided limit `side` at the joints."""
        with self._prec():
            return vertical(self, t, k, side)

    def state(self, t, side="right"):
        """All compared quantities at t (x, z analytic inside; psi and S from eq. 2)."""
        with self._prec():
            return payload_state([self.x(t, k) for k in range(5)], [self.z(t, k, side) for k in range(5)], self.g)


def _float_scales(ref: Reference, n: int = 2001) -> dict[str, float]:
    """max |q| over the transfer for every quantity, on a dense grid plus both sides of every joint
    (float64 from the 50-digit coefficients: three correct digits are all a scale needs)."""
    tc = float(ref.tc)
    a = math.sqrt(3) / 2
    rho, sig = complex(a, 0.5), complex(-a, 0.5)
    A, B, C, D, E, F, Gc, H = (float(c) for c in ref.coef)
    t = np.concatenate([np.linspace(0.0, tc, n), [0.5 * tc]])
    e1, e2 = np.exp(rho * t), np.exp(sig * t)
    poly = [E * t**3 + F * t**2 + Gc * t + H, 3 * E * t**2 + 2 * F * t + Gc, 6 * E * t + 2 * F, 6 * E + 0 * t, 0 * t]
    xs = [A * (rho**k * e1).real + B * (sig**k * e2).real + C * (rho**k * e1).imag + D * (sig**k * e2).imag + poly[k]
          for k in range(5)]
    zc = [float(c) for c in ref.zcoef]
    zs = []
    for side in ("right", "left"):
        lo, hi = float(ref.z_start), float(ref.z_end)
        inside = (t >= lo) & (t < hi) if side == "right" else (t > lo) & (t <= hi)
        u = np.where(inside, t - lo, 0.0)
        zk_rows = []
        for k in range(5):
            v = sum(zc[p] * math.factorial(p) / math.factorial(p - k) * u ** (p - k) for p in range(k, 6))
            flat = (float(ref.zk) * (t >= hi)) if k == 0 else 0.0 * t
            zk_rows.append(np.where(inside, v, flat))
        zs.append(zk_rows)
    scales = {}
    for zrow in zs:
        X, X1, X2 = xs[2], xs[3], xs[4]
        Z, Z1, Z2 = zrow[2] + float(ref.g), zrow[3], zrow[4]
        s2 = X * X + Z * Z
        num, dots = X1 * Z - X * Z1, X * X1 + Z * Z1
        vals = xs + zrow + [np.arctan2(X, Z), num / s2, (X2 * Z - X * Z2) / s2 - 2 * num * dots / s2**2,
                            np.sqrt(s2), dots / np.sqrt(s2)]
        for name, v in zip(QUANTITIES, vals):
            scales[name] = max(scales.get(name, 0.0), float(np.max(np.abs(v))))
    return scales


# ---------------------------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------------------------
def _cases(n=N_CASES, seed=SEED):
    rng = np.random.default_rng(seed)
    cases = [dict(tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, direction="transfer", dt=0.625),
             dict(tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, direction="return", dt=0.625)]
    while len(cases) < n:
        tc = float(rng.uniform(5.0, 60.0))
        xk = float(rng.uniform(1.0, 60.0) * rng.choice([-1.0, 1.0]))
        zk = float(rng.uniform(-20.0, 30.0))
        # the quintic's peak downward acceleration (10/sqrt(3)) |zk| / tau^2 must stay below g
        if 10.0 / math.sqrt(3.0) * abs(zk) / (0.5 * tc) ** 2 >= 0.98 * G:
            continue
        if len(cases) % 2 == 0:
            dt = tc / 2.0 ** max(5, math.ceil(math.log2(tc)))   # ticks land exactly on tau and tc
        else:
            dt = float(rng.uniform(min(tc / 60.0, 0.9), min(1.0, tc / 12.0)))  # generic ticks
        x0, z0 = float(rng.uniform(-50, 50)), float(rng.uniform(-50, 50))
        cases.append(dict(tc=tc, xk=xk, zk=zk, x0=x0, z0=z0, dt=dt,
                          direction=str(rng.choice(["transfer", "return"]))))
    return cases


def _cli_case(crane_plan, case):
    zt = case["z0"] + max(0.0, case["zk"]) + 12.0  # rope stays longer than the grab's height
    return crane_plan.csv("bridge", tc=case["tc"], xk=case["xk"], zk=case["zk"], x0=case["x0"],
                          z0=case["z0"], zt=zt, direction=case["direction"], dt=case["dt"], g=G,
                          limits="report")  # random transfers beyond the default drive limits: maths only


def _case_errors(case, csv):
    ref = Reference(case["tc"], case["xk"], case["zk"], case["x0"], case["z0"], case["direction"])
    assert abs(ref.tau - ref.tc / 2) < mp.mpf(10) ** -40, case
    scales = _float_scales(ref)
    scales["x"] = abs(case["xk"])      # displacement scale max |x - x0| = |xk| (x is monotone)
    scales["z"] = abs(case["zk"])      # max |z - z0| = |zk| (z is monotone)
    t = csv["t"]
    n = len(t)
    assert t[-1] == case["tc"] and np.all(np.diff(t) > 0)
    errors = dict.fromkeys(QUANTITIES, 0.0)
    for i in range(n):
        st = ref.state(t[i], side="left" if i == n - 1 else "right")
        for q in QUANTITIES:
            err = abs(mp.mpf(csv[q][i]) - st[q]) / scales[q]
            errors[q] = max(errors[q], float(err))
    return errors


@pytest.fixture(scope="module")
def sweep(crane_plan):
    cases = _cases()
    with ThreadPoolExecutor(max_workers=2) as pool:  # the CLI runs overlap the mpmath work
        csvs = list(pool.map(lambda c: _cli_case(crane_plan, c), cases))
    per_case = [_case_errors(c, csv) for c, csv in zip(cases, csvs)]
    return cases, per_case


def test_sweep_covers_the_requested_space(sweep):
    cases, _ = sweep
    assert len(cases) >= 200
    tcs = [c["tc"] for c in cases]
    xks = [c["xk"] for c in cases]
    zks = [c["zk"] for c in cases]
    assert min(tcs) < 8 and max(tcs) > 55
    assert min(xks) < -50 and max(xks) > 50 and min(abs(x) for x in xks) < 3
    assert min(zks) < -15 and max(zks) > 25
    assert {c["direction"] for c in cases} == {"transfer", "return"}
    # some cases put a tick exactly on tau (right-hand limit of the z''' / z'''' joint)
    assert sum(1 for c in cases if (c["tc"] / 2) / c["dt"] == round((c["tc"] / 2) / c["dt"])) >= 50


def test_cli_matches_50_digit_8x8_reference(sweep):
    cases, per_case = sweep
    worst = {q: max(e[q] for e in per_case) for q in QUANTITIES}
    where = {q: cases[int(np.argmax([e[q] for e in per_case]))] for q in QUANTITIES}
    print("\nmax normalised error over the sweep:")
    for q in QUANTITIES:
        print(f"  {q:6s} {worst[q]:.3e}")
    bad = {q: (worst[q], where[q]) for q in QUANTITIES if not worst[q] <= TOL}
    assert not bad, bad


# ---------------------------------------------------------------------------------------------
# tau = tc/2 and the Pontryagin conditions, from the 8x8 solution alone
# ---------------------------------------------------------------------------------------------
TAU_CASES = [(5.0, 1.0), (12.5, -37.0), (20.0, 9.0), (33.3, 60.0), (47.0, -4.0), (60.0, 25.0)]


@pytest.mark.parametrize("tc,xk", TAU_CASES)
def test_tau_is_half_tc(tc, xk):
    ref = Reference(tc, xk, 0.0)
    hi = Reference(tc, xk, 0.0, dps=DPS + 30)
    with mp.workdps(DPS):
        # the 50-digit solve is itself accurate: the LU pivots absorb the e^{a tc} column scaling
        assert ref.residual < abs(ref.xk) * mp.mpf(10) ** -45
        for c_lo, c_hi in zip(ref.coef, hi.coef):
            assert abs(c_lo - c_hi) <= abs(c_hi) * mp.mpf(10) ** -45
        # x(tc/2) = xk/2 to 1e-40, and the root of x = xk/2 is tc/2 to 1e-40
        assert abs(ref.x(ref.tc / 2, 0) - ref.xk / 2) < mp.mpf(10) ** -40 * abs(ref.xk)
        assert abs(ref.tau - ref.tc / 2) < mp.mpf(10) ** -40
        # ... and it is the only root: x is strictly monotone on (0, tc)
        speeds = [ref.x(ref.tc * k / 400, 1) * mp.sign(ref.xk) for k in range(1, 400)]
        assert min(speeds) > 0
        # the odd symmetry the library assumes, as a consequence: x(tc - t) = xk - x(t)
        for frac in ("0.1", "0.27", "0.4"):
            t = ref.tc * mp.mpf(frac)
            assert abs(ref.x(ref.tc - t, 0) + ref.x(t, 0) - ref.xk) < mp.mpf(10) ** -40 * abs(ref.xk)


def _x_raw(ref: Reference):
    """The reference written literally as the paper prints it (real exponentials, cos, sin)."""
    A, B, C, D, E, F, Gc, H = ref.coef

    def x(t):
        a = mp.sqrt(3) / 2  # at the caller's working precision
        return ((A * mp.exp(a * t) + B * mp.exp(-a * t)) * mp.cos(t / 2)
                + (C * mp.exp(a * t) + D * mp.exp(-a * t)) * mp.sin(t / 2) + E * t**3 + F * t**2 + Gc * t + H)
    return x


@pytest.mark.parametrize("tc,xk", [(20.0, 9.0), (60.0, -25.0)])
def test_ode_residual_and_derivatives(tc, xk):
    """x^(8) - x^(6) + x^(4) = 0 (the Euler-Lagrange equation of the paper's cost), by mpmath's
    numerical differentiation of the literal raw-basis formula at random t; the same differentiation
    checks the analytic derivatives used by the reference."""
    ref = Reference(tc, xk, 0.0)
    x = _x_raw(ref)
    rng = np.random.default_rng(7)
    with mp.workdps(DPS):
        for t in rng.uniform(0.3, tc - 0.3, 5):
            t = mp.mpf(float(t))
            with mp.workdps(3 * DPS):  # finite differences of order 8 need the extra digits
                d = {k: mp.diff(x, t, k) for k in (0, 1, 2, 3, 4, 6, 8)}
            scale = max(abs(d[4]), abs(d[6]), abs(d[8]))
            assert abs(d[8] - d[6] + d[4]) < mp.mpf(10) ** -30 * scale
            for k in range(5):
                assert abs(d[k] - ref.x(t, k) + (ref.x0 if k == 0 else 0)) < mp.mpf(10) ** -30 * (1 + abs(d[k]))
            # a wrong root would not pass: the residual of the neighbouring ODE x^(8) + x^(4) = 0 is O(1)
            assert abs(d[8] + d[4]) > mp.mpf(10) ** -3 * scale


def _gauss_legendre(a, b, panels=4):
    """Nodes and weights of a 48-point Gauss-Legendre rule on each of `panels` equal panels of [a, b]
    (mpmath's own nodes at the working precision; exact for polynomials of degree 95 per panel)."""
    base = GaussLegendre(mp.mp).calc_nodes(5, mp.mp.prec)
    width = (b - a) / panels
    return [(a + width * (p + (u + 1) / 2), w * width / 2) for p in range(panels) for u, w in base]


def _eta(T, p):
    """eta(t) = t^(4+p) (T - t)^4 and its derivatives 2..4: an admissible variation (eta, eta',
    eta'', eta''' vanish at both ends), as exact polynomial arithmetic."""
    coef = {4 + p + j: mp.binomial(4, j) * (-1) ** j * T ** (4 - j) for j in range(5)}
    return lambda t, k: mp.fsum(c * mp.ff(n, k) * t ** (n - k) for n, c in coef.items() if n >= k)


def _variation(rule, path, eta):
    """int (x'' eta'' + x''' eta''' + x'''' eta'''') dt and the same with absolute values."""
    first, size = [], []
    for (t, w) in rule:
        terms = [path(t, k) * eta(t, k) for k in (2, 3, 4)]
        first.append(w * mp.fsum(terms))
        size.append(w * mp.fsum(abs(v) for v in terms))
    return mp.fsum(first), mp.fsum(size)


def test_first_variation_of_the_cost_vanishes():
    """The 8x8 solution minimises int 1/2 (x''^2 + x'''^2 + x''''^2) over paths with the same
    boundary values: the first variation along admissible directions eta vanishes (and the second,
    int eta''^2 + eta'''^2 + eta''''^2, is positive, so it is a minimum). This checks the Pontryagin
    derivation itself (Euler-Lagrange equation and boundary conditions), not only the algebra after it."""
    ref = Reference(20.0, 9.0, 0.0)
    with mp.workdps(30):
        T = ref.tc
        rule = _gauss_legendre(mp.mpf(0), T)
        cache = {}

        def x(t, k):
            if (t, k) not in cache:
                cache[(t, k)] = ref.x(t, k)
            return cache[(t, k)]

        # p >= 1: eta(t) = t^4 (T - t)^4 alone is symmetric about T/2 and its variation vanishes
        # for ANY odd-symmetric path, which would prove nothing
        for p in (1, 2, 3):
            first, size = _variation(rule, x, _eta(T, p))
            assert size > 0
            assert abs(first) < mp.mpf(10) ** -20 * size, (p, first, size)

        # the same measure on a rest-to-rest path that is NOT the optimum does not vanish, so the
        # check can fail: the septic 35u^4 - 84u^5 + 70u^6 - 20u^7 meets the same boundary values
        def septic(t, k):
            c = {4: 35, 5: -84, 6: 70, 7: -20}
            u = t / T
            return ref.xk * mp.fsum(v * mp.ff(n, k) * u ** (n - k) for n, v in c.items() if n >= k) / T ** k

        first, size = _variation(rule, septic, _eta(T, 1))
        assert abs(first) > mp.mpf(10) ** -3 * size


def test_angle_and_force_derivatives_match_numerical_differentiation():
    """psi' psi'' and S' formulas used by the reference, against mpmath's differentiation of
    psi = atan2(x'', z'' + g) and S = |(x'', z'' + g)| inside the smooth pieces."""
    ref = Reference(20.0, 9.0, 8.0)

    def psi(t):
        return mp.atan2(ref.x(t, 2), ref.z(t, 2) + ref.g)

    def S(t):
        return mp.sqrt(ref.x(t, 2) ** 2 + (ref.z(t, 2) + ref.g) ** 2)

    with mp.workdps(DPS):
        for t in ("1.3", "7.7", "13.1", "18.9"):
            t = mp.mpf(t)
            st = ref.state(t)
            assert abs(mp.diff(psi, t, 1) - st["psid"]) < mp.mpf(10) ** -25
            assert abs(mp.diff(psi, t, 2) - st["psidd"]) < mp.mpf(10) ** -25
            assert abs(mp.diff(S, t, 1) - st["Sd"]) < mp.mpf(10) ** -25


@pytest.mark.parametrize("direction", ["transfer", "return"])
def test_json_summary_matches_reference(crane_plan, direction):
    """The JSON summary: tau, the cost J (mpmath quadrature of the reference) and the odd-basis
    coefficients c1, c3, wr, wi (fitted to the reference at four instants)."""
    tc, xk, zk = 23.0, -17.0, 6.5
    out = crane_plan.json("bridge", tc=tc, xk=xk, zk=zk, direction=direction, limits="report")
    ref = Reference(tc, xk, zk, direction=direction)
    with mp.workdps(30):
        assert abs(out["tau"] - ref.tau) < 1e-12
        jx = mp.quad(lambda t: (ref.x(t, 2) ** 2 + ref.x(t, 3) ** 2 + ref.x(t, 4) ** 2) / 2, mp.linspace(0, ref.tc, 9))
        jz = mp.quad(lambda t: ref.z(t, 3) ** 2 / 2, [ref.z_start, ref.z_end])
        assert abs(out["J"] - (jx + jz)) < 1e-10 * (jx + jz)
        # x = x0 + xk (1/2 + c1 sig + c3 sig^3 + Re[w sinh(r s)]/cosh(a T)), s = t - T, sig = s/T
        T = ref.tc / 2
        a = mp.sqrt(3) / 2
        r = mp.mpc(a, 0.5)
        rows, rhs = [], []
        for frac in ("0.13", "0.31", "0.62", "0.9"):
            s = T * mp.mpf(frac)
            sh = mp.sinh(r * s) / mp.cosh(a * T)
            rows.append([s / T, (s / T) ** 3, sh.real, -sh.imag])
            rhs.append(ref.x(T + s, 0) / ref.xk - mp.mpf(1) / 2)
        c1, c3, wr, wi = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
        got = out["coefficients"]
        for name, val in (("c1", c1), ("c3", c3), ("wr", wr), ("wi", wi)):
            assert abs(got[name] - val) < 1e-12, (name, got[name], val)
        assert got["T"] == pytest.approx(float(T), abs=0)
