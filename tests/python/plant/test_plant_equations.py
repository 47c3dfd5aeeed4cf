"""The closed-form equations of motion against an independent derivation.

Reference: the Lagrangian L = T - V written only from the geometry (positions of the bodies as
functions of q and l; velocities by differentiating those positions numerically), differentiated
numerically with mpmath at 40 digits:  M = d2L/dqd2,
f = Q - (d2L/dqd dq) qd - (d2L/dqd dl) l' - (d2L/dqd dl') l'' + dL/dq.
"""
from __future__ import annotations

import math
import random

import mpmath as mp
import numpy as np
import pytest

from sim_plant.models import BridgeModel, HarbourModel

mp.mp.dps = 40


def bridge_positions(cr, m, q, l):
    xi, psi = q
    return [(cr.m1, (xi, mp.mpf(cr.zt))), (m, (xi - l * mp.sin(psi), cr.zt - l * mp.cos(psi)))], []


def harbour_positions(cr, m, q, l):
    phi, th, psi = q
    B = (-cr.l1 * mp.cos(phi), cr.l1 * mp.sin(phi))
    G1 = (-cr.lc1 * mp.cos(phi), cr.lc1 * mp.sin(phi))
    G2 = (B[0] - cr.lc2 * mp.sin(th), B[1] - cr.lc2 * mp.cos(th))
    C = (B[0] - cr.l2 * mp.sin(th), B[1] - cr.l2 * mp.cos(th))
    P = (C[0] - l * mp.sin(psi), C[1] - l * mp.cos(psi))
    # J_A is about A and contains m1 lc1^2: translational KE of G1 is not added separately;
    # the jib's potential uses G1.
    return [(cr.m2, G2), (m, P)], [(cr.J_A, 0), (cr.J_c2, 1)], cr.m1, G1


def lagrangian_factory(machine, model):
    cr = model.crane

    def L(q, qd, l, ld):
        def pos(eps):
            qq = [q[i] + eps * qd[i] for i in range(len(q))]
            ll = l + eps * ld
            return qq, ll
        if machine == "bridge":
            def bodies(eps):
                qq, ll = pos(eps)
                return bridge_positions(cr, model.m, qq, ll)[0]
            T = mp.mpf(0)
            for i, (mass, _) in enumerate(bodies(0)):
                vx = mp.diff(lambda e: bodies(e)[i][1][0], 0)
                vz = mp.diff(lambda e: bodies(e)[i][1][1], 0)
                T += mass * (vx ** 2 + vz ** 2) / 2
            V = sum(mass * cr.g * p[1] for mass, p in bodies(0))
            return T - V
        def bodies(eps):
            qq, ll = pos(eps)
            return harbour_positions(cr, model.m, qq, ll)
        pts, rots, m1, G1 = bodies(0)
        T = mp.mpf(0)
        for i, (mass, _) in enumerate(pts):
            vx = mp.diff(lambda e: bodies(e)[0][i][1][0], 0)
            vz = mp.diff(lambda e: bodies(e)[0][i][1][1], 0)
            T += mass * (vx ** 2 + vz ** 2) / 2
        for J, idx in rots:
            T += J * qd[idx] ** 2 / 2
        V = sum(mass * cr.g * p[1] for mass, p in pts) + m1 * cr.g * G1[1]
        return T - V
    return L


def reference_M_f(machine, model, q, qd, l, ld, ldd, Q):
    L = lagrangian_factory(machine, model)
    n = len(q)
    args = list(q) + list(qd) + [l, ld]

    def Lv(*a):
        return L(a[:n], a[n:2 * n], a[2 * n], a[2 * n + 1])

    def d(orders):
        return mp.diff(Lv, args, orders)
    M = np.zeros((n, n))
    f = np.zeros(n)
    for i in range(n):
        acc = mp.mpf(Q[i])
        for j in range(n):
            o = [0] * (2 * n + 2)
            o[n + i] += 1
            o[n + j] += 1
            M[i, j] = float(d(o))
            o = [0] * (2 * n + 2)
            o[n + i] += 1
            o[j] += 1
            acc -= d(o) * qd[j]
        o = [0] * (2 * n + 2); o[n + i] += 1; o[2 * n] += 1
        acc -= d(o) * ld
        o = [0] * (2 * n + 2); o[n + i] += 1; o[2 * n + 1] += 1
        acc -= d(o) * ldd
        o = [0] * (2 * n + 2); o[i] += 1
        acc += d(o)
        f[i] = float(acc)
    return M, f


