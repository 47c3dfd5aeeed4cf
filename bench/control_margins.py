#!/usr/bin/env python3
"""Stability margins of the runtime's tracking feedback (docs/CONTROL.md, runtime/src/feedback.c).

Re-derives, independently of the C code (numpy/scipy only), the model, the LQR gains and the
Kalman gains of the bridge loop from config/runtime.ini ([control]) and config/crane.ini ([bridge]):

  linearised trolley-pendulum about the reference at rope length l (small psi, l' neglected)
      m1 xi'' = F - m g psi            (from (m1+m) xi'' - m l psi'' = F and l psi'' - xi'' + g psi = 0)
      l psi'' = xi'' - g psi
  states x = [e_xi, e_xi', e_psi, e_psi'], input u = dF / F_s (F_s = drive_force limit)
  exact ZOH at the period T and one cycle of latency (u_prev state):
      z = [x, u_prev],  z+ = Az z + Bz u,  u = -K z
  discrete LQR, Q = S' diag(q_position, q_velocity, q_angle, q_rate, 0) S (S: payload position /
  velocity error e_xi - l e_psi, e_xi' - l e_psi'), R = r_force F_s^2.
  steady-state Kalman filter (current-estimator form) on y = [e_xi, e_xi', e_psi], V =
  diag(1 mm, 1 cm/s, angle_noise)^2, W = (Bd Bd' + Bw Bw') force_noise^2 + 1e-12 I.

Margins: the loop broken at the plant input (the force correction the drive applies), with the
observer and the one-cycle latency exactly as the C code runs them, the true payload nominal or
+-20 %. Reports the gain margins (upward and downward), the phase margin and the delay margin at
the shortest and the longest rope length, and the gains; --c-gains BINARY compares them with
`BINARY --print-gains` (tests/runtime/test_runtime_feedback).

Usage: bench/control_margins.py [--runtime config/runtime.ini] [--lmin 9] [--lmax 21] [--mass full|empty]
                                [--c-gains build/bin/test_runtime_feedback]
       bench/control_margins.py --machine harbour    (the harbour's joint servo + sway cascade + integral:
                                the loop broken at each drive's torque and at the cascade's acceleration)
"""
from __future__ import annotations

import argparse
import configparser
import math
import os
import sys

import numpy as np
import scipy.linalg as sla

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def _num(s: str) -> float:
    return float(s.split(";")[0].split()[0])


def load(runtime_path: str):
    rp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    rp.read(runtime_path)
    crane_path = os.path.join(os.path.dirname(runtime_path), rp["machine"]["crane"].split()[0])
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cp.read(crane_path)
    ctl = rp["control"] if rp.has_section("control") else {}
    d = {"q_position": 3.0e4, "q_velocity": 3.0e3, "q_angle": 3.0e6, "q_rate": 3.0e5,
"r_force": 1.0e-5, "angle_noise": 0.03, "force_noise": 5000.0,
         "hold_time": 8.0}
    w = {k: _num(ctl[k]) if k in ctl else v for k, v in d.items()}
    b = cp["bridge"]
    crane = {"m1": _num(b["m1"]), "m": _num(b["m"]), "g": _num(b["g"]),
             "fmax": _num(cp["bridge.limits"]["drive_force"]),
             "empty": _num(rp["cycle"]["empty_grab_mass"]) if "empty_grab_mass" in rp["cycle"] else _num(b["m"]),
             "T": _num(rp["runtime"]["period"]) if "period" in rp["runtime"] else 0.010,
             "zt": _num(b["zt"])}
    return w, crane


def plant(m1: float, m: float, g: float, l: float):
    A = np.array([[0, 1, 0, 0], [0, 0, -m * g / m1, 0], [0, 0, 0, 1], [0, 0, -g * (m1 + m) / (m1 * l), 0]], float)
    B = np.array([[0], [1 / m1], [0], [1 / (m1 * l)]], float)
    return A, B


def discretise(A, B, T):
    M = np.zeros((5, 5))
    M[:4, :4] = A
    M[:4, 4:] = B
    E = sla.expm(M * T)
    return E[:4, :4], E[:4, 4:]


