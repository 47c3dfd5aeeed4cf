#!/usr/bin/env python3
"""What a single-precision build of lib/ costs in accuracy (issue 8, item 3; docs/DEPLOYMENT.md).

    .venv/bin/python bench/float_accuracy.py [--cc gcc] [--json out.json]

1. Builds lib/ twice with its own CMake switch (craneopt/real.h): CRANE_REAL=double and
   CRANE_REAL=float (whose library target compiles with -Wdouble-promotion -Werror: a double
   operation left anywhere in it fails the build), in a fresh temp directory that is deleted
   afterwards, and links bench/float_accuracy.c against each.
2. Reference at 50 significant digits (mpmath): phase I in the library's odd 4x4 basis, first checked
   against the paper's raw 8x8 exponential basis at 50 digits, the quintic lift, psi and S from
   eq. (2), and the bridge's rope and trolley force (bridge.c's formulas, transcribed). For the
   harbour crane's torques and the planner outputs (shortest tc, peaks) the reference is the double
   build, whose own error against the 50-digit reference is shown on the bridge quantities.
3. Error of a quantity = max |value - reference| over the transfer, divided by max |reference| (the
   quantity's own scale; positions: the displacement from the start point). Reported for the
   paper example and as the worst case over the sweep (tc 8..600 s, xk 3..30 m, zk -5/+8 m, both
   directions), with the absolute error in the quantity's unit.
"""
import argparse
import configparser
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict

import mpmath as mp

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MATH_FUNCS = ['sin', 'cos', 'tan', 'exp', 'acos', 'asin', 'atan', 'atan2', 'hypot', 'pow', 'log',
              'log2', 'ceil', 'floor', 'fmin', 'fmax', 'fabs', 'sqrt']
UNITS = {'x': 'm', 'xd': 'm/s', 'xdd': 'm/s²', 'xddd': 'm/s³', 'xdddd': 'm/s⁴', 'z': 'm',
         'zd': 'm/s', 'zdd': 'm/s²', 'psi': 'rad', 'psid': 'rad/s', 'psidd': 'rad/s²',
         'S': 'm/s²', 'xi_d': 'm/s', 'xi_dd': 'm/s²', 'l_d': 'm/s', 'Fd': 'N', 'J': '',
         'phi': 'rad', 'theta': 'rad', 'phi_dd': 'rad/s²', 'M_A': 'N m', 'M_B': 'N m',
         'sheave_dd': 'm/s²'}
STATUS = {-3: 'CRANE_E_RANGE', -4: 'CRANE_E_SINGULAR_SYSTEM', -8: 'CRANE_E_DOMAIN'}
mp.mp.dps = 50