def random_states(machine, k, seed):
    rnd = random.Random(seed)
    for _ in range(k):
        if machine == "bridge":
            q = [rnd.uniform(-5, 15), rnd.uniform(-0.6, 0.6)]
            qd = [rnd.uniform(-3, 3), rnd.uniform(-0.5, 0.5)]
            Q = [rnd.uniform(-6e4, 6e4), 0.0]
        else:
            q = [rnd.uniform(0.2, 1.2), rnd.uniform(-0.5, 1.4), rnd.uniform(-0.6, 0.6)]
            qd = [rnd.uniform(-0.2, 0.2), rnd.uniform(-0.3, 0.3), rnd.uniform(-0.5, 0.5)]
            Q = [rnd.uniform(-1e7, 1e7), rnd.uniform(-3e6, 3e6), 0.0]
        yield q, qd, rnd.uniform(5, 30), rnd.uniform(-2, 2), rnd.uniform(-1, 1), Q


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_mass_matrix_and_forces_match_numerical_lagrangian(machine, bridge, harbour):
    p = bridge if machine == "bridge" else harbour
    model = (BridgeModel if machine == "bridge" else HarbourModel)(p.crane, p.mass * 0.7)
    for q, qd, l, ld, ldd, Q in random_states(machine, 3, 11):
        M_ref, f_ref = reference_M_f(machine, model, [mp.mpf(v) for v in q], [mp.mpf(v) for v in qd],
                                     mp.mpf(l), mp.mpf(ld), mp.mpf(ldd), Q)
        M = model.mass_matrix(q, l)
        f = model.forces(q, qd, l, ld, ldd, np.array(Q))
        scale_M = np.abs(M_ref).max()
        scale_f = max(np.abs(f_ref).max(), 1.0)
        assert np.abs(M - M_ref).max() <= 1e-12 * scale_M, (M, M_ref)
        assert np.abs(f - f_ref).max() <= 1e-11 * scale_f, (f, f_ref)


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_wind_is_virtual_work_of_a_horizontal_payload_force(machine, bridge, harbour):
    """Q_wind = F_w * dP_x/dq, with dP_x/dq by central differences of the payload position."""
    p = bridge if machine == "bridge" else harbour
    model = (BridgeModel if machine == "bridge" else HarbourModel)(p.crane, p.mass)
    for q, qd, l, ld, ldd, Q in random_states(machine, 3, 5):
        Fw = 3.7e3
        df = model.forces(q, qd, l, ld, ldd, np.array(Q), Fw) - model.forces(q, qd, l, ld, ldd, np.array(Q))
        h = 1e-6
        for i in range(len(q)):
            qp, qm = list(q), list(q)
            qp[i] += h
            qm[i] -= h
            dPx = (model.payload(qp, l)[0] - model.payload(qm, l)[0]) / (2 * h)
            assert df[i] == pytest.approx(Fw * dPx, rel=1e-7, abs=1e-6)


def test_bridge_trolley_equation_is_paper_1b_with_rope_force(bridge):
    """m1 xi'' = F_d - F sin(psi) with F the rope force from the payload's own equation."""
    model = BridgeModel(bridge.crane, bridge.mass)
    m, g = model.m, bridge.crane.g
    for q, qd, l, ld, ldd, Q in random_states("bridge", 5, 3):
        qdd = np.linalg.solve(model.mass_matrix(q, l), model.forces(q, qd, l, ld, ldd, np.array(Q)))
        ax, az = model.payload_acceleration(q, qd, qdd, l, ld, ldd)
        psi = q[1]
        # payload: m a = F (sin psi, cos psi) + (0, -m g): both components give the same F
        F1 = m * ax / math.sin(psi)
        F2 = m * (az + g) / math.cos(psi)
        assert F1 == pytest.approx(F2, rel=1e-9)
        assert bridge.crane.m1 * qdd[0] == pytest.approx(Q[0] - F2 * math.sin(psi), rel=1e-9, abs=1e-6)


def test_harbour_jib_lever_rows_are_corrected_eq_1a(harbour):
    """Full model accelerations satisfy the paper's two-link form with the rope force F = m S:
        (J_A + m2 l1^2) phi'' - m2 l1 lc2 sin(phi-th) th'' + m2 l1 lc2 cos(phi-th) th'^2
            = M_A - m1 g lc1 cos phi - m2 g l1 cos phi - F l1 cos(psi - phi)
        -m2 l1 lc2 sin(phi-th) phi'' + (J_c2 + m2 lc2^2) th'' - m2 l1 lc2 cos(phi-th) phi'^2
            = M_B - m2 g lc2 sin th + F l2 sin(psi - th)
    and NOT the OCR'd variants (sin(phi - th) phi'^2, + m2 g lc2 sin th)."""
    cr = harbour.crane
    model = HarbourModel(cr, harbour.mass)
    m, g = model.m, cr.g
    for q, qd, l, ld, ldd, Q in random_states("harbour", 5, 8):
        qdd = np.linalg.solve(model.mass_matrix(q, l), model.forces(q, qd, l, ld, ldd, np.array(Q)))
        ax, az = model.payload_acceleration(q, qd, qdd, l, ld, ldd)
        phi, th, psi = q
        # the rope force is along the rope: no payload acceleration across it (beyond gravity)
        assert ax * math.cos(psi) - (az + g) * math.sin(psi) == pytest.approx(0.0, abs=1e-9)
        F = m * (ax * math.sin(psi) + (az + g) * math.cos(psi))   # signed F = m S
        k = cr.m2 * cr.l1 * cr.lc2
        lhs1 = (cr.J_A + cr.m2 * cr.l1 ** 2) * qdd[0] - k * math.sin(phi - th) * qdd[1] \
            + k * math.cos(phi - th) * qd[1] ** 2
        rhs1 = Q[0] - cr.m1 * g * cr.lc1 * math.cos(phi) - cr.m2 * g * cr.l1 * math.cos(phi) \
            - F * cr.l1 * math.cos(psi - phi)
        lhs2 = -k * math.sin(phi - th) * qdd[0] + (cr.J_c2 + cr.m2 * cr.lc2 ** 2) * qdd[1] \
            - k * math.cos(phi - th) * qd[0] ** 2
        rhs2 = Q[1] - cr.m2 * g * cr.lc2 * math.sin(th) + F * cr.l2 * math.sin(psi - th)
        assert lhs1 == pytest.approx(rhs1, rel=1e-9, abs=1e-3)
        assert lhs2 == pytest.approx(rhs2, rel=1e-9, abs=1e-3)
        # the OCR'd theta row is violated by a clear margin at these states
        ocr2 = -k * math.sin(phi - th) * qdd[0] + (cr.J_c2 + cr.m2 * cr.lc2 ** 2) * qdd[1] \
            - k * math.sin(phi - th) * qd[0] ** 2 - (Q[1] + cr.m2 * g * cr.lc2 * math.sin(th)
                                                    + F * cr.l2 * math.sin(psi - th))
        assert abs(ocr2) > 1e3