def augmented(Ad, Bd, T, fs):
    Az = np.zeros((5, 5))
    Az[:4, :4] = Ad
    Az[:4, 4:5] = Bd * fs
    Bz = np.zeros((5, 1))
    Bz[4, 0] = 1.0
    return Az, Bz


def lqr_gain(w, crane, m_model, l):
    T, fs = crane["T"], crane["fmax"]
    A, B = plant(crane["m1"], m_model, crane["g"], l)
    Ad, Bd = discretise(A, B, T)
    Az, Bz = augmented(Ad, Bd, T, fs)
    # the weights act on the payload's position and velocity error (x = xi - l psi, linearised) and on
    # the rope angle and rate: Q = S^T diag(q) S
    S = np.eye(5)
    S[0, 2] = -l
    S[1, 3] = -l
    Q = S.T @ np.diag([w["q_position"], w["q_velocity"], w["q_angle"], w["q_rate"], 0.0]) @ S
    R = np.array([[w["r_force"] * fs * fs]])
    P = sla.solve_discrete_are(Az, Bz, Q, R)
    K = np.linalg.solve(R + Bz.T @ P @ Bz, Bz.T @ P @ Az)
    return K, Az, Bz, Ad, Bd


POS_NOISE = 1.0e-3   # trolley position measurement std [m] (fixed in the C code too)
VEL_NOISE = 1.0e-2   # trolley velocity measurement std [m/s]
W_FLOOR = 1.0e-12    # process noise floor on every state (numerical definiteness)


def kalman_gain(w, crane, m_model, l):
    """Steady-state Kalman gain M (current-estimator form) for y = [e_xi, e_xi', e_psi]."""
    T = crane["T"]
    A, B = plant(crane["m1"], m_model, crane["g"], l)
    Ad, Bd = discretise(A, B, T)
    C = np.zeros((3, 4))
    C[0, 0] = C[1, 1] = C[2, 2] = 1.0
    V = np.diag([POS_NOISE ** 2, VEL_NOISE ** 2, w["angle_noise"] ** 2])
    # disturbance forces of std force_noise on the trolley (drive, friction) and on the payload
    # (wind, mass mismatch): the payload force enters psi'' as -F_w / (m l), not xi''
    Bw = np.array([[0.0], [0.0], [0.0], [-1.0 / (m_model * l)]])
    _, Bwd = discretise(A, Bw, T)
    W = (Bd @ Bd.T + Bwd @ Bwd.T) * w["force_noise"] ** 2 + W_FLOOR * np.eye(4)
    P = sla.solve_discrete_are(Ad.T, C.T, W, V)
    M = P @ C.T @ np.linalg.inv(C @ P @ C.T + V)
    return M, Ad, Bd, C


def loop_ss(w, crane, m_model, m_true, l):
    """Loop broken at the plant input (the correction the drive applies), as the C code runs it.

    Controller at cycle k: prediction xp = Ad xh_(k-1) + Bd F_s u_(k-2), correction
    xh_k = xp + M (y_k - C xp), output u_k = -Kx xh_k - Ku u_(k-1); the plant applies u_(k-1)
    during [k, k+1]. Loop state s_k = [x_k, xh_(k-1), u_(k-1), u_(k-2)]; input v_k (what the plant
    applies), output y_k = u_k (algebraic in s_k); the loop closes with v_(k+1) = y_k.
    """
    T, fs = crane["T"], crane["fmax"]
    K, _, _, _, _ = lqr_gain(w, crane, m_model, l)
    M, Adm, Bdm, C = kalman_gain(w, crane, m_model, l)
    A, B = plant(crane["m1"], m_true, crane["g"], l)
    Ad, Bd = discretise(A, B, T)
    kx = K[0, :4]
    ku = K[0, 4]
    n = 10
    IMC = np.eye(4) - M @ C
    # xh_k = Hx x_k + Hh xh_(k-1) + Hu2 u_(k-2)
    Hx = M @ C
    Hh = IMC @ Adm
    Hu2 = (IMC @ Bdm * fs).ravel()
    # u_k = Cu s_k
    Cu = np.zeros((1, n))
    Cu[0, 0:4] = -kx @ Hx
    Cu[0, 4:8] = -kx @ Hh
    Cu[0, 8] = -ku
    Cu[0, 9] = -kx @ Hu2
    Al = np.zeros((n, n))
    Bl = np.zeros((n, 1))
    Al[0:4, 0:4] = Ad
    Bl[0:4, 0] = (Bd * fs).ravel()
    Al[4:8, 0:4] = Hx
    Al[4:8, 4:8] = Hh
    Al[4:8, 9] = Hu2
    Al[8, :] = Cu[0, :]
    Al[9, 8] = 1.0
    return Al, Bl, Cu, T


