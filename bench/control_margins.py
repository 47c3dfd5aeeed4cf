#!/usr/bin/env python3
"""Stability margins of the runtime's tracking feedback (docs/CONTROL.md, runtime/src/feedback.c).

Re-derives, independently of the C code (numpy/scipy only), the model and the gains of the bridge
loop from config/runtime.ini ([control]) and config/crane.ini ([bridge]):

  linearised trolley-pendulum about the reference at rope length l (small psi, l' neglected)
      m1 xi'' = F - m g psi            (from (m1+m) xi'' - m l psi'' = F and l psi'' - xi'' + g psi = 0)
      l psi'' = xi'' - g psi
  states x = [e_xi, e_xi', e_psi, e_psi'], input u = dF / F_s (F_s = drive_force limit)
  exact ZOH at the period T, one cycle of latency (u_prev state) :
      z = [x, u_prev],  z+ = Az z + Bz u,  u = -K z
  discrete LQR, Q = diag(q_position, q_velocity, q_angle, q_rate, 0), R = r_force F_s^2.

Margins: the loop broken at the plant input (the force correction), with the measured rope rate a
first-order filtered difference of the measured angle (time constant rate_filter), as in the C
code. L(z) = K-path from the (delayed) plant input around to the controller output. Reports the
gain margin (upper and lower), the phase margin and the delay margin at the shortest and longest
rope length, and prints the gains (to compare with `test_runtime_feedback --print-gains`).

Usage: bench/control_margins.py [--runtime config/runtime.ini] [--lmin 4] [--lmax 17] [--mass full|empty]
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
    d = {"q_position": 1.0e4, "q_velocity": 1.0e3, "q_angle": 1.0e5, "q_rate": 1.0e4,
"r_force": 1.0e-7, "rate_filter": 0.02, "hold_time": 5.0}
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


def loop_ss(w, crane, m_model, m_true, l):
    """Open loop broken at the plant input (the correction u actually applied by the drive).

    Loop state: plant x (4), psi_prev, rate filter state r, the controller's own u_prev.
    Signal flow per cycle k: plant input v_k (applied, = controller output of k-1); the
    controller at k reads x_k, forms r_k from psi_k - psi_{k-1}, outputs u_k = -K [x_hat, u_prev, I].
    Broken at the plant input: input v (what the plant gets), output -u (what the controller
    would send; the delay is in the plant-side state).
    """
    T, fs = crane["T"], crane["fmax"]
    K, _, _, _, _ = lqr_gain(w, crane, m_model, l)
    A, B = plant(crane["m1"], m_true, crane["g"], l)
    Ad, Bd = discretise(A, B, T)
    a = math.exp(-T / w["rate_filter"]) if w["rate_filter"] > 0 else 0.0
    k = K.ravel()
    # state s = [x(4), psi_prev, r, uc_prev]; input v = the plant input at k (delayed u);
    # the controller output uc_k = -(k0 x0 + k1 x1 + k2 x2 + k3 r_k + k4 uc_prev)
    # with r_k = a r_{k-1} + (1-a)(psi_k - psi_prev)/T. The delay: the plant gets uc_{k-1} at k.
    n = 7
    Al = np.zeros((n, n))
    Bl = np.zeros((n, 1))
    Al[:4, :4] = Ad
    Bl[:4, 0] = (Bd * fs).ravel()
    Al[4, 2] = 1.0                      # psi_prev+ = psi_k
    # r_{k+1} = a r_k + (1-a)/T (psi_{k+1} - psi_k); psi_{k+1} = row 2 of (Ad x + Bd fs v)
    c = (1 - a) / T
    Al[5, :4] = c * Ad[2, :]
    Al[5, 2] -= c
    Al[5, 5] = a
    Bl[5, 0] = c * Bd[2, 0] * fs
    # controller output uc_{k} (algebraic) in terms of the state at k: uc = -(kx x + k3 r + k4 ucp + k5 I)
    # where r is the filter state at k (already updated with psi_k, see r_{k+1} above)
    Cu = np.zeros((1, n))
    Cu[0, 0], Cu[0, 1], Cu[0, 2] = -k[0], -k[1], -k[2]
    Cu[0, 5] = -k[3]
    Cu[0, 6] = -k[4]
    # uc_prev+ = uc_k
    Al[6, :] = Cu[0, :]
    # the plant input at k+1 is uc_k: an extra delay state d: v_{k+1} = uc_k. Broken loop: the
    # output y_k = uc_k, the loop closes with v_{k+1} = y_k, so the loop transfer is z^-1 y/v.
    return Al, Bl, Cu, T


def margins(w, crane, m_model, m_true, l, nfreq=20000):
    Al, Bl, Cu, T = loop_ss(w, crane, m_model, m_true, l)
    wgrid = np.logspace(-3, math.log10(math.pi / T) - 1e-9, nfreq)
    zs = np.exp(1j * wgrid * T)
    n = Al.shape[0]
    L = np.empty(nfreq, complex)
    for i, zz in enumerate(zs):
        # plant input v -> controller output y, then one cycle delay z^-1: L = -z^-1 Cu (zI-Al)^-1 Bl
        # (negative feedback convention: closed loop v = -(-L) ...; we report the return ratio)
        y = Cu @ np.linalg.solve(zz * np.eye(n) - Al, Bl)
        L[i] = -(y[0, 0] / zz)
    # closed loop check
    Acl = np.block([[Al, Bl], [Cu, np.zeros((1, 1))]])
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runtime", default=os.path.join(ROOT, "config", "runtime.ini"))
    ap.add_argument("--lmin", type=float, default=None, help="shortest rope length [m] (default: zt - zk)")
    ap.add_argument("--lmax", type=float, default=None, help="longest rope length [m] (default: zt)")
    ap.add_argument("--mass", choices=("full", "empty"), default="full")
    args = ap.parse_args(argv)
    w, crane = load(args.runtime)
    m = crane["m"] if args.mass == "full" else crane["empty"]
    lmin = args.lmin if args.lmin is not None else crane["zt"] - 8.0  # at the hopper (zk = 8)
    lmax = args.lmax if args.lmax is not None else crane["zt"] + 4.0  # lowest vessel end point (z = -4)
    print(f"weights {w}")
    print(f"model m1={crane['m1']} m={m} g={crane['g']} T={crane['T']} F_s={crane['fmax']}")
    for l in (lmin, lmax):
        K, *_ = lqr_gain(w, crane, m, l)
        print(f"l = {l:6.3f} m  K = " + " ".join(f"{v:.10e}" for v in K.ravel()))
        for mt, tag in ((m, "nominal"), (1.2 * m, "m x1.2"), (0.8 * m, "m x0.8")):
            r = margins(w, crane, m, mt, l)
            print(f"    {tag:8s} rho={r['rho']:.5f}  GM +{r['gm_up_db']:.1f} dB / {r['gm_dn_db']:.1f} dB"
                  f"  PM {r['pm_deg']:.1f} deg at {r['wc']:.3f} rad/s  delay margin {r['dm_s'] * 1e3:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
