#!/usr/bin/env python3
"""Condition numbers of the phase-I boundary-value systems, and what pivoting buys on the raw 8x8.

    .venv/bin/python bench/condition_numbers.py            # prints the Markdown tables of docs/NUMERICS.md

Systems (2-norm condition numbers, numpy.linalg.cond, float64 matrices):
  raw 8x8      the paper's basis e^{+-at} cos(t/2), e^{+-at} sin(t/2), t^3, t^2, t, 1; rows d^k/dt^k
               (k = 0..3) at t = 0 and t = tc.
  shifted 8x8  the same solution space written as e^{a(t - tc)} cos(t/2), e^{-at} cos(t/2),
               e^{a(t - tc)} sin(t/2), e^{-at} sin(t/2), u^3, u^2, u, 1 with u = t/tc; rows are the
               derivatives in u (tc^k d^k/dt^k), k = 0..3, at u = 0 and u = 1.
  odd 4x4      the library's system (lib/src/trajectory.c): columns sigma, sigma^3,
               Re/Im-split sinh(r s)/cosh(aT), sigma = s/T, s = t - tc/2, T = tc/2; rows T^k d^k/ds^k at
               s = T, k = 0..3.
Gaussian elimination: the raw 8x8 (xk = 1) solved in float64 by plain elimination in the natural row
order without pivoting and with partial pivoting, against a 50-digit mpmath solve; reported as the
relative error of the coefficient vector (inf-norm) and of the resulting path max |x(t) - x_ref(t)|/xk.
"""
from __future__ import annotations

import argparse
import math

import mpmath as mp
import numpy as np

A = math.sqrt(3.0) / 2.0
RHO = complex(A, 0.5)      # e^{at} (cos + i sin)(t/2) = e^{rho t}
SIG = complex(-A, 0.5)     # e^{-at} (cos + i sin)(t/2) = e^{sig t}
TCS = (5.0, 10.0, 20.0, 30.0, 60.0, 120.0)


def _ff(n, k):
    """falling factorial n (n-1) ... (n-k+1)"""
    return math.prod(range(n - k + 1, n + 1)) if k <= n else 0


def raw_row(t, k):
    e1, e2 = np.exp(RHO * t) * RHO**k, np.exp(SIG * t) * SIG**k
    return [e1.real, e2.real, e1.imag, e2.imag] + [_ff(p, k) * t ** (p - k) if k <= p else 0.0 for p in (3, 2, 1, 0)]


def raw_matrix(tc):
    return np.array([raw_row(0.0, k) for k in range(4)] + [raw_row(tc, k) for k in range(4)])


def shifted_row(u, k, tc):
    t = u * tc
    e1 = np.exp(RHO * (t - tc)) * (RHO * tc) ** k   # d^k/du^k of e^{rho (t - tc)}
    e2 = np.exp(SIG * t) * (SIG * tc) ** k
    return [e1.real, e2.real, e1.imag, e2.imag] + [_ff(p, k) * u ** (p - k) if k <= p else 0.0 for p in (3, 2, 1, 0)]


def shifted_matrix(tc):
    return np.array([shifted_row(0.0, k, tc) for k in range(4)] + [shifted_row(1.0, k, tc) for k in range(4)])


def odd_matrix(tc):
    """Rows exactly as lib/src/trajectory.c builds them."""
    T = 0.5 * tc
    e2aT = math.exp(-2.0 * A * T)
    ep, em, kk = 1.0, e2aT, 1.0 / (1.0 + e2aT)     # e^{a(s - T)} at s = T is 1
    sh, ch = (ep - em) * kk, (ep + em) * kk
    c, s = math.cos(0.5 * T), math.sin(0.5 * T)
    sh_re, sh_im, ch_re, ch_im = sh * c, ch * s, ch * c, sh * s
    rot = [complex(math.cos(k * math.pi / 6), math.sin(k * math.pi / 6)) for k in range(4)]
    rows = []
    for k in range(4):
        z = complex(sh_re, sh_im) if k % 2 == 0 else complex(ch_re, ch_im)
        w = rot[k] * z
        rows.append([[1, 1, 0, 0][k], [1, 3, 6, 6][k], T**k * w.real, -(T**k) * w.imag])
    return np.array(rows)