def bridge_map(w, crane, m_model, m_true, l, wi):
    """One-scan map of the bridge loop with the integral (bridge_integral = on, corner wi [rad/s];
    wi = 0: the loop of loop_ss), as the C code runs it (machine_bridge.c): the angle offset delta
    shifts the LQR's reference (xi + l delta, psi + delta) and feeds forward m g delta on the trolley;
    delta_(k+1) = delta_k - T wi e_p / l with e_p = y[0] - l y[2] the measured payload error.
    State s_k = [x_k, xh_(k-1), u_(k-1), u_(k-2), delta_k, fd_(k-1)] (fd the applied m g delta)."""
    T, fs = crane["T"], crane["fmax"]
    K, _, _, _, _ = lqr_gain(w, crane, m_model, l)
    M, Adm, Bdm, C = kalman_gain(w, crane, m_model, l)
    A, B = plant(crane["m1"], m_true, crane["g"], l)
    Ad, Bd = discretise(A, B, T)
    kx, ku = K[0, :4], K[0, 4]
    mg = m_model * crane["g"]

    def tick(s):
        x, xh, u1, u2, d, fd1 = s[0:4], s[4:8], s[8], s[9], s[10], s[11]
        y = C @ x
        yr = y - np.array([l * d, 0.0, d])
        xp = Adm @ xh + (Bdm * fs).ravel() * u2
        xn = xp + M @ (yr - C @ xp)
        u = -kx @ xn - ku * u1
        fd = mg * d
        dn = d - T * wi * (y[0] - l * y[2]) / l
        return np.concatenate([Ad @ x + Bd.ravel() * (fs * u1 + fd1), xn, [u, u1, dn, fd]])

    Mp = np.column_stack([tick(np.eye(12)[k]) for k in range(12)])
    keep = list(range(12 if wi > 0.0 else 10))
    return Mp[np.ix_(keep, keep)], keep


def margins(w, crane, m_model, m_true, l, nfreq=20000):
    Al, Bl, Cu, T = loop_ss(w, crane, m_model, m_true, l)
    return margins_of(Al, Bl, Cu, T, nfreq)


