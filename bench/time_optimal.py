#!/usr/bin/env python3
"""Cycle time against the time-optimal bound (issue 6): the planner's shortest safe tc against a
minimum-time transfer under the same limits, by direct collocation (CasADi Opti + IPOPT).

Model: the paper's eq. (1b) as the planner uses it: a point payload m on a rope of length l from a
suspension point S that moves horizontally at the fixed height zt (the bridge's trolley; the harbour
crane's rope sheave C, which `crane_harbour_rope_level` keeps at z_A + tip_height). Payload
x = xi - l sin(psi), z = zt - l cos(psi). The rope length is hoist-driven (rheonomic), so the
pendulum is

    l psi'' = xi'' cos(psi) - 2 l' psi' - g sin(psi)

State (xi, xi', l, l', psi, psi'), controls (xi'', l''). Everything the planner limits follows
algebraically from state and controls, with the planner's own formulas (docs/MATH.md):
  rope force   F = m S,  S = x'' sin(psi) + (z'' + g) cos(psi)
  bridge       F_d = m1 xi'' + m x''
  harbour      (phi, theta) from C by the two-link inverse kinematics (branch cos(phi - theta) > 0),
               rates from J q' = C', J q'' = C'' - J' q', torques M_A, M_B from eq. (1a).
Path constraints: exactly the planner's limits on exactly the planner's quantities (|xi'|, |xi''|,
|F_d| or |M_A|, |M_B|, |psi|, |l'|, values from the crane-plan JSON so they cannot drift), plus the
planner's domain conditions: a taut rope (S >= 0; the planner rejects a path with a slack rope,
CRANE_E_DOMAIN) and, for the harbour crane, its workspace (phi_min <= phi <= phi_max,
cos(phi - theta) >= min_cos_gamma, the sheave within reach). No hoist-acceleration or hoist-force
limit: the planner has none, so the bound may start and stop the hoist as hard as a taut rope
allows. The planner's margin CRANE_LIMIT_MARGIN (1e-4) is not applied: it is below the
reported precision.

Boundary conditions: rest with zero sway at both ends (psi = psi' = xi' = l' = 0), the payload
from (0, 0) to (xk, zk). At tf every velocity and the sway are zero, so with xi'' = l'' = 0 after
tf the crane stays at rest.

Hoist freedom, three variants:
  free     l(t) is a free control input: any hoist programme within |l'|, exactly the planner's
           limits and nothing else. The bound then uses the hoist as a second sway actuator
           (paying out and hauling in mid-transfer, so the payload dips on its way up).
  monotone as free, but the payload never descends (z' >= 0 for a lift), as on the planner's
           path, whose height is a monotone quintic; the planner's transfer is feasible here too.
  planner  the payload height follows the planner's own vertical programme, the min-jerk quintic
           z = zk (10u^3 - 15u^4 + 6u^5), u = t/(tf/2), on the first half and flat after; only the
           horizontal motion is free. This isolates what the horizontal path costs.

Transcription: Hermite-Simpson (separated form: states and controls at knots and midpoints, the
control quadratic on each interval), path constraints at knots and midpoints, tf free, minimum tf.
Initial guess: the planner's own transfer at its shortest tc (crane-plan CSV), which is feasible.
Mesh refinement: N = 50, 100, 200, ... uniform intervals, each warm-started from the last, until tf
changes by less than 0.1 %.

Verification of every returned solution: the controls (interpolated as the transcription does) are
re-simulated with solve_ivp (rtol 1e-10) and the limits, the end state and the residual sway are
evaluated on that trajectory, not on the NLP's variables.

Obstacles and setpoint rates (issue 13): the bound keeps the planner's obstacles (crane-plan JSON
"obstacle_polygons" and "obstacle_margin", i.e. crane.ini's [MACHINE.obstacles] unless --obstacles
none) as exact point-to-segment distance constraints on the payload point (x, z) at every knot and
midpoint: distance to each edge >= margin (exact for these walls, whose inradius is below the margin,
so no point inside a polygon can satisfy it), and the planner's setpoint-rate limits (--plan-args
'--max-force-rate R' etc., none by default, as crane.ini has none) as bounds on the difference quotient
of F_d (M_A, M_B) between consecutive collocation points. --lift-table prints the ratio planner tc /
bound tf for the planner's programmes and lifts (paper/paper kept for reference) against the
free-hoist bound with the same obstacles and rates, with and without obstacles; its last variant is
the shaped search (crane-plan --lift cruise --time-unit auto: the cruise lift and the smooth
programme's cost time unit chosen with tc, docs/MATH.md).

Study beyond the planner's limits: --hoist-accel A adds |l''| <= A (refused below the planner's own
peak |l''|, so that its transfer stays feasible); files get the suffix _laA.

Usage: bench/time_optimal.py [--build build] [--out out/bench_time_optimal] [--machine bridge|harbour|all]
                             [--hoist free|monotone|planner|all] [--tol 1e-3] [--resim-tol 0.02]
                             [--n0 50] [--nmax 800] [--hoist-accel A]
Writes OUT/summary.json, OUT/<machine>_<hoist>.png and prints a markdown table.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

NX, NU = 6, 2
# Limit names and their order are the planner's (crane_limit_name), restricted to each machine.
LIMITS = {
    "bridge": ["suspension_speed", "suspension_accel", "drive_force", "rope_angle", "hoist_speed"],
    "harbour": ["suspension_speed", "suspension_accel", "jib_torque", "lever_torque", "rope_angle",
                "hoist_speed"],
}
ACTIVE = 0.999    # a limit counts as active where its utilisation reaches this


# ----------------------------------------------------------------------------------------------
# The planner: its shortest safe transfer, through the crane-plan CLI (the product's own answer)
# ----------------------------------------------------------------------------------------------

#: crane-plan options every planner run gets (set by main: --obstacles, --plan-args)
PLAN_ARGS: list[str] = []


def run_plan(exe: str, machine: str, fmt: str, extra: list[str] | None = None):
    cmd = [exe, machine, "--tc", "auto", "--format", fmt, *PLAN_ARGS, *(extra or [])]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, timeout=120)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    if fmt == "json":
        return json.loads(proc.stdout)
    lines = proc.stdout.strip().split("\n")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return {name: data[:, i] for i, name in enumerate(lines[0].split(","))}


def planner_transfer(exe: str, machine: str) -> tuple[dict, dict]:
    """JSON summary and CSV (dt = 10 ms) of the planner's transfer at its shortest safe tc."""
    summary = run_plan(exe, machine, "json")
    csv = run_plan(exe, machine, "csv", ["--dt", "0.01"])
    return summary, csv