def gauss(a, b, pivot):
    a, b = a.astype(float).copy(), b.astype(float).copy()
    n = len(b)
    for col in range(n):
        if pivot:
            p = col + int(np.argmax(np.abs(a[col:, col])))
            a[[col, p]], b[[col, p]] = a[[p, col]], b[[p, col]]
        for r in range(col + 1, n):
            f = a[r, col] / a[col, col]
            a[r, col:] -= f * a[col, col:]
            b[r] -= f * b[col]
    x = np.zeros(n)
    for col in range(n - 1, -1, -1):
        x[col] = (b[col] - a[col, col + 1:] @ x[col + 1:]) / a[col, col]
    return x


def mp_reference(tc, dps=50):
    with mp.workdps(dps):
        a = mp.sqrt(3) / 2
        rho, sig = mp.mpc(a, 0.5), mp.mpc(-a, 0.5)

        def row(t, k):
            e1, e2 = mp.exp(rho * t) * rho**k, mp.exp(sig * t) * sig**k
            return [e1.real, e2.real, e1.imag, e2.imag] + [_ff(p, k) * t ** (p - k) if k <= p else 0 for p in (3, 2, 1, 0)]

        tcm = mp.mpf(tc)
        m = mp.matrix([row(mp.mpf(0), k) for k in range(4)] + [row(tcm, k) for k in range(4)])
        c = mp.lu_solve(m, mp.matrix([0, 0, 0, 0, 1, 0, 0, 0]))
        ts = [tcm * j / 200 for j in range(201)]
        path = [mp.fsum(ci * ri for ci, ri in zip(c, row(t, 0))) for t in ts]
        return [c[i] for i in range(8)], ts, path


def elimination_loss(tc):
    coef, ts, path = mp_reference(tc)
    m, b = raw_matrix(tc), np.array([0, 0, 0, 0, 1.0, 0, 0, 0])
    out = {}
    cref = np.array([float(c) for c in coef])
    for name, pivot in (("none", False), ("partial", True)):
        with np.errstate(all="ignore"):  # no pivoting overflows to inf/nan at large tc: that is the result
            x = gauss(m, b, pivot)
        cerr = max(abs(mp.mpf(float(x[i])) - coef[i]) for i in range(8)) / max(abs(c) for c in coef)
        perr = max(abs(mp.fsum(mp.mpf(float(xi)) * mp.mpf(float(ri)) for xi, ri in zip(x, raw_row(float(t), 0))) - p)
                   for t, p in zip(ts, path))
        # the path evaluated from the exact coefficients in float64 (the floor of the evaluation)
        floor = max(abs(mp.fsum(mp.mpf(float(ci)) * mp.mpf(float(ri)) for ci, ri in zip(cref, raw_row(float(t), 0))) - p)
                    for t, p in zip(ts, path))
        out[name] = (float(cerr), float(perr), float(floor))
    return out


def digits(err):
    if not math.isfinite(err):
        return float("nan")  # the elimination overflowed: no correct digits
    return -math.log10(err) if err > 0 else float("inf")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.parse_args()
    print("| tc [s] | e^{a tc} | cond raw 8x8 | cond shifted+scaled 8x8 | cond odd 4x4 (library) |")
    print("|---:|---:|---:|---:|---:|")
    for tc in TCS:
        print(f"| {tc:g} | {math.exp(A * tc):.2e} | {np.linalg.cond(raw_matrix(tc)):.2e} | "
              f"{np.linalg.cond(shifted_matrix(tc)):.2e} | {np.linalg.cond(odd_matrix(tc)):.2e} |")
    print()
    print("| tc [s] | elimination | coefficient rel. error | digits | path error max abs(x - x_ref)/xk | digits |")
    print("|---:|---|---:|---:|---:|---:|")
    for tc in (20.0, 30.0, 60.0, 120.0):
        res = elimination_loss(tc)
        for name in ("none", "partial"):
            cerr, perr, _ = res[name]
            print(f"| {tc:g} | {'no pivoting' if name == 'none' else 'partial pivoting'} | {cerr:.1e} | "
                  f"{digits(cerr):.1f} | {perr:.1e} | {digits(perr):.1f} |")
        print(f"| {tc:g} | exact coefficients rounded to float64 | - | - | {res['none'][2]:.1e} | "
              f"{digits(res['none'][2]):.1f} |")


if __name__ == "__main__":
    main()
