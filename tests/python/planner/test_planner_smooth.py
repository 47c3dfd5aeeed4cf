"""The smooth programme (crane-plan --programme smooth) against an independent 50-digit reference.

The reference poses the extended problem directly, in mpmath at 50 significant digits:

    minimise J = int_0^tc 1/2 (x''^2 + x'''^2 + x''''^2 + x'''''^2) dt + int_lift 1/2 z''''^2 dt,
    x, x', x'', x''', x'''' given at 0 and tc;  z, z', z'', z''' given at both ends of the lift.

Horizontal: the Euler-Lagrange equation x^(10) - x^(8) + x^(6) - x^(4) = 0 has the characteristic
polynomial s^4 (s^2 - 1)(s^4 + 1), so x is a cubic plus e^{+-t} plus e^{+-t/sqrt2} (cos, sin)(t/sqrt2):
ten functions in the RAW basis (no odd symmetry, no scaling), ten boundary rows, LU with partial
pivoting. The library's 5x5 odd scaled basis is not used; the odd symmetry it relies on is a test
here. Vertical: an 8x8 polynomial boundary-value solve of z^(8) = 0 on the lift window, [0, tc/2]
(transfer) or [tc/2, tc] (return), i.e. the septic is found, not copied.

That this reference IS the optimum is checked independently of the characteristic polynomial: the
first variation of J along admissible directions vanishes (test_first_variation_vanishes), and the
literal formula satisfies the ODE under mpmath's numerical differentiation.

Error measure and bound as in test_planner_mpmath.py: each quantity's error over its own scale
(max |value| over the transfer), bound 1e-9.
"""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import mpmath as mp
import numpy as np
import pytest

from planner_reference import G, QUANTITIES, payload_state, poly_derivative, scales, vertical  # noqa: E402

DPS = 50
TOL = 1e-9
N_CASES = 60
SEED = 20261217
SOLVE_DIGITS = 20   # what a 50-digit solve of a matrix with condition up to 1e26 (tc = 60) guarantees, with margin
SEPTIC_PEAK = 84 * math.sqrt(5) / 25   # max |u''| of 35u^4 - 84u^5 + 70u^6 - 20u^7 (docs/MATH.md)


_poly_derivative = poly_derivative


_ROOTS = {}


def _roots():
    """The six non-zero roots of s^4 (s^2 - 1)(s^4 + 1), as found by mpmath's polynomial solver
    from the coefficients of s^6 - s^4 + s^2 - 1 (not written down by hand); once per precision.
    The solver's output order is not part of its contract (it differed between two machines), so the
    roots are sorted: the basis, and so the coefficient vector, is the same at every precision."""
    dps = mp.mp.dps
    if dps not in _ROOTS:
        roots = mp.polyroots([-1, 0, 1, 0, -1, 0, 1], maxsteps=200, extraprec=200, asc=True)
        _ROOTS[dps] = sorted(roots, key=lambda r: (round(float(mp.re(r)), 6), round(float(mp.im(r)), 6)))
    return _ROOTS[dps]


def _row(t, k, roots):
    """k-th derivatives at t of the ten basis functions: Re/Im of e^{rho t} for the complex roots with
    Im rho > 0 (their conjugates add nothing new), e^{rho t} for the real ones, then t^3 .. 1."""
    out = []
    for rho in roots:
        e = mp.exp(rho * t) * rho ** k
        if abs(mp.im(rho)) < mp.mpf(10) ** -40:
            out.append(mp.re(e))
        elif mp.im(rho) > 0:
            out += [mp.re(e), mp.im(e)]
    return out + [_poly_derivative(p, k, t) for p in (3, 2, 1, 0)]