def margins_of(Al, Bl, Cu, T, nfreq=20000, D=0.0):
    """Margins of a loop broken at a signal applied one cycle after the controller computed it:
    state s_(k+1) = Al s_k + Bl v_k, controller output y_k = Cu s_k + D v_k, closed by v_(k+1) = y_k."""
    wgrid = np.logspace(-3, math.log10(math.pi / T) - 1e-9, nfreq)
    zs = np.exp(1j * wgrid * T)
    n = Al.shape[0]
    L = np.empty(nfreq, complex)
    for i, zz in enumerate(zs):
        # plant input v -> controller output y, then one cycle delay z^-1: L = -z^-1 Cu (zI-Al)^-1 Bl
        # (negative feedback convention: closed loop v = -(-L) ...; we report the return ratio)
        y = Cu @ np.linalg.solve(zz * np.eye(n) - Al, Bl)
        L[i] = -((y[0, 0] + D) / zz)
    # closed loop check
    Acl = np.block([[Al, Bl], [Cu, np.full((1, 1), D)]])
    rho = max(abs(np.linalg.eigvals(Acl)))
    mag = np.abs(L)
    ph = np.unwrap(np.angle(L))
    # phase margin: |L| = 1 crossings
    pm, wc = math.inf, None
    for i in range(nfreq - 1):
        if (mag[i] - 1) * (mag[i + 1] - 1) <= 0:
            p = math.degrees(np.angle(L[i])) % 360.0 - 180.0
            if abs(p) < abs(pm):
                pm, wc = p, wgrid[i]
    # gain margins: phase -180 crossings (imag = 0 on the negative real axis)
    gms_up, gms_dn = [], []
    for i in range(nfreq - 1):
        if L[i].imag * L[i + 1].imag <= 0 and (L[i].real < 0 or L[i + 1].real < 0):
            re = 0.5 * (L[i].real + L[i + 1].real)
            if re < 0:
                g = -1.0 / re
                (gms_up if g > 1 else gms_dn).append(g)
    gm_up = min(gms_up) if gms_up else math.inf
    gm_dn = max(gms_dn) if gms_dn else 0.0
    dm = (math.radians(abs(pm)) / wc) if (wc is not None and wc > 0) else math.inf
    return {"rho": rho, "gm_up_db": 20 * math.log10(gm_up) if math.isfinite(gm_up) else math.inf,
            "gm_dn_db": 20 * math.log10(gm_dn) if gm_dn > 0 else -math.inf,
            "pm_deg": abs(pm), "wc": wc, "dm_s": dm}


def extra_delay_cycles(w, crane, m_model, m_true, l, dmax=200):
    """Time-domain cross-check of the delay margin: the largest number of extra cycles of latency
    (a chain of unit delays at the plant input) with the closed loop still stable."""
    Al, Bl, Cu, T = loop_ss(w, crane, m_model, m_true, l)
    return extra_delay_of(Al, Bl, Cu, dmax)


def extra_delay_of(Al, Bl, Cu, dmax=200, D=0.0):
    """extra_delay_cycles of a broken loop (Al, Bl, Cu, D as margins_of)."""
    n = Al.shape[0]
    for d in range(0, dmax + 1):
        N = n + 1 + d
        A = np.zeros((N, N))
        A[:n, :n] = Al
        A[:n, n + d:n + d + 1] = Bl      # the plant gets the oldest entry of the chain
        A[n, :n] = Cu[0]                 # the chain's newest entry: the controller output
        A[n, n + d] += D                 # (its direct part from the applied entry)
        for i in range(d):
            A[n + i + 1, n + i] = 1.0
        if max(abs(np.linalg.eigvals(A))) >= 1.0:
            return d - 1
    return dmax


# ------------------------------------------------------------------------------- harbour crane
# --machine harbour: the joint servo with the sway cascade and the integral (runtime/src/servo.c,
# docs/CONTROL.md "Harbour sway cascade"), re-derived here from the formulas, not from the C code.
H_DAMPING = 0.7  # the cascade's and the observer's pole pairs (servo.h CRANE_SWAY_DAMPING)


def load_harbour(runtime_path: str):
    rp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    rp.read(runtime_path)
    crane_path = os.path.join(os.path.dirname(runtime_path), rp["machine"]["crane"].split()[0])
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cp.read(crane_path)
    ctl = rp["control"]
    hs = cp["harbour"]
    h = {k: _num(hs[k]) for k in ("l1", "l2", "lc1", "lc2", "m1", "m2", "J_A", "J_c2", "tip_height",
                                  "m", "g", "a", "b", "zk")}
    # the jib body's inertia about A: its own (J_A, or the tapered jib m1 l1 (lc1 - l1/6)) plus the
    # counterweight's point mass m_cw l_cw^2 (docs/MATH.md "Counterweight")
    taper = hs.get("jib_inertia", "given").split(";")[0].strip() == "taper"
    own = h["m1"] * h["l1"] * (h["lc1"] - h["l1"] / 6.0) if taper else h["J_A"]
    h["J_jib"] = own + _num(hs.get("m_cw", "0")) * _num(hs.get("l_cw", "0")) ** 2
    h["empty"] = _num(rp["cycle"]["empty_grab_mass"])
    c = {k: _num(ctl[k]) for k in ("servo_bandwidth", "sway_bandwidth", "sway_observer", "sway_latency",
                                   "integral_bandwidth")}
    return h, c