# ----------------------------------------------------------------------------------------------
# The model, written once in CasADi and evaluated both symbolically (NLP) and numerically
# ----------------------------------------------------------------------------------------------

@dataclass
class Machine:
    kind: str
    p: dict                               # crane-plan JSON "parameters"
    limits: dict = field(default_factory=dict)
    zt: float = 0.0                       # suspension point height
    hoist_accel: float = math.inf         # |l''| bound: none in the planner (--hoist-accel to study one)
    polygons: list = field(default_factory=list)   # the planner's obstacles: closed rings [[x, z], ...]
    margin: float = 0.0                   # their clearance margin [m]
    rates: dict = field(default_factory=dict)      # setpoint-rate limits > 0 by LIMITS name [N/s, N m/s]

    @staticmethod
    def from_summary(summary: dict) -> "Machine":
        p = summary["parameters"]
        kind = summary["machine"]
        limits = {name: summary["peaks"][name]["limit"] for name in LIMITS[kind]}
        zt = p["zt"] if kind == "bridge" else p["z_A"] + p["tip_height"]
        polys = [o["points"] for o in summary.get("obstacle_polygons", [])]
        rates = {n[:-len("_rate")]: v["limit"] for n, v in summary.get("setpoint_rates", {}).items()
                 if v["limit"] is not None}
        return Machine(kind, p, limits, zt, polygons=polys, margin=summary.get("obstacle_margin", 0.0), rates=rates)


def model_functions(mc: Machine):
    """CasADi Functions of (state, control): f = state derivative, q = the limited quantities in
    LIMITS order (signed), d = the domain conditions that must be >= 0, aux = quantities for plots
    and the model cross-check."""
    p, g = mc.p, mc.p["g"]
    s = ca.SX.sym("s", NX)
    u = ca.SX.sym("u", NU)
    xi, xid, l, ld, psi, psid = (s[i] for i in range(NX))
    xidd, ldd = u[0], u[1]
    sp, cp = ca.sin(psi), ca.cos(psi)
    psidd = (xidd * cp - 2.0 * ld * psid - g * sp) / l
    # payload accelerations from x = xi - l sin psi, z = zt - l cos psi
    xdd = xidd - ldd * sp - 2.0 * ld * psid * cp - l * psidd * cp + l * psid**2 * sp
    zdd = -ldd * cp + 2.0 * ld * psid * sp + l * psidd * sp + l * psid**2 * cp
    S = xdd * sp + (zdd + g) * cp
    F = p["m"] * S
    f = ca.vertcat(xid, xidd, ld, ldd, psid, psidd)
    aux = {"x": xi - l * sp, "z": mc.zt - l * cp, "zd": -ld * cp + l * psid * sp, "zdd": zdd, "psidd": psidd, "S": S}
    domain = [S]
    if mc.kind == "bridge":
        Fd = p["m1"] * xidd + p["m"] * xdd
        q = [xid, xidd, Fd, psi, ld]
        aux["Fd"] = Fd
    else:
        l1, l2, lc2 = p["l1"], p["l2"], p["lc2"]
        dx, dz = xi - p["x_A"], p["tip_height"]
        sg = (l1**2 + l2**2 - dx**2 - dz**2) / (2.0 * l1 * l2)       # sin(phi - theta)
        cg = ca.sqrt(ca.fmax(1.0 - sg**2, 1e-12))                    # branch cos(phi - theta) > 0
        phi = ca.atan2(dz, -dx) + ca.atan2(l2 * cg, l1 - l2 * sg)
        theta = phi - ca.asin(ca.fmin(ca.fmax(sg, -1.0), 1.0))
        J = ca.vertcat(ca.horzcat(l1 * ca.sin(phi), -l2 * ca.cos(theta)),
                       ca.horzcat(l1 * ca.cos(phi), l2 * ca.sin(theta)))
        qd = ca.solve(J, ca.vertcat(xid, 0.0))
        phid, thetad = qd[0], qd[1]
        Jdqd = ca.vertcat(l1 * ca.cos(phi) * phid**2 + l2 * ca.sin(theta) * thetad**2,
                          -l1 * ca.sin(phi) * phid**2 + l2 * ca.cos(theta) * thetad**2)
        qdd = ca.solve(J, ca.vertcat(xidd, 0.0) - Jdqd)
        phidd, thetadd = qdd[0], qdd[1]
        m1, m2 = p["m1"], p["m2"]
        sdiff, cdiff = ca.sin(phi - theta), ca.cos(phi - theta)
        M_A = ((p["J_A"] + m2 * l1**2) * phidd - m2 * l1 * lc2 * sdiff * thetadd
               + m2 * l1 * lc2 * cdiff * thetad**2
               + m1 * g * p["lc1"] * ca.cos(phi) + m2 * g * l1 * ca.cos(phi) + F * l1 * ca.cos(psi - phi))
        M_B = (-m2 * l1 * lc2 * sdiff * phidd + (p["J_c2"] + m2 * lc2**2) * thetadd
               - m2 * l1 * lc2 * cdiff * phid**2
               + m2 * g * lc2 * ca.sin(theta) - F * l2 * ca.sin(psi - theta))
        q = [xid, xidd, M_A, M_B, psi, ld]
        # workspace: the sheave within reach (|sin(phi - theta)| < 1 with the singularity guard),
        # the jib between its end stops
        reach = math.sqrt(1.0 - p["min_cos_gamma"]**2)
        domain += [reach - sg, reach + sg, phi - p["phi_min"], p["phi_max"] - phi]
        aux.update({"phi": phi, "theta": theta, "phidd": phidd, "thetadd": thetadd, "M_A": M_A, "M_B": M_B})
    names = list(aux)
    return (ca.Function("f", [s, u], [f]),
            ca.Function("q", [s, u], [ca.vertcat(*q)]),
            ca.Function("d", [s, u], [ca.vertcat(*domain)]),
            ca.Function("aux", [s, u], [ca.vertcat(*aux.values())]), names)