class Reference:
    def __init__(self, tc, xk, zk, x0=0.0, z0=0.0, direction="transfer", g=G, dps=DPS):
        self.dps = dps
        with mp.workdps(dps):
            self.tc, self.xk, self.zk = mp.mpf(tc), mp.mpf(xk), mp.mpf(zk)
            self.x0, self.z0, self.g = mp.mpf(x0), mp.mpf(z0), mp.mpf(g)
            self.roots = _roots()
            m = mp.matrix([_row(mp.mpf(0), k, self.roots) for k in range(5)]
                          + [_row(self.tc, k, self.roots) for k in range(5)])
            rhs = mp.matrix([0] * 5 + [self.xk] + [0] * 4)
            self.coef = mp.lu_solve(m, rhs)
            self.matrix = m
            # backward-error form: the residual over the scale of the products it is made of (the
            # e^{tc} columns make entries of 1e26 at tc = 60), so it does not depend on column order
            self.residual = mp.norm(m * self.coef - rhs, mp.inf) / (mp.mnorm(m, mp.inf) * mp.norm(self.coef, mp.inf))
            self.z_start = mp.mpf(0) if direction == "transfer" else self.tc / 2
            self.z_end = self.tc / 2 if direction == "transfer" else self.tc
            h = self.z_end - self.z_start
            zm = mp.matrix([[_poly_derivative(p, k, u) for p in range(8)] for u in (mp.mpf(0), h) for k in range(4)])
            self.zcoef = mp.lu_solve(zm, mp.matrix([0, 0, 0, 0, self.zk, 0, 0, 0]))

    def _prec(self):
        return mp.workdps(max(self.dps, mp.mp.dps))

    def x(self, t, k):
        with self._prec():
            v = mp.fsum(c * r for c, r in zip(self.coef, _row(mp.mpf(t), k, self.roots)))
            return v + self.x0 if k == 0 else v

    def z(self, t, k, side="right"):
        with self._prec():
            return vertical(self, t, k, side)

    def state(self, t, side="right"):
        with self._prec():
            return payload_state([self.x(t, k) for k in range(5)], [self.z(t, k, side) for k in range(5)], self.g)


def _scales(ref):
    """The error scales, with both sides of the lift's end T (planner_reference.scales)."""
    return scales(ref, [0.5 * float(ref.tc)], n=161)


def _cases(n=N_CASES, seed=SEED):
    rng = np.random.default_rng(seed)
    cases = [dict(tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, direction="transfer", dt=0.625),
             dict(tc=20.0, xk=9.0, zk=8.0, x0=0.0, z0=0.0, direction="return", dt=0.625),
             dict(tc=5.5, xk=-3.0, zk=2.0, x0=1.0, z0=-4.0, direction="transfer", dt=5.5 / 32)]
    while len(cases) < n:
        tc = float(rng.uniform(5.0, 60.0))
        xk = float(rng.uniform(1.0, 60.0) * rng.choice([-1.0, 1.0]))
        zk = float(rng.uniform(-20.0, 30.0))
        if SEPTIC_PEAK * abs(zk) / (0.5 * tc) ** 2 >= 0.98 * G:   # the septic's slack-rope bound
            continue
        if len(cases) % 2 == 0:
            dt = tc / 2.0 ** max(5, math.ceil(math.log2(tc)))     # ticks on tau and tc
        else:
            dt = float(rng.uniform(min(tc / 60.0, 0.9), min(1.0, tc / 12.0)))
        cases.append(dict(tc=tc, xk=xk, zk=zk, x0=float(rng.uniform(-50, 50)), z0=float(rng.uniform(-50, 50)),
                          dt=dt, direction=str(rng.choice(["transfer", "return"]))))
    return cases


def _cli_case(crane_plan, case):
    zt = case["z0"] + max(0.0, case["zk"]) + 12.0
    return crane_plan.csv("bridge", programme="smooth", tc=case["tc"], xk=case["xk"], zk=case["zk"], x0=case["x0"],
                          z0=case["z0"], zt=zt, direction=case["direction"], dt=case["dt"], g=G,
                          limits="report")  # random transfers beyond the default drive limits: maths only


def _case_errors(case, csv):
    ref = Reference(case["tc"], case["xk"], case["zk"], case["x0"], case["z0"], case["direction"])
    scales = _scales(ref)
    t = csv["t"]
    n = len(t)
    errors = dict.fromkeys(QUANTITIES, 0.0)
    for i in range(n):
        st = ref.state(t[i], side="left" if i == n - 1 else "right")
        for q in QUANTITIES:
            errors[q] = max(errors[q], float(abs(mp.mpf(csv[q][i]) - st[q]) / scales[q]))
    # the new boundary conditions, on the CLI's own first (0+) and last (tc-) rows
    T = case["tc"] / 2
    bc = max(abs(csv[q][i]) * T ** k / abs(case["xk"]) for i in (0, n - 1)
             for k, q in enumerate(["xd", "xdd", "xddd", "xdddd"], start=1))
    return errors, bc


@pytest.fixture(scope="module")
def sweep(crane_plan):
    cases = _cases()
    with ThreadPoolExecutor(max_workers=2) as pool:
        csvs = list(pool.map(lambda c: _cli_case(crane_plan, c), cases))
    return cases, [_case_errors(c, csv) for c, csv in zip(cases, csvs)]