# --------------------------------------------------------------------------------------------
# builds
# --------------------------------------------------------------------------------------------
def build(cc, work, real):
    """lib/ configured with CRANE_REAL=real (lib + nothing else), and the driver linked against it."""
    bdir = os.path.join(work, f'build_{real}')
    flags = '-O2 -ffp-contract=off'
    cfg = ['cmake', '-S', ROOT, '-B', bdir, f'-DCRANE_REAL={real}', f'-DCMAKE_C_COMPILER={cc}',
           '-DCMAKE_BUILD_TYPE=Release', f'-DCMAKE_C_FLAGS_RELEASE={flags}', f'-DCRANE_PYTHON={sys.executable}',
           '-DCRANE_BUILD_TESTS=OFF', '-DCRANE_WITH_CAN=OFF', '-DCRANE_WITH_RUNTIME=OFF', '-DCRANE_BUILD_TOOLS=OFF']
    for cmd in (cfg, ['cmake', '--build', bdir, '--target', 'craneopt', '-j', '2']):
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(p.stdout + p.stderr)
    exe = os.path.join(work, f'float_accuracy_{real}')
    defs = ['-DCRANE_REAL_FLOAT'] if real == 'float' else []
    p = subprocess.run([cc, '-std=c11'] + flags.split() + defs + ['-I', os.path.join(ROOT, 'lib', 'include'),
                        os.path.join(ROOT, 'bench', 'float_accuracy.c'), os.path.join(bdir, 'lib', 'libcraneopt.a'),
                        '-lm', '-o', exe], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(p.stderr)
    return exe


def run(exe):
    out = defaultdict(lambda: defaultdict(list))
    text = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
    for line in text.splitlines():
        c, q, t, v = line.split('\t')
        out[c][q].append((float(t), float(v)))
    return out


# --------------------------------------------------------------------------------------------
# 50-digit reference
# --------------------------------------------------------------------------------------------
A = mp.sqrt(3) / 2
R = mp.expjpi(mp.mpf(1) / 6)  # e^{i pi/6}


class OddPath:
    """Normalised forward path g(t) (0 -> 1) in the odd basis, 50 digits."""

    def __init__(self, tc):
        self.T = mp.mpf(tc) / 2
        T = self.T
        ch = mp.cosh(A * T)
        rows, rhs = [], [mp.mpf('0.5'), 0, 0, 0]
        for k in range(4):
            # d^k/ds^k at s = T of sigma, sigma^3, Re(sinh(r s))/ch, -Im(sinh(r s))/ch
            p1 = [T ** -1 * T, 1 / T, 0, 0][k] if k else 1
            p1 = [mp.mpf(1), 1 / T, mp.mpf(0), mp.mpf(0)][k]
            p3 = [mp.mpf(1), 3 / T, 6 / T ** 2, 6 / T ** 3][k]
            hz = (R ** k) * (mp.sinh(R * T) if k % 2 == 0 else mp.cosh(R * T)) / ch
            rows.append([p1, p3, mp.re(hz), -mp.im(hz)])
        c = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
        self.c1, self.c3, self.wr, self.wi = c[0], c[1], c[2], c[3]

    def d(self, t, k):
        T = self.T
        s = mp.mpf(t) - T
        sg = s / T
        poly = [mp.mpf('0.5') + self.c1 * sg + self.c3 * sg ** 3,
                (self.c1 + 3 * self.c3 * sg ** 2) / T, 6 * self.c3 * sg / T ** 2, 6 * self.c3 / T ** 3,
                mp.mpf(0)][k]
        hz = (R ** k) * (mp.sinh(R * s) if k % 2 == 0 else mp.cosh(R * s)) / mp.cosh(A * T)
        return poly + self.wr * mp.re(hz) - self.wi * mp.im(hz)


def raw8_path(tc):
    """The paper's 8x8 raw exponential basis at 50 digits: returns d(t, k) of the normalised path."""
    tc = mp.mpf(tc)

    def basis(t, k):
        out = []
        for sgn in (1, -1):
            for trig in (0, 1):
                # k-th derivative of e^{sgn a t} cos/sin(t/2) = Im/Re parts of e^{(sgn a + i/2) t}
                lam = sgn * A + mp.mpc(0, 0.5)
                v = lam ** k * mp.exp(lam * t)
                out.append(mp.re(v) if trig == 0 else mp.im(v))
        for pw in (3, 2, 1, 0):
            out.append(mp.factorial(pw) / mp.factorial(pw - k) * t ** (pw - k) if k <= pw else mp.mpf(0))
        return out

    rows = [basis(mp.mpf(0), k) for k in range(4)] + [basis(tc, k) for k in range(4)]
    c = mp.lu_solve(mp.matrix(rows), mp.matrix([0, 0, 0, 0, 1, 0, 0, 0]))
    return lambda t, k: sum(ci * bi for ci, bi in zip(c, basis(mp.mpf(t), k)))


def quintic(u, k, T):
    """d^k/dt^k of 10u^3 - 15u^4 + 6u^5, u = t/T."""
    c = [[0, 0, 0, 10, -15, 6]]
    coef = [0, 0, 0, 10, -15, 6]
    for _ in range(k):
        coef = [i * coef[i] for i in range(1, len(coef))]
    return sum(ci * u ** i for i, ci in enumerate(coef)) / T ** k


def reference_bridge(case, tc, xk, zk, x0, z0, direction, times, par, with_cost=True):
    g = mp.mpf(par['g'])
    path = OddPath(tc)
    T = path.T
    tc_ = mp.mpf(tc)
    eps = mp.mpf('1e-30')  # CRANE_SIDE_RIGHT: the value on [t, t + dt)
    out = defaultdict(list)
    for t in times:
        tt = mp.mpf(t) + eps
        if tt >= tc_:
            x = [mp.mpf(xk)] + [mp.mpf(0)] * 4
        else:
            x = [xk * path.d(tt, k) for k in range(5)]
        if direction == 'hopper':
            z = [zk * quintic(tt / T, k, T) for k in range(5)] if tt < T else [mp.mpf(zk)] + [mp.mpf(0)] * 4
        else:
            if tt <= T:
                z = [mp.mpf(0)] * 5
            elif tt >= tc_:
                z = [mp.mpf(zk)] + [mp.mpf(0)] * 4
            else:
                u = (tc_ - tt) / T
                z = [zk - zk * quintic(u, 0, T)] + [-zk * (-1) ** k * quintic(u, k, T) for k in range(1, 5)]
        X, Z, dX, dZ = x[2], z[2] + g, x[3], z[3]
        s2 = X * X + Z * Z
        num = dX * Z - X * dZ
        dnum = x[4] * Z - X * z[4]
        dots = X * dX + Z * dZ
        p0, p1 = mp.atan2(X, Z), num / s2
        p2 = dnum / s2 - 2 * num * dots / s2 ** 2
        # bridge phase II (bridge.c)
        h0, h1, h2 = par['zt'] - (z0 + z[0]), -z[1], -z[2]
        tn, sec = mp.tan(p0), 1 / mp.cos(p0)
        sec2 = sec * sec
        xi1 = x[1] + h1 * tn + h0 * sec2 * p1
        xi2 = x[2] + h2 * tn + 2 * h1 * sec2 * p1 + h0 * sec2 * (2 * tn * p1 * p1 + p2)
        l1 = h1 * sec + h0 * sec * tn * p1
        vals = {'x': x[0], 'xd': x[1], 'xdd': x[2], 'xddd': x[3], 'xdddd': x[4], 'z': z[0], 'zd': z[1],
                'zdd': z[2], 'psi': p0, 'psid': p1, 'psidd': p2, 'S': mp.sqrt(s2), 'xi_d': xi1,
                'xi_dd': xi2, 'l_d': l1, 'Fd': par['m1'] * xi2 + par['m'] * x[2]}
        for q, v in vals.items():
            out[q].append(float(v))
    if not with_cost:
        return out
    # the paper's cost J = int 1/2 (x''^2 + x'''^2 + x''''^2 + z'''^2) dt, 50-digit quadrature
    def integrand(t):
        if direction == 'hopper':
            zd3 = zk * quintic(t / T, 3, T) if t < T else 0
        else:
            zd3 = -zk * (-1) ** 3 * quintic((tc_ - t) / T, 3, T) if t > T else 0
        return (sum((xk * path.d(t, k)) ** 2 for k in (2, 3, 4)) + zd3 ** 2) / 2
    J = mp.quad(integrand, mp.linspace(0, tc_, 2 * int(mp.ceil(tc_)) + 1))
    out['J'] = [float(J)]
    return out


# --------------------------------------------------------------------------------------------
def rel_err(vals, ref):
    scale = max(abs(r) for r in ref) or 1.0
    err = max(abs(v - r) for v, r in zip(vals, ref))
    return err / scale, err, scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--cc', default=os.environ.get('CC', 'gcc'))
    ap.add_argument('--json')
    ap.add_argument('--quick', action='store_true', help='paper example and a sub-sweep only')
    a = ap.parse_args()
    ini = configparser.ConfigParser(inline_comment_prefixes=(';',))
    ini.read(os.path.join(ROOT, 'config', 'crane.ini'))
    par = {k: mp.mpf(ini['bridge'][k]) for k in ('zt', 'm1', 'm', 'g')}

    work = tempfile.mkdtemp(prefix='crane-float-')
    try:
        exe_d = build(a.cc, work, 'double')
        exe_f = build(a.cc, work, 'float')
        dbl, flt = run(exe_d), run(exe_f)
    finally:
        shutil.rmtree(work)

    # 1. the odd 4x4 reference against the paper's 8x8 at 50 digits
    check = []
    for tc in (8, 20, 60, 120):
        odd, raw = OddPath(tc), raw8_path(tc)
        worst = max(abs(odd.d(t, k) - raw(t, k)) for k in range(5)
                    for t in [mp.mpf(tc) * i / 40 for i in range(1, 40)])
        check.append((tc, float(worst)))

    # 2. bridge cases against the 50-digit reference
    pat = re.compile(r'sweep_tc([\d.]+)_xk([\d.]+)_zk(-?[\d.]+)_(hopper|vessel)')
    results = {'double': defaultdict(dict), 'float': defaultdict(dict)}
    failed = {'double': [], 'float': []}
    cases = ['paper'] + sorted(c for c in dbl if c.startswith('sweep_'))
    if a.quick:
        cases = [c for c in cases if c == 'paper' or '_xk9_zk8_' in c]
    for c in cases:
        if c == 'paper':
            tc, xk, zk, x0, z0, d = (float(ini['bridge']['tc']), float(ini['bridge']['xk']),
                                     float(ini['bridge']['zk']), 0.0, 0.0, 'hopper')
        else:
            m = pat.match(c)
            tc, xk, zk, d = float(m.group(1)), float(m.group(2)), float(m.group(3)), m.group(4)
            x0, z0 = 120.0, 3.0
        ran = []
        for real, data in (('double', dbl), ('float', flt)):
            if 'ERROR' in data.get(c, {'ERROR': [(0, 0)]}):
                failed[real].append((c, STATUS.get(int(data.get(c, {'ERROR': [(0, 0)]})['ERROR'][0][0]), '?')))
            else:
                ran.append((real, data))
        if 'ERROR' in dbl[c]:
            continue
        times = [t for t, _ in dbl[c]['x']]
        # the 50-digit quadrature of J takes minutes at tc = 300..600 s: only where float ran too
        ref = reference_bridge(c, tc, xk, zk, x0, z0, d, times, par, with_cost=(len(ran) == 2))
        for real, data in ran:
            for q, rv in ref.items():
                vals = [v for _, v in data[c][q]]
                results[real][c][q] = rel_err(vals, rv)

    # 3. harbour and planning: float against the double build
    hp = {}
    for c in sorted(k for k in dbl if k.startswith(('harbour_', 'plan_'))):
        if list(flt.get(c, {})) == ['ERROR']:
            hp[c] = {'(every quantity)': None}
            continue
        for q in dbl[c]:
            if q == 'ERROR' or q not in flt.get(c, {}):
                hp.setdefault(c, {})[q] = None
                continue
            hp.setdefault(c, {})[q] = rel_err([v for _, v in flt[c][q]], [v for _, v in dbl[c][q]])

    # ---- report
    print('## Single precision: accuracy of a float build of lib/\n')
    print('Odd 4x4 basis vs the paper\'s 8x8 basis, both at 50 digits, max |difference| of the '
          'normalised path and its derivatives 0..4: ' +
          ', '.join(f'tc {tc} s: {e:.1e}' for tc, e in check) + '\n')
    qs = ['x', 'xd', 'xdd', 'xddd', 'xdddd', 'z', 'zd', 'zdd', 'psi', 'psid', 'psidd', 'S',
          'xi_d', 'xi_dd', 'l_d', 'Fd', 'J']
    sweep = [c for c in results['float'] if c != 'paper']
    print('Bridge: phase I + phase II against the 50-digit reference. rel = max|err| / max|ref|.\n')
    print('| quantity | unit | double, paper (rel) | float, paper (rel) | float, paper (abs) '
          '| float, sweep worst (rel) | worst case | float, sweep worst (abs) |')
    print('|---|---|---:|---:|---:|---:|---|---:|')
    summary = {}
    for q in qs:
        dp = results['double']['paper'][q][0]
        fp = results['float']['paper'][q]
        worst_c = max(sweep, key=lambda c: results['float'][c][q][0])
        fw = results['float'][worst_c][q]
        worst_abs = max(results['float'][c][q][1] for c in sweep)
        summary[q] = {'double_paper_rel': dp, 'float_paper_rel': fp[0], 'float_paper_abs': fp[1],
                      'float_sweep_rel': fw[0], 'float_sweep_case': worst_c, 'float_sweep_abs': worst_abs}
        print(f'| {q} | {UNITS[q]} | {dp:.1e} | {fp[0]:.1e} | {fp[1]:.2e} | {fw[0]:.1e} | '
              f'{worst_c.replace("sweep_", "")} | {worst_abs:.2e} |')
    dworst = max(e[0] for c in results['double'] for q, e in results['double'][c].items())
    print(f'\nDouble build, worst over every bridge quantity and case: {dworst:.1e} (rel).')
    for real in ('double', 'float'):
        if failed[real]:
            by = defaultdict(list)
            for c, st in failed[real]:
                m = pat.match(c)
                by[(float(m.group(1)) if m else c, st)].append(c)
            print(f'{real}: {len(failed[real])} sweep cases rejected by the solve: ' +
                  ', '.join(f'tc {k[0]:g} s: {len(v)} ({k[1]})' for k, v in sorted(by.items(), key=str)))
    by_tc = defaultdict(float)
    for c in sweep:
        tc = float(pat.match(c).group(1))
        by_tc[tc] = max(by_tc[tc], max(results['float'][c][q][0] for q in qs if q != 'J'))
    print('\nFloat, worst relative error over all bridge quantities, by tc: ' +
          ', '.join(f'{tc:g} s: {e:.1e}' for tc, e in sorted(by_tc.items())))
    print('\nHarbour crane and planning: float against the double build.\n')
    print('| case | quantity | rel | abs |')
    print('|---|---|---:|---:|')
    for c, qd in hp.items():
        for q, e in qd.items():
            if e is None:
                code = int(flt.get(c, {}).get('ERROR', [(0, 0)])[0][0])
                print(f'| {c} | {q} | float: {STATUS.get(code, "FAILED")} | |')
            else:
                print(f'| {c} | {q} | {e[0]:.1e} | {e[1]:.3g} |')
    print('\nThe float library compiled with -Wdouble-promotion -Werror: 0 double operations.')
    if a.json:
        with open(a.json, 'w', encoding='utf-8') as fh:
            json.dump({'check_4x4_vs_8x8': check, 'bridge': summary,
                       'harbour_plan': {c: {q: (None if e is None else e[:2]) for q, e in qd.items()}
                                        for c, qd in hp.items()},
                       'failed': failed}, fh, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
