"""Non-linear equations of motion of the two machines (no small-angle simplification).

Frame xOz, origin O at the start point, x towards the hopper, z up.  psi > 0 when the suspension
point leads the payload: the payload is at (s_x - l sin psi, s_z - l cos psi) for a suspension point
s.  The rope length l(t) is a prescribed coordinate (the hoist drive sets it; l, l', l'' come from
the hoist state), the rope tension is the constraint force.  Both models are written as

    M(q, l) q'' = f(q, q', l, l', l'', Q)

with Q the applied generalised forces (drives, friction, brakes, wind).  Derived by Lagrange
(T - V with l prescribed), see sim_plant/README.md for the derivation; the tests check them
against an independent numerical Lagrangian (mpmath), energy conservation, the pendulum period and
the library-style inverse dynamics.

Variable payload mass (the grab cycle, ``grab.py``; every function takes an optional ``m``, None =
the constant ``self.m``).  The payload P is a body of mass m(t) whose mass changes by cargo leaving
(discharge) or entering (digging) with velocity u.  Over dt, with F the forces on P (rope,
gravity, wind):  (m + dm)(v + dv) - dm u = m v + F dt, so  m v' = F + m' (u - v).
* Discharge: the cargo falls out of the opening grab with the grab's own velocity, u = v: no
  thrust, m(t) v' = F.  The remaining body's velocity is continuous through the mass change, and
  the momentum of remaining body + outflow (the outflow keeps what it carried away, -m' v dt) is
  changed by the external forces only.  In Lagrange's form this means: M(q, l; m(t)) q'' =
  f(q, q', l, l', l''; m(t)), the equations above with the instantaneous mass and WITHOUT the
  d/dt(m) dT_P/dq' term (that term would be u = 0, cargo leaving at rest, a thrust -m' v).  What
  changes with m: every payload entry of M (bridge: m1 + m, -m l cos psi, m l^2; harbour:
  (m2 + m) l1^2, k2 = m2 lc2 + m l2, the m l1 l, m l2 l, m l^2 couplings) and of f (the rope-length
  terms m l'', m l' psi', gravity m g); the rope force m (a_P - g - F_w / m) . e_rope follows
  m(t) at once (no step, since m(t) is continuous).  Energy E = T + V of crane + remaining
  payload: dE/dt = Q . q' + m' (|v_P|^2 / 2 + g z_P), the drive power plus what the outflow
  carries away (plus the hoist's power on the rope).
* Digging: the cargo comes from the pile at rest, u = 0: an extra force -m' v_P on the payload,
  generalised J_P^T (-m' v_P) (``payload_force``); zero while the grab hangs at rest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import BridgeCrane, HarbourCrane


@dataclass(frozen=True)
class BridgeModel:
    """Unloading bridge.  q = (xi, psi).

    Trolley xi on the rail at height zt, payload P = (xi - l sin psi, zt - l cos psi).

      (m1 + m) xi'' - m l cos(psi) psi'' = Q_xi + m (l'' sin psi + 2 l' psi' cos psi - l psi'^2 sin psi)
      -m l cos(psi) xi'' + m l^2 psi''  = Q_psi - 2 m l l' psi' - m g l sin psi

    The first row is m1 xi'' + m x_P'' = Q_xi, i.e. the library's feed-forward F_d = m1 xi'' + m x''.
    Dividing the second by m l: l psi'' - xi'' cos psi + 2 l' psi' + g sin psi = Q_psi / (m l).
    Wind F_w on the payload (horizontal): Q_xi += F_w, Q_psi += -F_w l cos psi.
    """
    crane: BridgeCrane
    m: float                     # true payload mass [kg]

    n_q = 2
    coords = ("xi", "psi")

    def mass_rows(self, q, l, m=None):
        """M(q, l) as nested tuples of floats (the integrator's hot path: no numpy on 2x2).
        m: the payload mass now (grab cycle, see the module doc); None: the constant self.m."""
        m, m1 = self.m if m is None else m, self.crane.m1
        c = math.cos(q[1])
        return ((m1 + m, -m * l * c), (-m * l * c, m * l * l))

    def force_list(self, q, qd, l, ld, ldd, Q, f_wind=0.0, m=None):
        """Right-hand side f (applied + velocity + gravity terms) of M q'' = f, as a list."""
        m, g = self.m if m is None else m, self.crane.g
        s, c = math.sin(q[1]), math.cos(q[1])
        psid = qd[1]
        f0 = Q[0] + f_wind + m * (ldd * s + 2.0 * ld * psid * c - l * psid * psid * s)
        f1 = Q[1] - f_wind * l * c - 2.0 * m * l * ld * psid - m * g * l * s
        return [f0, f1]

    def mass_matrix(self, q, l):
        return np.array(self.mass_rows(q, l))

    def forces(self, q, qd, l, ld, ldd, Q, f_wind=0.0):
        return np.array(self.force_list(q, qd, l, ld, ldd, Q, f_wind))

    def payload_force(self, q, l, fx, fz):
        """Generalised forces J_P^T (fx, fz) of a force (fx, fz) on the payload (J_P = dP/dq)."""
        s, c = math.sin(q[1]), math.cos(q[1])
        return [fx, -l * c * fx + l * s * fz]

    def suspension(self, q, l):
        """The rope's suspension point (trolley sheave)."""
        return (q[0], self.crane.zt)

    # --- kinematics and invariants --------------------------------------------------------------
    def payload(self, q, l):
        return (q[0] - l * math.sin(q[1]), self.crane.zt - l * math.cos(q[1]))

    def payload_velocity(self, q, qd, l, ld):
        s, c = math.sin(q[1]), math.cos(q[1])
        return (qd[0] - ld * s - l * qd[1] * c, -ld * c + l * qd[1] * s)

    def payload_acceleration(self, q, qd, qdd, l, ld, ldd):
        s, c = math.sin(q[1]), math.cos(q[1])
        psid, psidd = qd[1], qdd[1]
        ax = qdd[0] - ldd * s - 2.0 * ld * psid * c - l * psidd * c + l * psid * psid * s
        az = -ldd * c + 2.0 * ld * psid * s + l * psidd * s + l * psid * psid * c
        return (ax, az)

    def energy(self, q, qd, l, ld, m=None):
        m = self.m if m is None else m
        vx, vz = self.payload_velocity(q, qd, l, ld)
        T = 0.5 * self.crane.m1 * qd[0] ** 2 + 0.5 * m * (vx * vx + vz * vz)
        V = m * self.crane.g * self.payload(q, l)[1]
        return T + V

    def static_forces(self, q, l, m=None):
        """Generalised drive forces that hold the machine at rest in pose q (psi = 0): none."""
        return np.zeros(2)


@dataclass(frozen=True)
class HarbourModel:
    """Level-luffing harbour crane (eq. 1a + rope pendulum).  q = (phi, theta, psi).

    A pivot; B = A + l1 (-cos phi, sin phi); C = B + l2 (-sin th, -cos th);
    P = C + l (-sin psi, -cos psi).  Jib: m1, lc1, J_A about A.  Lever: m2, lc2, J_c2 about its CG.
    Counterweight m_cw at A + l_cw (cos phi, -sin phi) (the jib's tail).  J_jib = J_A (or the
    tapered-jib value) + m_cw l_cw^2; the jib body's moment is m1 lc1 - m_cw l_cw (read that for
    m1 lc1 below).  Closed form, with k2 = m2 lc2 + m l2, d = phi - th:

      M11 = J_jib + (m2 + m) l1^2      M12 = -k2 l1 sin d           M13 = m l1 l sin(psi - phi)
      M22 = J_c2 + m2 lc2^2 + m l2^2 M23 = m l2 l cos(th - psi)   M33 = m l^2

      f_phi = M_A - (m1 lc1 + (m2 + m) l1) g cos phi - k2 l1 cos(d) th'^2
              - m l1 [l psi'^2 cos(phi - psi) + 2 l' psi' sin(psi - phi) - l'' cos(phi - psi)]
              + F_w l1 sin phi
      f_th  = M_B - k2 g sin th + k2 l1 cos(d) phi'^2
              - m l2 [-l psi'^2 sin(psi - th) + 2 l' psi' cos(th - psi) + l'' sin(psi - th)]
              - F_w l2 cos th
      f_psi = -m g l sin psi - m l [-l1 phi'^2 cos(phi - psi) - l2 th'^2 sin(th - psi) + 2 l' psi']
              - F_w l cos psi

    Eliminating the payload with the rope force F gives the paper's form of eq. (1a):
      (J_A + m2 l1^2) phi'' - m2 l1 lc2 sin(d) th'' + m2 l1 lc2 cos(d) th'^2
          = M_A - m1 g lc1 cos phi - m2 g l1 cos phi - F l1 cos(psi - phi)
      -m2 l1 lc2 sin(d) phi'' + (J_c2 + m2 lc2^2) th'' - m2 l1 lc2 cos(d) phi'^2
          = M_B - m2 g lc2 sin th + F l2 sin(psi - th)
    (the OCR'd paper prints sin(d) phi'^2 and +m2 g lc2 sin th in the second row; both are wrong.)
    """
    crane: HarbourCrane
    m: float

    n_q = 3
    coords = ("phi", "theta", "psi")

    def mass_rows(self, q, l, m=None):
        """M(q, l) as nested tuples of floats (the integrator's hot path: no numpy on 3x3)."""
        cr, m = self.crane, self.m if m is None else m
        phi, th, psi = q
        k2 = cr.m2 * cr.lc2 + m * cr.l2
        M12 = -k2 * cr.l1 * math.sin(phi - th)
        M13 = m * cr.l1 * l * math.sin(psi - phi)
        M23 = m * cr.l2 * l * math.cos(th - psi)
        return (
            (cr.J_jib + (cr.m2 + m) * cr.l1 ** 2, M12, M13),
            (M12, cr.J_c2 + cr.m2 * cr.lc2 ** 2 + m * cr.l2 ** 2, M23),
            (M13, M23, m * l * l))

    def mass_matrix(self, q, l):
        return np.array(self.mass_rows(q, l))

    def forces(self, q, qd, l, ld, ldd, Q, f_wind=0.0):
        return np.array(self.force_list(q, qd, l, ld, ldd, Q, f_wind))

    def force_list(self, q, qd, l, ld, ldd, Q, f_wind=0.0, m=None):
        cr, m, g = self.crane, self.m if m is None else m, self.crane.g
        phi, th, psi = q
        phid, thd, psid = qd
        l1, l2 = cr.l1, cr.l2
        k2 = cr.m2 * cr.lc2 + m * l2
        cd = math.cos(phi - th)
        c_pp, s_pp = math.cos(phi - psi), math.sin(psi - phi)   # cos(phi-psi), sin(psi-phi)
        s_pt, c_tp = math.sin(psi - th), math.cos(th - psi)     # sin(psi-th), cos(th-psi)
        f_phi = (Q[0] - (cr.jib_moment + (cr.m2 + m) * l1) * g * math.cos(phi)
                 - k2 * l1 * cd * thd * thd
                 - m * l1 * (l * psid * psid * c_pp + 2.0 * ld * psid * s_pp - ldd * c_pp)
                 + f_wind * l1 * math.sin(phi))
        f_th = (Q[1] - k2 * g * math.sin(th) + k2 * l1 * cd * phid * phid
                - m * l2 * (-l * psid * psid * s_pt + 2.0 * ld * psid * c_tp + ldd * s_pt)
                - f_wind * l2 * math.cos(th))
        f_psi = (Q[2] - m * g * l * math.sin(psi)
                 - m * l * (-l1 * phid * phid * c_pp + l2 * thd * thd * s_pt + 2.0 * ld * psid)
                 - f_wind * l * math.cos(psi))
        return [f_phi, f_th, f_psi]

    # --- kinematics and invariants (O frame) ---------------------------------------------------
    def points(self, q, l):
        cr = self.crane
        phi, th, psi = q
        ax, az = cr.pivot
        bx, bz = ax - cr.l1 * math.cos(phi), az + cr.l1 * math.sin(phi)
        cx, cz = bx - cr.l2 * math.sin(th), bz - cr.l2 * math.cos(th)
        px, pz = cx - l * math.sin(psi), cz - l * math.cos(psi)
        return {"A": (ax, az), "B": (bx, bz), "C": (cx, cz), "P": (px, pz)}

    def payload(self, q, l):
        return self.points(q, l)["P"]

    def suspension(self, q, l):
        """The rope's suspension point (the sheave C at the lever tip)."""
        return self.points(q, l)["C"]

    def payload_force(self, q, l, fx, fz):
        """Generalised forces J_P^T (fx, fz) of a force (fx, fz) on the payload (J_P = dP/dq)."""
        cr = self.crane
        phi, th, psi = q
        return [cr.l1 * (math.sin(phi) * fx + math.cos(phi) * fz),
                cr.l2 * (-math.cos(th) * fx + math.sin(th) * fz),
                l * (-math.cos(psi) * fx + math.sin(psi) * fz)]

    def _vel(self, q, qd, l, ld):
        cr = self.crane
        phi, th, psi = q
        phid, thd, psid = qd
        vB = (cr.l1 * phid * math.sin(phi), cr.l1 * phid * math.cos(phi))
        vG2 = (vB[0] - cr.lc2 * thd * math.cos(th), vB[1] + cr.lc2 * thd * math.sin(th))
        vC = (vB[0] - cr.l2 * thd * math.cos(th), vB[1] + cr.l2 * thd * math.sin(th))
        vP = (vC[0] - ld * math.sin(psi) - l * psid * math.cos(psi),
              vC[1] - ld * math.cos(psi) + l * psid * math.sin(psi))
        return vG2, vP

    def payload_velocity(self, q, qd, l, ld):
        return self._vel(q, qd, l, ld)[1]

    def payload_acceleration(self, q, qd, qdd, l, ld, ldd):
        cr = self.crane
        phi, th, psi = q
        phid, thd, psid = qd
        phidd, thdd, psidd = qdd
        sf, cf, st, ct, sp, cp = (math.sin(phi), math.cos(phi), math.sin(th), math.cos(th),
                                  math.sin(psi), math.cos(psi))
        ax = (cr.l1 * (phidd * sf + phid * phid * cf) - cr.l2 * (thdd * ct - thd * thd * st)
              - ldd * sp - 2.0 * ld * psid * cp - l * (psidd * cp - psid * psid * sp))
        az = (cr.l1 * (phidd * cf - phid * phid * sf) + cr.l2 * (thdd * st + thd * thd * ct)
              - ldd * cp + 2.0 * ld * psid * sp + l * (psidd * sp + psid * psid * cp))
        return (ax, az)

    def energy(self, q, qd, l, ld, m=None):
        cr, m = self.crane, self.m if m is None else m
        phi, th, psi = q
        vG2, vP = self._vel(q, qd, l, ld)
        T = (0.5 * cr.J_jib * qd[0] ** 2 + 0.5 * cr.m2 * (vG2[0] ** 2 + vG2[1] ** 2)
             + 0.5 * cr.J_c2 * qd[1] ** 2 + 0.5 * m * (vP[0] ** 2 + vP[1] ** 2))
        zG1 = cr.lc1 * math.sin(phi)
        zCW = -cr.l_cw * math.sin(phi)   # the counterweight, beyond A on the jib line
        zG2 = cr.l1 * math.sin(phi) - cr.lc2 * math.cos(th)
        zP = cr.l1 * math.sin(phi) - cr.l2 * math.cos(th) - l * math.cos(psi)
        V = cr.g * (cr.m1 * zG1 + cr.m_cw * zCW + cr.m2 * zG2 + m * zP)
        return T + V

    def static_forces(self, q, l, m=None):
        """Drive torques (M_A, M_B, 0) that hold the crane at rest in pose (phi, theta, psi = 0)."""
        cr, m = self.crane, self.m if m is None else m
        MA = (cr.jib_moment + (cr.m2 + m) * cr.l1) * cr.g * math.cos(q[0])
        MB = (cr.m2 * cr.lc2 + m * cr.l2) * cr.g * math.sin(q[1])
        return np.array([MA, MB, 0.0])

    def inverse_kinematics(self, cx, cz):
        """(phi, theta) that put the sheave C at (cx, cz) in the O frame, jib-up branch (B above
        the line A-C, lever hanging from B).  Raises ValueError if unreachable or singular."""
        cr = self.crane
        ax, az = cr.pivot
        dx, dz = cx - ax, cz - az
        d = math.hypot(dx, dz)
        if not (abs(cr.l1 - cr.l2) < d < cr.l1 + cr.l2):
            raise ValueError(f"sheave position ({cx}, {cz}) unreachable: |AC| = {d:.3f} m not in "
                             f"({abs(cr.l1 - cr.l2)}, {cr.l1 + cr.l2}) m")
        # B: intersection of circle(A, l1) and circle(C, l2)
        a_ = (cr.l1 ** 2 - cr.l2 ** 2 + d * d) / (2.0 * d)
        h = math.sqrt(max(cr.l1 ** 2 - a_ * a_, 0.0))
        mx, mz = ax + a_ * dx / d, az + a_ * dz / d
        cands = [(mx - h * dz / d, mz + h * dx / d), (mx + h * dz / d, mz - h * dx / d)]
        bx, bz = max(cands, key=lambda p: p[1])
        phi = math.atan2(bz - az, -(bx - ax))
        th = math.atan2(-(cx - bx), -(cz - bz))
        if abs(math.cos(phi - th)) < cr.min_cos_gamma:
            raise ValueError(f"pose singular: |cos(phi - theta)| = {abs(math.cos(phi - th)):.4f} "
                             f"< min_cos_gamma = {cr.min_cos_gamma}")
        return phi, th


def make_model(params):
    if params.machine == "bridge":
        return BridgeModel(params.crane, params.mass)
    return HarbourModel(params.crane, params.mass)