def h_theta(h, phi):
    """The level-luffing lever angle: the sheave at tip_height above A."""
    return math.acos((h["l1"] * math.sin(phi) - h["tip_height"]) / h["l2"])


def h_pose(h, outreach):
    """Jib angle of a level-luffing pose at an outreach (sheave from A), by bisection."""
    lo, hi = 0.75, 1.45
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        r = h["l1"] * math.cos(mid) + h["l2"] * math.sin(h_theta(h, mid))
        lo, hi = (mid, hi) if r > outreach else (lo, mid)
    return lo


def h_gains(c, g, l, T):
    w0 = math.sqrt(g / l)
    z, wo, wc = H_DAMPING, c["sway_observer"], c["sway_bandwidth"]
    co, si = math.cos(w0 * T), math.sin(w0 * T)
    # observer error (I - L C) Phi: poles at the discrete image of wo (zeta)
    lam = np.exp(complex(-z * wo, wo * math.sqrt(1 - z * z)) * T)
    tr, det = 2 * lam.real, abs(lam) ** 2
    L1 = 1 - det
    L2 = ((2 - L1) * co - tr) * w0 / si
    k = np.poly([complex(-z * wc, wc * math.sqrt(1 - z * z)), complex(-z * wc, -wc * math.sqrt(1 - z * z))] * 2).real
    return w0, co, si, L1, L2, k[::-1][:4]  # k0..k3


def h_loop(h, c, T, phi0, l, m_design, m_true, cascade=True, integral=True):
    """One-scan map of the linearised loop about a pose at rest, every block linear:
    s = [dphi, phi', dth, th', e_x, e_x', M_A, M_B (applied next scan), xh, vh, ec_prev, d, d', a,
         i_phi, i_theta]. Plant: jib and lever with their 2x2 inertia plus the payload riding the
    sheave's vertical motion, the rope's horizontal pull m g psi at the sheave, the payload a
    pendulum; exact ZOH of the torques held over the scan."""
    th0 = h_theta(h, phi0)
    j = np.array([h["l1"] * math.sin(phi0), -h["l2"] * math.cos(th0)])       # dC_x/dq
    jz = np.array([h["l1"] * math.cos(phi0), h["l2"] * math.sin(th0)])       # dC_z/dq
    m12 = -h["m2"] * h["lc2"] * h["l1"] * math.sin(phi0 - th0)
    Mq = np.array([[h["J_jib"] + h["m2"] * h["l1"] ** 2, m12], [m12, h["J_c2"] + h["m2"] * h["lc2"] ** 2]])
    Mq = Mq + m_true * np.outer(jz, jz)
    Mi = np.linalg.inv(Mq)
    g = h["g"]
    # continuous plant x = [dphi, phi', dth, th', ex, ex'], inputs [M_A, M_B]
    Ap = np.zeros((6, 6))
    Bp = np.zeros((6, 2))
    Ap[0, 1] = Ap[2, 3] = Ap[4, 5] = 1.0
    kx = -m_true * g / l  # fx = kx (ec - ex), ec = j . q
    for r, row in ((1, 0), (3, 1)):
        Ap[r, 0] = (Mi[row] @ j) * kx * j[0]
        Ap[r, 2] = (Mi[row] @ j) * kx * j[1]
        Ap[r, 4] = -(Mi[row] @ j) * kx
        Bp[r] = Mi[row]
    Ap[5, 0], Ap[5, 2], Ap[5, 4] = g / l * j[0], g / l * j[1], -g / l
    E = sla.expm(np.block([[Ap, Bp], [np.zeros((2, 8))]]) * T)
    Ad, Bd = E[:6, :6], E[:6, 6:]
    w = c["servo_bandwidth"]
    # the servo's design inertias: the diagonal of Mq with the design payload (servo.c)
    m11 = h["J_jib"] + h["m2"] * h["l1"] ** 2 + m_design * jz[0] ** 2
    m22 = h["J_c2"] + h["m2"] * h["lc2"] ** 2 + m_design * jz[1] ** 2
    cg = math.cos(phi0 - th0)
    jp, jt = math.sin(th0) / (h["l1"] * cg), -math.cos(phi0) / (h["l2"] * cg)  # joints per metre of C_x
    w0, co, si, L1, L2, k = h_gains(c, g, l, T)
    wi = c["integral_bandwidth"] * w * w

    def tick(s):
        s = np.array(s, float)
        n = np.zeros(16)
        xh, vh, ecp, d, dd, a, ip, it = s[8:16]
        ec = j[0] * s[0] + j[1] * s[2]
        y = s[4]  # ec - l psi, psi = (ec - ex) / l about rest
        if cascade:
            d, dd = d + dd * T + 0.5 * a * T * T, dd + a * T
            q = xh - ecp
            xp = q * co + vh * si / w0 + ecp
            vp = -w0 * si * q + vh * co
            xh, vh = xp + L1 * (y - xp), vp + L2 * (y - xp)
            ecp = ec
            x2, x3 = w0 * w0 * (d - xh), w0 * w0 * (dd - vh)
            a = x2 - (k[0] * xh + k[1] * vh + k[2] * x2 + k[3] * x3) / (w0 * w0)
        e_p, ed_p = jp * d - s[0], jp * dd - s[1]
        e_t, ed_t = jt * d - s[2], jt * dd - s[3]
        ma = m11 * (w * w * e_p + 2 * w * ed_p) + (m11 * jp * a if cascade else 0.0)
        mb = m22 * (w * w * e_t + 2 * w * ed_t) + (m22 * jt * a if cascade else 0.0)
        if integral:
            ip, it = ip + e_p * T, it + e_t * T
            ma, mb = ma + m11 * wi * ip, mb + m22 * wi * it
        n[:6] = Ad @ s[:6] + Bd @ s[6:8]
        n[6], n[7] = ma, mb
        n[8:16] = xh, vh, ecp, d, dd, a, ip, it
        return n

    M = np.column_stack([tick(np.eye(16)[i]) for i in range(16)])
    # states of an option that is off influence nothing and never move: left out
    keep = [i for i in range(16) if (cascade or not 8 <= i < 14) and (integral or i < 14)]
    return M[np.ix_(keep, keep)], keep