def quintic_accel(t, tf, zk):
    """z'' of the planner's vertical programme on the transfer (docs/MATH.md): min-jerk on
    [0, tf/2], flat after."""
    tau = 0.5 * tf
    u = ca.fmin(t / tau, 1.0)
    return zk * (60.0 * u - 180.0 * u**2 + 120.0 * u**3) / tau**2


def planner_state(csv: dict):
    """The planner's CSV as (t, states 6xK, controls 2xK)."""
    st = np.vstack([csv["xi"], csv["xid"], csv["l"], csv["ld"], csv["psi"], csv["psid"]])
    return csv["t"], st, np.vstack([csv["xidd"], csv["ldd"]])


def model_crosscheck(mc: Machine, csv: dict) -> dict:
    """Max relative deviation of this model's psi'', F_d (or M_A, M_B) from the planner's own, fed
    the planner's state and controls: the collocation must optimise over the planner's model."""
    fns = model_functions(mc)
    aux_f, names = fns[3], fns[4]
    _, st, ctl = planner_state(csv)
    aux = np.array(aux_f.map(st.shape[1])(st, ctl))
    cols = ["psidd", "Fd"] if mc.kind == "bridge" else ["psidd", "phi", "theta", "M_A", "M_B"]
    out = {}
    for c in cols:
        mine = aux[names.index(c)]
        ref = csv[c]
        out[c] = float(np.max(np.abs(mine - ref)) / max(np.max(np.abs(ref)), 1e-300))
    return out


# ----------------------------------------------------------------------------------------------
# Direct collocation
# ----------------------------------------------------------------------------------------------

@dataclass
class Solution:
    tf: float
    N: int
    t: np.ndarray          # knots and midpoints, 2N+1
    s: np.ndarray          # 6 x (2N+1)
    u: np.ndarray          # 2 x (2N+1)
    status: str
    iterations: int
    seconds: float


def _scales(mc: Machine):
    """Variable scales: the decision variables are state/scale, so IPOPT sees O(1) numbers."""
    lim = mc.limits
    sx = np.array([abs(mc.p["xk"]), lim["suspension_speed"], mc.zt, lim["hoist_speed"],
                   lim["rope_angle"], lim["rope_angle"]])
    su = np.array([lim["suspension_accel"], 2.0])
    return sx, su


