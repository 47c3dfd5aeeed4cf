"""What the planner's 50-digit references share (test_planner_mpmath, _smooth, _lift, _shape).

Each reference differs in its horizontal basis (the paper's 8x8, the smooth 10x10) and in how it
solves its vertical programme; what is the same is written here once: the polynomial derivative,
the vertical programme evaluated on its window with one-sided limits at the joints, the payload
quantities of eq. 2 from the path's derivatives, the error scales, and the open-loop run of the ideal
non-linear plant over a plan's smooth pieces.
"""
from __future__ import annotations

import math

import mpmath as mp
import numpy as np
from scipy.integrate import solve_ivp

from test_planner_nonlinear import Piecewise, rhs_factory, RTOL, ATOL, SETTLE  # noqa: E402

G = 9.81
QUANTITIES = ["x", "xd", "xdd", "xddd", "xdddd", "z", "zd", "zdd", "zddd", "zdddd", "psi", "psid", "psidd", "S", "Sd"]


def poly_derivative(power: int, k: int, t):
    """d^k/dt^k t^power."""
    if k > power:
        return mp.mpf(0)
    return mp.mpf(math.factorial(power) // math.factorial(power - k)) * t ** (power - k)


def vertical(ref, t, k, side="right"):
    """k-th derivative of the vertical reference: ref.zcoef's polynomial on [ref.z_start, ref.z_end)
    (side = "right") or (z_start, z_end] ("left"), at rest before and after; absolute for k = 0."""
    t = mp.mpf(t)
    inside = (ref.z_start <= t < ref.z_end) if side == "right" else (ref.z_start < t <= ref.z_end)
    if inside:
        v = mp.fsum(ref.zcoef[p] * poly_derivative(p, k, t - ref.z_start) for p in range(len(ref.zcoef)))
    elif k == 0:
        v = ref.zk if t >= ref.z_end else mp.mpf(0)
    else:
        v = mp.mpf(0)
    return v + ref.z0 if k == 0 else v


def payload_state(xs, zs, g):
    """The compared quantities from x, z and their derivatives 0..4: psi and S from eq. 2."""
    X, X1, X2 = xs[2], xs[3], xs[4]
    Z, Z1, Z2 = zs[2] + g, zs[3], zs[4]
    s2 = X * X + Z * Z
    num = X1 * Z - X * Z1            # s2 * psi'
    dots = X * X1 + Z * Z1           # S S'
    S = mp.sqrt(s2)
    return dict(zip(QUANTITIES, list(xs) + list(zs) + [mp.atan2(X, Z), num / s2,
                                                       (X2 * Z - X * Z2) / s2 - 2 * num * dots / (s2 * s2), S,
                                                       dots / S]))


def scales(ref, extra=(), n=121):
    """max |q| per quantity on an n-point grid of [0, tc] plus the times `extra` (the joints), both
    one-sided limits at each (15 digits are plenty for a scale); x and z by the displacement."""
    ts = list(np.linspace(0.0, float(ref.tc), n)) + list(extra)
    out = dict.fromkeys(QUANTITIES, 0.0)
    with mp.workdps(20):
        for t in ts:
            for side in ("right", "left"):
                for q, v in ref.state(t, side).items():
                    out[q] = max(out[q], abs(float(v)))
    out["x"], out["z"] = abs(float(ref.xk)), abs(float(ref.zk))
    return out


def integrate(csv, m1, m, joints, tc):
    """The ideal non-linear trolley-pendulum driven open loop by crane-plan's F_d and hoist rows: one
    smooth spline piece between consecutive joints inside (0, tc) (a piece's last row is extrapolated
    to its joint, which is a tick), then SETTLE s at rest; the DOP853 solutions in order."""
    t = csv["t"]
    cols = ["Fd", "l", "ld", "ldd"]
    edges = [0.0] + sorted(j for j in joints if 0.0 < j < tc) + [tc]
    idx = [int(np.searchsorted(t, e)) for e in edges]
    assert all(t[i] == e for i, e in zip(idx, edges))
    pieces_in = []
    for a, b, ia, ib in zip(edges[:-1], edges[1:], idx[:-1], idx[1:]):
        if b < tc:
            pieces_in.append((a, b, Piecewise(t[ia:ib], [csv[c][ia:ib] for c in cols], extrapolate_to=b)))
        else:
            pieces_in.append((a, b, Piecewise(t[ia:], [csv[c][ia:] for c in cols])))
    l_end = csv["l"][-1]
    pieces_in.append((tc, tc + SETTLE, lambda _t: (0.0, l_end, 0.0, 0.0)))
    y = [csv["xi"][0], 0.0, 0.0, 0.0]
    out = []
    for a, b, f in pieces_in:
        sol = solve_ivp(rhs_factory(m1, m, G, f), (a, b), y, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
        assert sol.success, sol.message
        out.append(sol)
        y = sol.y[:, -1]
    return out
