#!/usr/bin/env python3
"""The paper's programme against the smooth one: cost, peaks, setpoint rates, shortest safe tc.

    CRANE_BUILD=build .venv/bin/python tests/python/planner/compare_programmes.py [--conditioning]

Prints the markdown table of docs/MATH.md ("The smooth programme: what it costs"). The costs come
from the two 50-digit references (test_planner_mpmath.Reference, test_planner_smooth.Reference),
integrated with mpmath; peaks, rates and the shortest safe tc from crane-plan's JSON (config/crane.ini
defaults, the check grid tc/2000). J_paper = int 1/2 (x''^2 + x'''^2 + x''''^2 + z'''^2),
J_smooth = int 1/2 (x''^2 + x'''^2 + x''''^2 + x'''''^2 + z''''^2); "x-part" drops the z term.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mpmath as mp

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from test_planner_mpmath import Reference as PaperRef  # noqa: E402
from test_planner_smooth import Reference as SmoothRef  # noqa: E402

ROOT = HERE.parents[2]
EXE = Path(os.environ.get("CRANE_BUILD", ROOT / "build")) / "bin" / "crane-plan"
RATE_OPTION = {"bridge": "--max-force-rate", "harbour": "--max-torque-rate"}
RATE_NAME = {"bridge": "drive_force_rate", "harbour": "jib_torque_rate"}
FORCE_NAME = {"bridge": "drive_force", "harbour": "jib_torque"}
# drive-like rate limits: full force / torque in 0.5 s, and the runtime's 20 kN per 10 ms scan
RATE_LIMITS = {"bridge": [1.2e5, 2.0e6], "harbour": [2.8e7]}


def plan(machine, *args):
    out = subprocess.run([str(EXE), machine, "--format", "json", *args], capture_output=True, text=True, check=False)
    return json.loads(out.stdout) if out.returncode == 0 else out.stderr.strip().split(": ")[-1]


def costs(ref, smooth_cost):
    with mp.workdps(25):
        ks = (2, 3, 4, 5) if smooth_cost else (2, 3, 4)
        jx = mp.quad(lambda t: sum(ref.x(t, k) ** 2 for k in ks) / 2, mp.linspace(0, ref.tc, 9))
        kz = 4 if smooth_cost else 3
        jz = mp.quad(lambda t: ref.z(t, kz) ** 2 / 2, [ref.z_start, ref.z_end])
        return float(jx), float(jx + jz)


def odd_system(tc, smooth):
    """The library's scaled odd system (lib/src/trajectory.c, trajectory_smooth.c) at 40 digits:
    rows T^k d^k/ds^k at s = T, columns sigma, sigma^3, [sinh(s)/cosh(T)], Re/Im sinh(r s)/cosh(aT)."""
    with mp.workdps(40):
        T = mp.mpf(tc) / 2
        r = mp.exp(1j * mp.pi / 4) if smooth else mp.exp(1j * mp.pi / 6)
        a = mp.re(r)
        n = 5 if smooth else 4
        rows = []
        for k in range(n):
            row = [[1, 1, 0, 0, 0][k], [1, 3, 6, 6, 0][k]]
            if smooth:
                row.append((mp.tanh(T) if k % 2 == 0 else 1) * T ** k)
            w = r ** k * (mp.sinh(r * T) if k % 2 == 0 else mp.cosh(r * T)) / mp.cosh(a * T) * T ** k
            rows.append(row + [mp.re(w), -mp.im(w)])
        return mp.matrix(rows)


def conditioning():
    import numpy as np
    print("| tc [s] | cond2 odd 4x4 (paper) | cond2 odd 5x5 (smooth) | Skeel cond 4x4 | Skeel cond 5x5 |")
    print("|---:|---:|---:|---:|---:|")
    for tc in (1, 2, 5, 10, 20, 30, 60, 120, 600):
        out = []
        for smooth in (False, True):
            A = odd_system(tc, smooth)
            with mp.workdps(40):
                Ai = A ** -1
                n = A.rows
                skeel = max(mp.fsum(mp.fsum(abs(Ai[i, k]) * abs(A[k, j]) for k in range(n)) for j in range(n))
                            for i in range(n))
            out.append((np.linalg.cond(np.array(A.tolist(), dtype=float)), float(skeel)))
        print(f"| {tc} | {out[0][0]:.3g} | {out[1][0]:.3g} | {out[0][1]:.3g} | {out[1][1]:.3g} |")


def main():
    if "--conditioning" in sys.argv:
        conditioning()
        return
    rows = []
    for machine in ("bridge", "harbour"):
        base = plan(machine)
        tc, xk, zk = base["tc"], base["parameters"]["xk"], base["parameters"]["zk"]
        refs = {"paper": PaperRef(tc, xk, zk), "smooth": SmoothRef(tc, xk, zk)}
        for prog in ("paper", "smooth"):
            j = plan(machine, "--programme", prog)
            auto = plan(machine, "--programme", prog, "--tc", "auto")
            jp = costs(refs[prog], False)
            js = costs(refs[prog], True)
            limited = []
            for r in RATE_LIMITS[machine]:
                res = plan(machine, "--programme", prog, "--tc", "auto", RATE_OPTION[machine], repr(r))
                limited.append(f"{res['tc']:.2f}" if isinstance(res, dict) else "infeasible")
            rows.append((machine, prog, jp, js, j["peaks"][FORCE_NAME[machine]]["value"],
                         j["setpoint_rates"][RATE_NAME[machine]]["value"], auto["tc"], auto["binding_limit"], limited))
    print("Costs and peaks at each machine's crane.ini example (tc = 20 s); rates on the check grid tc/2000 "
          "(10 ms at 20 s) with the one-sided rate at the joints.\n")
    print("| machine | programme | J_paper x-part | J_paper | J_smooth x-part | J_smooth | peak force/torque | "
          "peak rate | shortest safe tc [s] (binding) | ... with rate limit |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---|---|")
    for m, p, jp, js, f, r, t, b, lim in rows:
        unit, runit = ("N", "N/s") if m == "bridge" else ("N m", "N m/s")
        lims = ", ".join(f"{v:.3g} {runit}: {x}" for v, x in zip(RATE_LIMITS[m], lim))
        print(f"| {m} | {p} | {jp[0]:.5f} | {jp[1]:.5f} | {js[0]:.5f} | {js[1]:.5f} | {f:.4g} {unit} | {r:.4g} {runit} | "
              f"{t:.3f} ({b}) | {lims} |")


if __name__ == "__main__":
    main()