def solve_collocation(mc: Machine, N: int, guess_t, guess_s, guess_u, guess_tf: float,
                      hoist: str = "free", reg: float = 1e-2, quiet: bool = True) -> Solution:
    f, qf, df, aux_f, aux_names = model_functions(mc)
    sx, su = _scales(mc)
    lim = np.array([mc.limits[n] for n in LIMITS[mc.kind]])
    K = 2 * N + 1
    opti = ca.Opti()
    Y = opti.variable(NX, K)            # scaled states at knots (even columns) and midpoints (odd)
    V = opti.variable(NU, K)            # scaled controls likewise
    T = opti.variable()
    S = ca.diag(sx) @ Y
    U = ca.diag(su) @ V
    h = T / N
    F = f.map(K)(S, U)
    k0, km, k1 = slice(0, K - 1, 2), slice(1, K, 2), slice(2, K, 2)
    # Hermite-Simpson, separated form, each row divided by the state's scale
    inv = ca.DM(1.0 / sx)
    opti.subject_to(ca.diag(inv) @ (S[:, km] - 0.5 * (S[:, k0] + S[:, k1]) - h / 8.0 * (F[:, k0] - F[:, k1])) == 0)
    opti.subject_to(ca.diag(inv) @ (S[:, k1] - S[:, k0] - h / 6.0 * (F[:, k0] + 4.0 * F[:, km] + F[:, k1])) == 0)
    # path constraints at every knot and midpoint, as utilisations
    Q = qf.map(K)(S, U)
    opti.subject_to(opti.bounded(-1.0, ca.diag(ca.DM(1.0 / lim)) @ Q, 1.0))
    if math.isfinite(mc.hoist_accel):
        opti.subject_to(opti.bounded(-mc.hoist_accel / su[1], V[1, :], mc.hoist_accel / su[1]))
    opti.subject_to(ca.vec(df.map(K)(S, U)) >= 0.0)
    if mc.polygons:
        # the payload point (rope end, sway included) keeps the margin from every edge of every
        # obstacle: the exact point-to-segment distance, squared
        A = aux_f.map(K)(S, U)
        px, pz = A[aux_names.index("x"), :], A[aux_names.index("z"), :]
        for ring in mc.polygons:
            for (ax, az), (bx, bz) in zip(ring[:-1], ring[1:]):
                ex, ez = bx - ax, bz - az
                w = ca.fmin(1.0, ca.fmax(0.0, ((px - ax) * ex + (pz - az) * ez) / (ex * ex + ez * ez)))
                d2 = (px - ax - w * ex)**2 + (pz - az - w * ez)**2
                opti.subject_to(d2 / mc.margin**2 >= 1.0)
    for name, rate in mc.rates.items():
        # the planner's setpoint-rate limit: consecutive points are h/2 apart
        row = Q[LIMITS[mc.kind].index(name), :]
        opti.subject_to(opti.bounded(-1.0, (row[1:] - row[:-1]) / (0.5 * h * rate), 1.0))
    # boundary conditions: rest, no sway, from (0, 0) to (xk, zk)
    xk, zk = mc.p["xk"], mc.p["zk"]
    start = np.array([0.0, 0.0, mc.zt, 0.0, 0.0, 0.0])
    end = np.array([xk, 0.0, mc.zt - zk, 0.0, 0.0, 0.0])
    opti.subject_to(Y[:, 0] == start / sx)
    opti.subject_to(Y[:, K - 1] == end / sx)
    if hoist == "monotone":
        # the payload never descends, as on the planner's path (its z is a monotone quintic)
        zd = aux_f.map(K)(S, U)[aux_names.index("zd"), :]
        opti.subject_to(zd * math.copysign(1.0, zk) / mc.limits["hoist_speed"] >= 0)
    if hoist == "planner":
        # The payload height follows the planner's quintic: imposed on z'' at every point (z and z'
        # start on it by the boundary conditions), which fixes l'' given the state and xi''.
        # Imposing z itself at every point instead is a high-index path constraint that
        # Hermite-Simpson answers with a ringing l''.
        tk = ca.DM(np.linspace(0.0, 1.0, K)).T * T
        zdd = aux_f.map(K)(S, U)[aux_names.index("zdd"), :]
        opti.subject_to((zdd - quintic_accel(tk, T, zk)) / mc.limits["suspension_accel"] == 0)
    opti.subject_to(opti.bounded(0.2 * guess_tf, T, 2.0 * guess_tf))
    # A time-optimal control is bang-bang or singular, and l'' has no bound of its own: without a
    # penalty the free midpoint controls ring against the knots (Hermite-Simpson's null mode; tf
    # barely moves, but the trajectory is not what the controls do between the points). reg [s]
    # per squared deviation of a scaled midpoint control from the mean of its two knots damps
    # exactly that mode: a control linear across the interval costs nothing, a switch inside one
    # interval about reg, so tf moves by O(reg) (run_case reports tf at reg = 0 as well).
    ring = V[:, km] - 0.5 * (V[:, k0] + V[:, k1])
    opti.minimize(T + reg * ca.sumsqr(ring))
    # warm start: interpolate the guess onto this mesh in normalised time
    tau = np.linspace(0.0, 1.0, K)
    gt = guess_t / guess_t[-1]
    opti.set_initial(Y, np.vstack([np.interp(tau, gt, guess_s[i]) for i in range(NX)]) / sx[:, None])
    opti.set_initial(V, np.vstack([np.interp(tau, gt, guess_u[i]) for i in range(NU)]) / su[:, None])
    opti.set_initial(T, guess_tf)
    opts = {"expand": True, "ipopt.max_iter": 3000, "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6,
            "ipopt.mu_strategy": "adaptive", "ipopt.linear_solver": "mumps"}
    if quiet:
        opts.update({"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    opti.solver("ipopt", opts)
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
        status = sol.stats()["return_status"]
        iters = int(sol.stats()["iter_count"])
        get = sol.value
    except RuntimeError:
        status = opti.stats()["return_status"]
        iters = int(opti.stats()["iter_count"])
        get = opti.debug.value
    secs = time.perf_counter() - t0
    tf = float(get(T))
    s_val = np.array(get(S)).reshape(NX, K)
    u_val = np.array(get(U)).reshape(NU, K)
    return Solution(tf, N, np.linspace(0.0, tf, K), s_val, u_val, status, iters, secs)


def refine(mc: Machine, plan_csv: dict, plan_tc: float, hoist: str, tol: float, resim_tol: float, n0: int,
           nmax: int, log=print) -> tuple[Solution, dict, list[dict]]:
    """Uniform mesh doubling until tf changes by less than tol (relative) and the re-simulated
    trajectory exceeds no limit by more than resim_tol (relative). Returns the last solution, its
    re-simulation and the history."""
    gt, gs, gu = planner_state(plan_csv)
    guess = (gt, gs, gu, plan_tc)
    history = []
    prev = None
    N = n0
    while True:
        sol = solve_collocation(mc, N, *guess, hoist=hoist)
        ok = sol.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        if not ok:
            raise RuntimeError(f"IPOPT did not converge at N={N}: {sol.status}")
        sim = resimulate(mc, sol)
        over = max(sim["utilisation"].values()) - 1.0
        change = None if prev is None else abs(sol.tf - prev.tf) / sol.tf
        history.append({"N": N, "tf": sol.tf, "status": sol.status, "iterations": sol.iterations,
                        "seconds": round(sol.seconds, 2), "rel_change": change, "resim_overshoot": over})
        log(f"  {mc.kind}/{hoist} N={N:4d} tf={sol.tf:.6f} s  {sol.status}  {sol.iterations} it  "
            f"{sol.seconds:.1f} s  re-simulated overshoot {100 * max(over, 0.0):.2f} %"
            + ("" if change is None else f"  tf change {100 * change:.4f} %"))
        if change is not None and change < tol and over <= resim_tol:
            return sol, sim, history
        if 2 * N > nmax:
            log(f"  mesh limit N={nmax} reached before the stopping criterion")
            return sol, sim, history
        prev = sol
        guess = (sol.t, sol.s, sol.u, sol.tf)
        N *= 2


# ----------------------------------------------------------------------------------------------
# Verification: re-simulate the collocation controls and measure everything on that trajectory
# ----------------------------------------------------------------------------------------------

def control_interpolant(sol: Solution, bound: np.ndarray):
    """The transcription's own control: quadratic through (u_k, u_k+1/2, u_k+1) on each interval,
    clipped to the control bounds. (Where a bang-bang control switches inside an interval the
    quadratic overshoots the bound the NLP enforced only at the three points.)"""
    h = sol.tf / sol.N

    def u_of(t: float) -> np.ndarray:
        k = min(int(t / h), sol.N - 1)
        r = t / h - k
        u0, um, u1 = sol.u[:, 2 * k], sol.u[:, 2 * k + 1], sol.u[:, 2 * k + 2]
        u = (2.0 * (r - 0.5) * (r - 1.0)) * u0 + (-4.0 * r * (r - 1.0)) * um + (2.0 * r * (r - 0.5)) * u1
        return np.clip(u, -bound, bound)
    return u_of


def resimulate(mc: Machine, sol: Solution, samples_per_interval: int = 6) -> dict:
    f, qf, df, auxf, names = model_functions(mc)
    u_of = control_interpolant(sol, np.array([mc.limits["suspension_accel"], mc.hoist_accel]))
    h = 0.5 * sol.tf / sol.N
    s = sol.s[:, 0].copy()
    ts, ss, us = [0.0], [s.copy()], [u_of(0.0)]
    # in half intervals: the control has a kink at every knot, and short pieces keep the adaptive
    # integrator from stepping over a clipped switch
    for k in range(2 * sol.N):
        a, b = k * h, (k + 1) * h
        r = solve_ivp(lambda t, y: np.array(f(y, u_of(t))).ravel(), (a, b), s,
                      method="DOP853", rtol=1e-10, atol=1e-12,
                      t_eval=np.linspace(a, b, samples_per_interval + 1)[1:])
        for j, tj in enumerate(r.t):
            ts.append(tj)
            ss.append(r.y[:, j])
            us.append(u_of(tj))
        s = r.y[:, -1]
    t = np.array(ts)
    S = np.array(ss).T
    U = np.array(us).T
    Q = np.array(qf.map(S.shape[1])(S, U))
    D = np.array(df.map(S.shape[1])(S, U))
    lim = np.array([mc.limits[n] for n in LIMITS[mc.kind]])
    util = np.max(np.abs(Q), axis=1) / lim
    end = S[:, -1]
    target = np.array([mc.p["xk"], 0.0, mc.zt - mc.p["zk"], 0.0, 0.0, 0.0])
    # residual sway after tf with the crane held still: amplitude of the free pendulum
    l_end, g = end[2], mc.p["g"]
    sway = math.hypot(end[4], end[5] / math.sqrt(g / l_end))
    return {"t": t, "s": S, "u": U, "q": Q, "aux": np.array(auxf.map(S.shape[1])(S, U)), "aux_names": names,
            "utilisation": dict(zip(LIMITS[mc.kind], util.tolist())),
            "domain_min": float(np.min(D)),
            "end_error": (end - target).tolist(),
            "position_error_m": float(math.hypot(end[0] - target[0], end[2] - target[2])),
            "residual_sway_deg": math.degrees(sway)}


def active_limits(q: np.ndarray, mc: Machine, t: np.ndarray) -> dict:
    """Per limit: peak utilisation and the share of the transfer time spent at >= ACTIVE of it."""
    lim = np.array([mc.limits[n] for n in LIMITS[mc.kind]])
    out = {}
    dt = np.diff(t)
    for i, name in enumerate(LIMITS[mc.kind]):
        uti = np.abs(q[i]) / lim[i]
        on = (uti[:-1] >= ACTIVE) | (uti[1:] >= ACTIVE)
        out[name] = {"peak": float(np.max(uti)), "peak_time": float(t[int(np.argmax(uti))]),
                     "active_share": float(np.sum(dt[on]) / (t[-1] - t[0]))}
    return out


# ----------------------------------------------------------------------------------------------
# Report
# ----------------------------------------------------------------------------------------------

def plot(mc: Machine, plan_csv: dict, plan_tc: float, sol: Solution, sim: dict, hoist: str, path: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = sim["aux_names"]
    aux = sim["aux"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 10))
    t_p, t_c = plan_csv["t"], sim["t"]
    lab_p = f"planner, tc = {plan_tc:.3f} s"
    lab_c = f"time-optimal ({hoist} hoist), tf = {sol.tf:.3f} s"
    a = ax[0, 0]
    a.plot(plan_csv["x"], plan_csv["z"], label=lab_p)
    a.plot(aux[names.index("x")], aux[names.index("z")], label=lab_c)
    a.set_xlabel("x [m]"); a.set_ylabel("z [m]"); a.set_title("payload path"); a.legend(fontsize=8)
    a.set_aspect("equal", adjustable="datalim")
    lim = mc.limits

    def panel(a, ylab, p_y, c_y, limit=None, title=None):
        a.plot(t_p, p_y, label="planner")
        a.plot(t_c, c_y, label="time-optimal")
        if limit is not None:
            for sgn in (1, -1):
                a.axhline(sgn * limit, color="k", ls=":", lw=0.8)
        a.set_xlabel("t [s]"); a.set_ylabel(ylab)
        if title:
            a.set_title(title)
    panel(ax[0, 1], "xi' [m/s]", plan_csv["xid"], sim["s"][1], lim["suspension_speed"], "suspension speed")
    panel(ax[1, 0], "xi'' [m/s^2]", plan_csv["xidd"], sim["u"][0], lim["suspension_accel"], "suspension accel")
    panel(ax[1, 1], "psi [deg]", np.degrees(plan_csv["psi"]), np.degrees(sim["s"][4]),
          math.degrees(lim["rope_angle"]), "rope angle")
    panel(ax[2, 0], "l' [m/s]", plan_csv["ld"], sim["s"][3], lim["hoist_speed"], "hoist speed")
    if mc.kind == "bridge":
        panel(ax[2, 1], "F_d [kN]", plan_csv["Fd"] / 1e3, aux[names.index("Fd")] / 1e3,
              lim["drive_force"] / 1e3, "trolley force")
    else:
        a = ax[2, 1]
        a.plot(t_p, plan_csv["M_A"] / lim["jib_torque"], label="planner M_A")
        a.plot(t_c, aux[names.index("M_A")] / lim["jib_torque"], label="time-optimal M_A")
        a.plot(t_p, plan_csv["M_B"] / lim["lever_torque"], "--", label="planner M_B")
        a.plot(t_c, aux[names.index("M_B")] / lim["lever_torque"], "--", label="time-optimal M_B")
        for sgn in (1, -1):
            a.axhline(sgn, color="k", ls=":", lw=0.8)
        a.set_xlabel("t [s]"); a.set_ylabel("torque / limit"); a.set_title("jib and lever torques")
        a.legend(fontsize=7)
    ax[0, 1].legend(fontsize=8)
    fig.suptitle(f"{mc.kind}: planner's shortest safe transfer vs the time-optimal bound (dotted: limits)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def planner_active(summary: dict, csv: dict, mc: Machine) -> dict:
    sign_q = {"suspension_speed": csv["xid"], "suspension_accel": csv["xidd"], "rope_angle": csv["psi"],
              "hoist_speed": csv["ld"], "drive_force": csv.get("Fd"), "jib_torque": csv.get("M_A"),
              "lever_torque": csv.get("M_B")}
    q = np.vstack([sign_q[n] for n in LIMITS[mc.kind]])
    act = active_limits(q, mc, csv["t"])
    for n in LIMITS[mc.kind]:            # the JSON peaks include the one-sided joint limits
        act[n]["peak"] = summary["peaks"][n]["value"] / summary["peaks"][n]["limit"]
        act[n]["peak_time"] = summary["peaks"][n]["time"]
    return act


MULTISTART_N = 100


def other_starts(mc: Machine, tc: float, hoist: str) -> list[dict]:
    """IPOPT finds local optima: the same problem from two guesses unrelated to the planner (straight
    line from start to end at rest, controls zero, tf0 = 0.6 tc and 1.5 tc), meshes 50 then 100."""
    out = []
    for tf0 in (0.6 * tc, 1.5 * tc):
        t = np.linspace(0.0, tf0, 11)
        st = np.zeros((NX, 11))
        st[0] = np.linspace(0.0, mc.p["xk"], 11)
        st[2] = np.linspace(mc.zt, mc.zt - mc.p["zk"], 11)
        guess = (t, st, np.zeros((NU, 11)), tf0)
        for N in (MULTISTART_N // 2, MULTISTART_N):
            sol = solve_collocation(mc, N, *guess, hoist=hoist)
            guess = (sol.t, sol.s, sol.u, sol.tf)
        out.append({"tf0": tf0, "N": MULTISTART_N, "tf": sol.tf, "status": sol.status})
    return out


def run_case(exe: str, machine: str, hoist: str, tol: float, resim_tol: float, n0: int, nmax: int, out: str,
             hoist_accel: float = math.inf, log=print) -> dict:
    summary, csv = planner_transfer(exe, machine)
    mc = Machine.from_summary(summary)
    mc.hoist_accel = hoist_accel
    if np.max(np.abs(csv["ldd"])) > hoist_accel:
        raise ValueError(f"--hoist-accel {hoist_accel} is below the planner's own peak |l''| "
                         f"{np.max(np.abs(csv['ldd'])):.3f} m/s^2: the comparison would not be like for like")
    tc = summary["tc"]
    xcheck = model_crosscheck(mc, csv)
    log(f"{machine}: planner shortest tc {tc:.4f} s ({summary['binding_limit']}); model cross-check "
        + ", ".join(f"{k} {v:.1e}" for k, v in xcheck.items()))
    sol, sim, history = refine(mc, csv, tc, hoist, tol, resim_tol, n0, nmax, log)
    # the same mesh without the ringing penalty: the transcription's own estimate of the optimum
    raw = solve_collocation(mc, sol.N, sol.t, sol.s, sol.u, sol.tf, hoist=hoist, reg=0.0)
    log(f"  {machine}/{hoist} N={sol.N:4d} without the penalty: tf={raw.tf:.6f} s  {raw.status}")
    starts = other_starts(mc, tc, hoist)
    log(f"  {machine}/{hoist} N={MULTISTART_N} from straight-line guesses: "
        + ", ".join(f"tf0 {s0['tf0']:.2f} s -> {s0['tf']:.6f} s" for s0 in starts))
    tag = f"{machine}_{hoist}" + ("" if math.isinf(hoist_accel) else f"_la{hoist_accel:g}")
    png = os.path.join(out, f"{tag}.png")
    plot(mc, csv, tc, sol, sim, hoist, png)
    col = active_limits(sim["q"], mc, sim["t"])
    return {"machine": machine, "hoist": hoist, "hoist_accel": None if math.isinf(hoist_accel) else hoist_accel,
            "planner_tc": tc, "planner_binding": summary["binding_limit"],
            "planner_limits": planner_active(summary, csv, mc), "tf": sol.tf, "ratio": tc / sol.tf,
            "tf_unpenalised": raw.tf, "unpenalised_status": raw.status,
            "mesh": history, "collocation_limits": col,
            "resim": {k: sim[k] for k in ("utilisation", "domain_min", "end_error", "position_error_m",
                                          "residual_sway_deg")},
            "model_crosscheck": xcheck, "other_starts": starts, "plot": os.path.relpath(png, ROOT)}


def active_text(lims: dict) -> str:
    # a limit touched at an isolated peak is named with its time, one held along an arc with the
    # share of the transfer spent on it
    on = [f"{n} ({100 * v['active_share']:.0f} %)" if v["active_share"] >= 0.03 else
          f"{n} (at t = {v['peak_time']:.2f} s)" for n, v in lims.items() if v["peak"] >= ACTIVE]
    return ", ".join(on) if on else "none"


def markdown(results: list[dict]) -> str:
    rows = ["| machine | hoist | planner tc [s] | time-optimal tf [s] | ratio tc/tf | target 1.25 | "
            "active in the planner (share of tc) | active in the bound (share of tf) | mesh N | "
            "re-simulated: max utilisation, end error, residual sway |",
            "|---|---|---:|---:|---:|---|---|---|---:|---|"]
    for r in results:
        rs = r["resim"]
        hoist = r["hoist"] + ("" if r["hoist_accel"] is None else f", l'' within {r['hoist_accel']:g} m/s^2")
        rows.append(
            f"| {r['machine']} | {hoist} | {r['planner_tc']:.3f} | {r['tf']:.3f} | {r['ratio']:.3f} | "
            f"{'met' if r['ratio'] <= 1.25 else 'missed'} | {active_text(r['planner_limits'])} | "
            f"{active_text(r['collocation_limits'])} | {r['mesh'][-1]['N']} | "
            f"{max(rs['utilisation'].values()):.4f}, {1e3 * rs['position_error_m']:.2f} mm, "
            f"{rs['residual_sway_deg']:.1e} deg |")
    return "\n".join(rows)


LIFT_VARIANTS = [("paper", "paper"), ("paper", "overlap"), ("smooth", "paper"), ("smooth", "overlap"),
                 ("smooth", "cruise")]
#: crane-plan options of a variant beyond --programme and --lift
VARIANT_ARGS = {("smooth", "cruise"): ["--time-unit", "auto"]}


def lift_table(exe: str, machines: list[str], out: str, n0: int, nmax: int, tol: float, resim_tol: float,
               log=print) -> list[dict]:
    """Planner tc for each programme and lift against the free-hoist bound with the same obstacles
    and rates, with crane.ini's obstacles and without."""
    global PLAN_ARGS
    base = list(PLAN_ARGS)
    rows = []
    for m in machines:
        for obst in ("crane.ini", "none"):
            PLAN_ARGS = base + (["--obstacles", "none"] if obst == "none" else [])
            plans = {}
            for prog, lift in LIFT_VARIANTS:
                js = run_plan(exe, m, "json", ["--programme", prog, "--lift", lift, *VARIANT_ARGS.get((prog, lift), [])])
                plans[(prog, lift)] = js
            # the bound's guess: the shortest planner transfer (feasible for the bound too)
            fastest = min(plans, key=lambda k: plans[k]["tc"])
            summary = plans[fastest]
            csv = run_plan(exe, m, "csv", ["--programme", fastest[0], "--lift", fastest[1], "--dt", "0.01",
                                           *VARIANT_ARGS.get(fastest, [])])
            mc = Machine.from_summary(summary)
            sol, sim, history = refine(mc, csv, summary["tc"], "free", tol, resim_tol, n0, nmax, log)
            bound_active = active_text(active_limits(sim["q"], mc, sim["t"]))
            for (prog, lift), js in plans.items():
                pk = js["peaks"].get(js["binding"]) or js["setpoint_rates"].get(js["binding"])
                clr = js.get("clearance")
                label = lift if "time_unit" not in js else f"{lift}, time unit {js['time_unit']:g} s"
                rows.append({"machine": m, "obstacles": obst, "programme": prog, "lift": label, "tc": js["tc"],
                             "lift_window": js["lift_window"], "binding": js["binding"],
                             "clearance": None if clr is None else clr["value"],
                             "clearance_at": None if clr is None else [clr["time"], clr["x"], clr["z"], clr["obstacle"]],
                             "binding_at": None if pk is None else pk["time"], "bound_active": bound_active,
                             "tf": sol.tf, "ratio": js["tc"] / sol.tf, "mesh_N": history[-1]["N"],
                             "resim_max_utilisation": max(sim["utilisation"].values()),
                             "rates": mc.rates})
            log(f"{m} obstacles {obst}: bound tf {sol.tf:.4f} s (N={history[-1]['N']})")
    PLAN_ARGS = base
    with open(os.path.join(out, "lift_table.json"), "w", encoding="utf-8") as fh:
        json.dump({"casadi": ca.__version__, "plan_args": base, "rows": rows}, fh, indent=2)
    return rows


def lift_markdown(rows: list[dict]) -> str:
    out = ["| machine | obstacles | programme | lift | planner tc [s] | lift window [s] | binding (its peak at) | "
           "min clearance [m] (t, obstacle) | bound tf [s] | active in the bound | ratio tc/tf | target 1.15 |",
           "|---|---|---|---|---:|---|---|---|---:|---|---:|---|"]
    for r in rows:
        clr = "-" if r["clearance"] is None else f"{r['clearance']:.3f} ({r['clearance_at'][0]:.2f} s, {r['clearance_at'][3]})"
        w = r["lift_window"]
        at = "" if r.get("binding_at") is None else f" ({r['binding_at']:.2f} s)"
        out.append(f"| {r['machine']} | {r['obstacles']} | {r['programme']} | {r['lift']} | {r['tc']:.3f} | "
                   f"[{w[0]:.2f}, {w[1]:.2f}] | {r['binding']}{at} | {clr} | {r['tf']:.3f} | {r['bound_active']} | "
                   f"{r['ratio']:.3f} | "
                   f"{'met' if r['ratio'] <= 1.15 else 'missed'} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench_time_optimal"))
    ap.add_argument("--machine", choices=["bridge", "harbour", "all"], default="all")
    ap.add_argument("--hoist", choices=["free", "monotone", "planner", "all"], default="all")
    ap.add_argument("--tol", type=float, default=1e-3, help="mesh refinement stops when tf changes less")
    ap.add_argument("--resim-tol", type=float, default=0.02,
                    help="...and the re-simulated trajectory exceeds no limit by more (relative)")
    ap.add_argument("--hoist-accel", type=float, default=math.inf,
                    help="study only: add |l''| <= this [m/s^2] (the planner has no such limit)")
    ap.add_argument("--n0", type=int, default=50, help="first mesh (even: tf/2 is then a knot)")
    ap.add_argument("--nmax", type=int, default=800)
    ap.add_argument("--obstacles", choices=["crane.ini", "none"], default="crane.ini",
                    help="the planner's and the bound's obstacles: crane.ini's [MACHINE.obstacles] or none")
    ap.add_argument("--plan-args", default="", help="more crane-plan options for planner and bound, e.g. "
                    "'--max-force-rate 2e6' (setpoint-rate limits go into the bound as well)")
    ap.add_argument("--lift-table", action="store_true",
                    help="only the ratio table of the programmes and lifts (free-hoist bound), both obstacle cases")
    a = ap.parse_args(argv)
    global PLAN_ARGS
    PLAN_ARGS = a.plan_args.split() + (["--obstacles", "none"] if a.obstacles == "none" else [])
    exe = os.path.join(a.build, "bin", "crane-plan")
    if not os.path.isfile(exe):
        print(f"{exe} not found: make build first", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    machines = ["bridge", "harbour"] if a.machine == "all" else [a.machine]
    if a.lift_table:
        print(lift_markdown(lift_table(exe, machines, a.out, a.n0, a.nmax, a.tol, a.resim_tol)))
        return 0
    hoists = ["free", "monotone", "planner"] if a.hoist == "all" else [a.hoist]
    results = []
    for m in machines:
        for h in hoists:
            results.append(run_case(exe, m, h, a.tol, a.resim_tol, a.n0, a.nmax, a.out, a.hoist_accel))
    name = "summary.json" if math.isinf(a.hoist_accel) else f"summary_la{a.hoist_accel:g}.json"
    with open(os.path.join(a.out, name), "w", encoding="utf-8") as fh:
        json.dump({"casadi": ca.__version__, "results": results}, fh, indent=2)
    print(markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