def test_sweep_covers_the_requested_space(sweep):
    cases, _ = sweep
    assert len(cases) >= N_CASES
    assert min(c["tc"] for c in cases) < 6 and max(c["tc"] for c in cases) > 50
    assert min(c["xk"] for c in cases) < -40 and max(c["xk"] for c in cases) > 40
    assert {c["direction"] for c in cases} == {"transfer", "return"}


def test_cli_matches_50_digit_reference(sweep):
    cases, per_case = sweep
    worst = {q: max(e[q] for e, _ in per_case) for q in QUANTITIES}
    print("\nsmooth programme, max normalised error over the sweep:")
    for q in QUANTITIES:
        print(f"  {q:6s} {worst[q]:.3e}")
    bad = {q: worst[q] for q in QUANTITIES if not worst[q] <= TOL}
    assert not bad, bad


def test_boundary_conditions_on_the_cli_rows(sweep):
    """x' .. x'''' vanish at 0+ and tc- (normalised by xk / T^k): x'''' = 0 is what makes F_d start
    and end at its static value."""
    _, per_case = sweep
    worst = max(bc for _, bc in per_case)
    print(f"\nsmooth programme, boundary conditions at 0+ and tc-: max {worst:.3e} of xk / T^k")
    assert worst < TOL


@pytest.mark.parametrize("tc,xk", [(5.0, 1.0), (20.0, 9.0), (47.0, -33.0), (60.0, 25.0)])
def test_reference_solve_and_odd_symmetry(tc, xk):
    ref = Reference(tc, xk, 0.0)
    hi = Reference(tc, xk, 0.0, dps=DPS + 30)
    with mp.workdps(DPS):
        assert ref.residual < mp.mpf(10) ** -(DPS - 5)
        # each coefficient against the 80-digit one, measured by what it contributes (its change times
        # its column's largest entry, over xk: a bare relative test is meaningless for the e^{-t}
        # coefficient, 1e-17 at tc = 47). The e^{t} columns give the matrix a condition up to
        # e^{60} ~ 1e26, so 50 digits promise about 24 (SOLVE_DIGITS, below, for all of this test).
        for j, (a, b) in enumerate(zip(ref.coef, hi.coef)):
            column = max(abs(ref.matrix[i, j]) for i in range(ref.matrix.rows))
            assert abs(a - b) * column <= abs(ref.xk) * mp.mpf(10) ** -SOLVE_DIGITS
        # x'''' and x''''' at the ends: the first is imposed, the second is free and not zero
        assert abs(ref.x(0, 4)) < mp.mpf(10) ** -SOLVE_DIGITS * abs(ref.xk)
        assert abs(ref.x(0, 5)) > mp.mpf(10) ** -6 * abs(ref.xk) / ref.tc ** 5
        # the odd symmetry the library's 5x5 basis assumes: x(tc - t) = xk - x(t)
        for frac in ("0.1", "0.27", "0.4"):
            t = ref.tc * mp.mpf(frac)
            assert abs(ref.x(ref.tc - t, 0) + ref.x(t, 0) - ref.xk) < mp.mpf(10) ** -SOLVE_DIGITS * abs(ref.xk)
        # and x is monotone, so tau = x^{-1}(xk/2) = tc/2 as for the paper's programme
        assert min(ref.x(ref.tc * k / 300, 1) * mp.sign(ref.xk) for k in range(1, 300)) > 0


def test_ode_residual():
    """x^(10) - x^(8) + x^(6) - x^(4) = 0 for the literal formula, by mpmath differentiation; the
    paper's x^(8) - x^(6) + x^(4) = 0 does not hold for it."""
    ref = Reference(20.0, 9.0, 0.0)
    x = lambda t: ref.x(t, 0)  # noqa: E731
    with mp.workdps(DPS):
        for t in ("2.1", "9.3", "15.7"):
            t = mp.mpf(t)
            with mp.workdps(3 * DPS):
                d = {k: mp.diff(x, t, k) for k in (4, 6, 8, 10)}
            scale = max(abs(v) for v in d.values())
            assert abs(d[10] - d[8] + d[6] - d[4]) < mp.mpf(10) ** -25 * scale
            assert abs(d[8] - d[6] + d[4]) > mp.mpf(10) ** -4 * scale