def h_break(M, keep, state):
    """The loop broken at one delayed signal (a drive's torque, or the cascade's acceleration): the
    signal as the input v_k of the scan, the law's new value as the output y_k, v_(k+1) = y_k
    (the existing structure of margins(): Al, Bl, Cu)."""
    i = keep.index(state)
    rest = [r for r in range(len(keep)) if r != i]
    Al = M[np.ix_(rest, rest)]
    Bl = M[np.ix_(rest, [i])]
    Cu = M[np.ix_([i], rest)]
    return Al, Bl, Cu, float(M[i, i])  # D: the signal's path back to itself within one scan


def main_harbour(args) -> int:
    h, c = load_harbour(args.runtime)
    print(f"harbour {h}\ncontrol {c}")
    ws = {"jib torque": 6, "lever torque": 7, "cascade a": 13}
    # the poses of the default example: the hopper (outreach a) and the vessel (a + xk)
    rope_hopper = h["tip_height"] + h["b"]
    rope_vessel = rope_hopper + h["zk"]
    cases = [("hopper", h["a"], rope_hopper), ("vessel", h["a"] + 20.0, rope_vessel),
             ("vessel, low end point", h["a"] + 20.0, rope_vessel + 4.0)]
    print("| scan | pose | rope | design payload | loop broken at | GM up | GM down | PM | crossover | delay margin | rho (true +-20 %) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for T in (0.01, 0.02):
        for tag, r, l in cases:
            phi0 = h_pose(h, r)
            for mname, md in (("full", h["m"]), ("empty", h["empty"])):
                M, keep = h_loop(h, c, T, phi0, l, md, md)
                rhos = [max(abs(np.linalg.eigvals(h_loop(h, c, T, phi0, l, md, f * md)[0]))) for f in (0.8, 1.0, 1.2)]
                for bname, st in ws.items():
                    Al, Bl, Cu, D = h_break(M, keep, st)
                    m = margins_of(Al, Bl, Cu, T, D=D)
                    dcy = extra_delay_of(Al, Bl, Cu, D=D)
                    print(f"| {T * 1e3:.0f} ms | {tag} ({r:.0f} m, phi {phi0:.3f}) | {l:.0f} m | {md / 1e3:.0f} t | {bname} "
                          f"| +{m['gm_up_db']:.1f} dB | {m['gm_dn_db']:.1f} dB | {m['pm_deg']:.1f} deg "
                          f"| {m['wc']:.2f} rad/s | {m['dm_s'] * 1e3:.0f} ms ({dcy} extra cycles) "
                          f"| {max(rhos):.5f} |")
    # the observer's and the cascade's poles where the formulas put them
    w0, co, si, L1, L2, k = h_gains(c, h["g"], rope_vessel, 0.02)
    Phi = np.array([[co, si / w0], [-w0 * si, co]])
    ev = np.linalg.eigvals((np.eye(2) - np.outer([L1, L2], [1.0, 0.0])) @ Phi)
    print(f"observer poles at 30 m, 20 ms: {np.log(ev) / 0.02} 1/s (target {c['sway_observer']} rad/s, zeta {H_DAMPING})")
    return 0


def sweep(w, crane, m, lmin, lmax) -> int:
    """The worst of each margin over the rope lengths lmin..lmax (1 m steps) and a true payload of
    0.8 / 1 / 1.2 x the design's m (docs/CONTROL.md "Stability margins": the noise design's target is
    GM >= 6 dB both ways and PM >= 30 deg everywhere)."""
    n = int(math.floor(lmax - lmin + 1e-9)) + 1
    ls = sorted({*(lmin + i for i in range(n)), lmax})
    worst = {"gm_up_db": math.inf, "gm_dn_db": -math.inf, "pm_deg": math.inf, "dm_s": math.inf}
    for l in ls:
        for f in (0.8, 1.0, 1.2):
            r = margins(w, crane, m, f * m, l, nfreq=4000)
            worst = {"gm_up_db": min(worst["gm_up_db"], r["gm_up_db"]), "gm_dn_db": max(worst["gm_dn_db"], r["gm_dn_db"]),
                     "pm_deg": min(worst["pm_deg"], r["pm_deg"]), "dm_s": min(worst["dm_s"], r["dm_s"])}
    ok = worst["gm_up_db"] >= 6.0 and worst["gm_dn_db"] <= -6.0 and worst["pm_deg"] >= 30.0
    print(f"T = {crane['T'] * 1e3:.0f} ms, design payload {m / 1e3:g} t, rope {ls[0]:g}..{ls[-1]:g} m ({len(ls)} lengths), "
          f"true payload 0.8..1.2x: worst GM +{worst['gm_up_db']:.1f} / {worst['gm_dn_db']:.1f} dB, "
          f"PM {worst['pm_deg']:.1f} deg, delay margin {worst['dm_s'] * 1e3:.0f} ms "
          f"({'meets' if ok else 'MISSES'} GM >= 6 dB both ways, PM >= 30 deg)")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runtime", default=os.path.join(ROOT, "config", "runtime.ini"))
    ap.add_argument("--lmin", type=float, default=None, help="shortest rope length [m] (default: zt - zk)")
    ap.add_argument("--lmax", type=float, default=None, help="longest rope length [m] (default: zt)")
    ap.add_argument("--mass", choices=("full", "empty"), default="full")
    ap.add_argument("--c-gains", metavar="BINARY", help="compare with BINARY --print-gains (full mass, 9 and 21 m)")
    ap.add_argument("--integral", action="store_true",
                    help="bridge: the loop with bridge_integral = on (corner bridge_integral_bandwidth), 10 and 20 ms")
    ap.add_argument("--machine", choices=("bridge", "harbour"), default="bridge",
                    help="harbour: the joint servo with the sway cascade and the integral, 10 and 20 ms")
    ap.add_argument("--period", type=float, default=None, help="scan period [s] (default: runtime.ini's)")
    ap.add_argument("--sweep", action="store_true",
                    help="the worst margins over every rope length from lmin to lmax in 1 m steps, the true "
                         "payload 0.8x / 1x / 1.2x the design's")
    args = ap.parse_args(argv)
    if args.machine == "harbour":
        return main_harbour(args)
    w, crane = load(args.runtime)
    if args.period is not None:
        crane["T"] = args.period
    m = crane["m"] if args.mass == "full" else crane["empty"]
    lmin = args.lmin if args.lmin is not None else crane["zt"] - 8.0  # at the hopper (zk = 8)
    lmax = args.lmax if args.lmax is not None else crane["zt"] + 4.0  # lowest vessel end point (z = -4)
    if args.sweep:
        return sweep(w, crane, m, lmin, lmax)
    if args.integral:
        rp = configparser.ConfigParser(inline_comment_prefixes=(";",))
        rp.read(args.runtime)
        wi = _num(rp["control"].get("bridge_integral_bandwidth", "0.3"))
        for T in (0.01, 0.02):
            c = dict(crane, T=T)
            for l in (lmin, lmax):
                for f in (1.0, 0.4, 1.5):
                    M, keep = bridge_map(w, c, m, f * m, l, wi)
                    out = f"integral wi {wi} T {T * 1e3:.0f} ms l {l:.1f} m true m x{f}: rho {max(abs(np.linalg.eigvals(M))):.5f}"
                    for st, tag in ((8, "force"), (11, "m g delta")):
                        Al, Bl, Cu, D = h_break(M, keep, st)
                        r = margins_of(Al, Bl, Cu, T, D=D)
                        out += (f" | at {tag}: GM +{r['gm_up_db']:.1f} / {r['gm_dn_db']:.1f} dB, PM {r['pm_deg']:.1f} deg,"
                                f" delay margin {r['dm_s'] * 1e3:.0f} ms")
                    print(out)
        return 0
    print(f"weights {w}")
    print(f"model m1={crane['m1']} m={m} g={crane['g']} T={crane['T']} F_s={crane['fmax']}")
    for l in (lmin, lmax):
        K, *_ = lqr_gain(w, crane, m, l)
        M, *_ = kalman_gain(w, crane, m, l)
        print(f"l = {l:6.3f} m  K = " + " ".join(f"{v:.10e}" for v in K.ravel()))
        print(f"             K F_s [N/m, N s/m, N/rad, N s/rad, -] = "
              + " ".join(f"{v:.4g}" for v in (K.ravel() * np.array([crane["fmax"]] * 4 + [1.0]))))
        print(f"             M (4x3) = " + " ".join(f"{v:.4g}" for v in M.ravel()))
        for mt, tag in ((m, "nominal"), (1.2 * m, "m x1.2"), (0.8 * m, "m x0.8")):
            r = margins(w, crane, m, mt, l)
            print(f"    {tag:8s} rho={r['rho']:.5f}  GM +{r['gm_up_db']:.1f} dB / {r['gm_dn_db']:.1f} dB"
                  f"  PM {r['pm_deg']:.1f} deg at {r['wc']:.3f} rad/s  delay margin {r['dm_s'] * 1e3:.0f} ms"
                  f" (time domain: stable with {extra_delay_cycles(w, crane, m, mt, l)} extra cycles)")
    if args.c_gains:
        import subprocess
        out = subprocess.run([args.c_gains, "--print-gains"], check=True, capture_output=True, text=True).stdout
        worst = 0.0
        for line in out.splitlines():
            vals = line.split("=")[-1].split()
            l = float(line.split()[2])
            c = np.array([float(v) for v in vals])
            ref = (lqr_gain(w, crane, crane["m"], l)[0] if " K" in line else kalman_gain(w, crane, crane["m"], l)[0]).ravel()
            err = float(np.max(np.abs(c - ref)) / np.max(np.abs(ref)))
            worst = max(worst, err)
            print(f"C vs scipy, {' '.join(line.split()[:5])}: max relative difference {err:.2e}")
        if worst > 1e-6:
            print("MISMATCH", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