def _gauss(a, b, panels=6):
    from mpmath.calculus.quadrature import GaussLegendre
    base = GaussLegendre(mp.mp).calc_nodes(5, mp.mp.prec)
    w = (b - a) / panels
    return [(a + w * (p + (u + 1) / 2), c * w / 2) for p in range(panels) for u, c in base]


def _eta(T, p, order):
    """eta(t) = t^(order+p) (T - t)^order: eta .. eta^(order-1) vanish at both ends."""
    coef = {order + p + j: mp.binomial(order, j) * (-1) ** j * T ** (order - j) for j in range(order + 1)}
    return lambda t, k: mp.fsum(c * mp.ff(n, k) * t ** (n - k) for n, c in coef.items() if n >= k)


def test_first_variation_vanishes():
    """The reference is the minimiser: int (x'' eta'' + ... + x''''' eta''''') = 0 for admissible eta
    (eta .. eta'''' = 0 at both ends), and likewise int z'''' eta'''' over the lift for the septic.
    The paper's programme is NOT stationary for this cost (the measure can fail)."""
    ref = Reference(20.0, 9.0, 8.0)
    with mp.workdps(30):
        T = ref.tc
        rule = _gauss(mp.mpf(0), T)

        def first_variation(path, eta, ks):
            first, size = [], []
            for t, w in rule:
                terms = [path(t, k) * eta(t, k) for k in ks]
                first.append(w * mp.fsum(terms))
                size.append(w * mp.fsum(abs(v) for v in terms))
            return mp.fsum(first), mp.fsum(size)

        for p in (1, 2, 3):
            first, size = first_variation(ref.x, _eta(T, p, 5), (2, 3, 4, 5))
            assert abs(first) < mp.mpf(10) ** -20 * size, (p, first, size)
        lift = ref.z_end - ref.z_start
        zrule = _gauss(ref.z_start, ref.z_end, panels=2)
        for p in (0, 1, 2):
            eta = _eta(lift, p, 4)
            first = mp.fsum(w * ref.z(t, 4) * eta(t - ref.z_start, 4) for t, w in zrule)
            size = mp.fsum(w * abs(ref.z(t, 4) * eta(t - ref.z_start, 4)) for t, w in zrule)
            assert abs(first) < mp.mpf(10) ** -20 * size

        from test_planner_mpmath import Reference as PaperReference
        paper = PaperReference(20.0, 9.0, 8.0)

        first, size = first_variation(paper.x, _eta(T, 1, 5), (2, 3, 4, 5))  # its raw basis has any k
        assert abs(first) > mp.mpf(10) ** -4 * size


@pytest.mark.parametrize("direction", ["transfer", "return"])
def test_json_summary_matches_reference(crane_plan, direction):
    """J (the extended cost, by mpmath quadrature of the reference) and the odd-basis coefficients
    c1, c3, d, wr, wi of the JSON (fitted to the reference at five instants)."""
    tc, xk, zk = 23.0, -17.0, 6.5
    out = crane_plan.json("bridge", programme="smooth", tc=tc, xk=xk, zk=zk, direction=direction, limits="report")
    assert out["programme"] == "smooth"
    ref = Reference(tc, xk, zk, direction=direction)
    with mp.workdps(30):
        jx = mp.quad(lambda t: sum(ref.x(t, k) ** 2 for k in (2, 3, 4, 5)) / 2, mp.linspace(0, ref.tc, 9))
        jz = mp.quad(lambda t: ref.z(t, 4) ** 2 / 2, [ref.z_start, ref.z_end])
        assert abs(out["J"] - (jx + jz)) < 1e-10 * (jx + jz)
        T = ref.tc / 2
        a = 1 / mp.sqrt(2)
        r = mp.mpc(a, a)
        rows, rhs = [], []
        for frac in ("0.11", "0.29", "0.5", "0.73", "0.92"):
            s = T * mp.mpf(frac)
            sh = mp.sinh(r * s) / mp.cosh(a * T)
            rows.append([s / T, (s / T) ** 3, mp.sinh(s) / mp.cosh(T), sh.real, -sh.imag])
            rhs.append(ref.x(T + s, 0) / ref.xk - mp.mpf(1) / 2)
        fit = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
        got = out["coefficients"]
        for name, val in zip(("c1", "c3", "d", "wr", "wi"), fit):
            assert abs(got[name] - val) < 1e-9 * max(1.0, abs(float(val))), (name, got[name], val)
