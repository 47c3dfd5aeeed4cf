#!/usr/bin/env python3
"""Planner benchmark: instructions and wall-clock time per solve and per tick, against numpy/scipy.

    .venv/bin/python bench/bench_planner.py --build build [--json out.json]

C side (build/bin/bench_planner, bench/bench_planner.c):
  * instructions per operation: valgrind --tool=callgrind runs `bench_planner MODE N` and
    `bench_planner MODE 0`; (Ir(N) - Ir(0)) / N removes start-up and the one solve the program does
    before the loop. Callgrind counts are deterministic, so one run each is enough.
  * wall clock: `bench_planner MODE N` with N large, best of several runs (ns/op, CLOCK_MONOTONIC).
Python side, in the same run (timeit, best of several repeats):
  * the same 4x4 odd-basis system built and solved with numpy.linalg.solve, and the paper's 8x8
    raw-exponential system with numpy and with scipy.linalg.solve;
  * one tick (x..x'''', z..z'''', psi, S, rope, trolley, F_d at one instant) written in numpy.
Targets (issue 2): solve <= 5000 instructions, tick <= 1500 instructions, C >= 1000x faster than numpy.
With --strict, exit status 1 when a target is missed (the numbers are printed either way).
"""
from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np
import scipy.linalg

ROOT = Path(__file__).resolve().parents[1]
TARGET_SOLVE_IR = 5000
TARGET_TICK_IR = 1500
#: issue 13: every solve and tick of the new programmes and lifts within 2000 instructions, and the
#: shaped shortest-cycle search within twice the overlap search's instructions
ISSUE13_MODES = ("solve-smooth", "tick-smooth", "tick-overlap", "solve-shape", "tick-cruise")
TARGET_ISSUE13_IR = 2000
TARGET_SEARCH_RATIO = 2.0
TARGET_SPEEDUP = 1000.0
A = math.sqrt(3.0) / 2.0
RHO, SIG = complex(A, 0.5), complex(-A, 0.5)
# the paper's bridge example (config/crane.ini [bridge]); bench_planner.c uses the same defaults
XK, ZK, TC, ZT, M1, M, G = 9.0, 8.0, 20.0, 17.0, 15000.0, 12500.0, 9.81


# --- C -------------------------------------------------------------------------------------------
def callgrind_ir(exe: Path, mode: str, n: int) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        proc = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(exe), mode, str(n)],
                              capture_output=True, text=True, check=True)
        m = re.search(r"Collected : (\d+)", proc.stderr)
        if not m:
            raise RuntimeError(f"no callgrind total in: {proc.stderr[-500:]}")
        return int(m.group(1))


def instructions_per_op(exe: Path, mode: str, n: int) -> float:
    return (callgrind_ir(exe, mode, n) - callgrind_ir(exe, mode, 0)) / n


def breakdown(exe: Path, mode: str, n: int, top: int = 12) -> list[tuple[str, float]]:
    """Self instructions per operation of the busiest functions (callgrind_annotate)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(exe), mode, str(n)],
                       capture_output=True, text=True, check=True)
        text = subprocess.run(["callgrind_annotate", str(out)], capture_output=True, text=True, check=True).stdout
    rows = []
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+(\S+?):(\S+)", line)
        if m and "PROGRAM TOTALS" not in line:
            rows.append((m.group(3), int(m.group(1).replace(",", "")) / n))
    return rows[:top]


def wall_ns(exe: Path, mode: str, n: int, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        out = subprocess.run([str(exe), mode, str(n)], capture_output=True, text=True, check=True).stdout.split()
        best = min(best, float(out[2]))
    return best


# --- numpy references ------------------------------------------------------------------------------
def numpy_solve_4x4(tc: float) -> np.ndarray:
    """The library's odd-basis system (rows T^k d^k/ds^k at s = T), built and solved in numpy."""
    T = 0.5 * tc
    e2 = np.exp(-2.0 * A * T)
    sh, ch = (1.0 - e2) / (1.0 + e2), (1.0 + e2) / (1.0 + e2)
    c, s = np.cos(0.5 * T), np.sin(0.5 * T)
    k = np.arange(4)
    rot = np.exp(1j * k * np.pi / 6)
    z = np.where(k % 2 == 0, sh * c + 1j * ch * s, ch * c + 1j * sh * s) * rot * T**k
    a = np.column_stack([[1.0, 1.0, 0.0, 0.0], [1.0, 3.0, 6.0, 6.0], z.real, -z.imag])
    return np.linalg.solve(a, np.array([0.5, 0.0, 0.0, 0.0]))


def _raw_rows(t: float) -> np.ndarray:
    k = np.arange(4)[:, None]
    e1, e2 = np.exp(RHO * t) * RHO ** k, np.exp(SIG * t) * SIG ** k
    poly = np.array([[t**3, t**2, t, 1.0], [3 * t**2, 2 * t, 1.0, 0.0], [6 * t, 2.0, 0.0, 0.0], [6.0, 0.0, 0.0, 0.0]])
    return np.hstack([e1.real, e2.real, e1.imag, e2.imag, poly])


def numpy_solve_8x8(tc: float, solver=np.linalg.solve) -> np.ndarray:
    a = np.vstack([_raw_rows(0.0), _raw_rows(tc)])
    return solver(a, np.array([0.0, 0.0, 0.0, 0.0, XK, 0.0, 0.0, 0.0]))


def numpy_tick(coef: np.ndarray, t: float) -> float:
    """One bridge tick in numpy: payload derivatives 0..4 (odd basis), rope angle and force,
    trolley and rope, F_d (the same maths as crane_machine_eval for the bridge, transfer)."""
    c1, c3, wr, wi = coef
    T = 0.5 * TC
    s = t - T
    sig = s / T
    k = np.arange(5)
    r = np.exp(1j * np.pi / 6)
    ep, em = np.exp(A * (s - T)), np.exp(-A * (s + T))
    norm = 1.0 / (1.0 + np.exp(-2 * A * T))
    sinh_rs = 0.5 * ((ep * np.exp(0.5j * s)) - em * np.exp(-0.5j * s)) * 2 * norm
    cosh_rs = 0.5 * ((ep * np.exp(0.5j * s)) + em * np.exp(-0.5j * s)) * 2 * norm
    hyp = np.where(k % 2 == 0, sinh_rs, cosh_rs) * r**k
    poly = np.array([0.5 + c1 * sig + c3 * sig**3, (c1 + 3 * c3 * sig**2) / T, 6 * c3 * sig / T**2, 6 * c3 / T**3, 0.0])
    x = XK * (poly + (wr + 1j * wi) * hyp).real
    u = min(t / T, 1.0)
    zp = np.array([10 * u**3 - 15 * u**4 + 6 * u**5, (30 * u**2 - 60 * u**3 + 30 * u**4) / T,
                   (60 * u - 180 * u**2 + 120 * u**3) / T**2, (60 - 360 * u + 360 * u**2) / T**3, (-360 + 720 * u) / T**4])
    z = ZK * zp * (t < T)
    X, Z, X1, Z1, X2, Z2 = x[2], z[2] + G, x[3], z[3], x[4], z[4]
    s2 = X * X + Z * Z
    num, dots = X1 * Z - X * Z1, X * X1 + Z * Z1
    psi = np.arctan2(X, Z)
    psid = num / s2
    psidd = (X2 * Z - X * Z2) / s2 - 2 * num * dots / s2**2
    h0, h1, h2 = ZT - z[0], -z[1], -z[2]
    tn, sec = np.tan(psi), 1.0 / np.cos(psi)
    xidd = x[2] + h2 * tn + 2 * h1 * sec**2 * psid + h0 * sec**2 * (2 * tn * psid**2 + psidd)
    return float(M1 * xidd + M * x[2])


def best_of(fn, number: int, repeat: int = 5) -> float:
    """ns per call, best of `repeat` timeit runs."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e9


def main() -> int:
    ap = argparse.ArgumentParser(description="planner benchmark (see the module docstring)")
    ap.add_argument("--build", default=str(ROOT / "build"), help="CMake build directory [build]")
    ap.add_argument("--n-callgrind", type=int, default=20000, help="iterations under callgrind")
    ap.add_argument("--searches", action="store_true",
                    help="also count one shortest-cycle search, overlap against cruise + time units (~1 min each)")
    ap.add_argument("--n-wall", type=int, default=2_000_000, help="iterations per wall-clock run")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--annotate", action="store_true", help="print where the instructions go")
    ap.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    args = ap.parse_args()
    exe = Path(args.build) / "bin" / "bench_planner"
    if not exe.is_file():
        print(f"{exe} not found: build first (make build)", file=sys.stderr)
        return 2
    if shutil.which("valgrind") is None:
        print("valgrind not found (apt-get install valgrind)", file=sys.stderr)
        return 2

    res = {
        "c_solve_ir": instructions_per_op(exe, "solve", args.n_callgrind),
        "c_tick_ir": instructions_per_op(exe, "tick", args.n_callgrind),
        "c_solve_ns": wall_ns(exe, "solve", args.n_wall, 5),
        "c_tick_ns": wall_ns(exe, "tick", args.n_wall, 5),
    }
    coef = numpy_solve_4x4(TC)
    # cross-check the numpy references against each other before timing them: same path
    raw = numpy_solve_8x8(TC)
    t = 7.3
    x_raw = float((_raw_rows(t)[0] @ raw))
    c1, c3, wr, wi = coef
    s = t - TC / 2
    sinh = np.sinh(complex(A, 0.5) * s) / np.cosh(A * TC / 2)
    x_odd = XK * (0.5 + c1 * s / (TC / 2) + c3 * (s / (TC / 2)) ** 3 + ((wr + 1j * wi) * sinh).real)
    assert abs(x_raw - x_odd) < 1e-9, (x_raw, x_odd)
    # ... and the numpy tick computes what the C tick computes (F_d of the CLI at a tick)
    cli = Path(args.build) / "bin" / "crane-plan"
    rows = subprocess.run([str(cli), "bridge", "--dt", "0.5"], capture_output=True, text=True, check=True).stdout
    header, *lines = rows.strip().split("\n")
    row = dict(zip(header.split(","), map(float, lines[15].split(","))))
    assert abs(numpy_tick(coef, row["t"]) - row["Fd"]) < 1e-9 * abs(row["Fd"]), (numpy_tick(coef, row["t"]), row)

    a4 = np.random.default_rng(1).standard_normal((4, 4)) + 4 * np.eye(4)
    b4 = np.ones(4)
    res["np_linalg_solve4_only_ns"] = best_of(lambda: np.linalg.solve(a4, b4), 5000)
    res["np_solve4_ns"] = best_of(lambda: numpy_solve_4x4(TC), 2000)
    res["np_solve8_ns"] = best_of(lambda: numpy_solve_8x8(TC), 2000)
    res["scipy_solve8_ns"] = best_of(lambda: numpy_solve_8x8(TC, scipy.linalg.solve), 2000)
    res["np_tick_ns"] = best_of(lambda: numpy_tick(coef, 7.3), 2000)
    res["ratio_solve4"] = res["np_solve4_ns"] / res["c_solve_ns"]
    res["ratio_solve8"] = res["np_solve8_ns"] / res["c_solve_ns"]
    res["ratio_tick"] = res["np_tick_ns"] / res["c_tick_ns"]

    print(f"{'operation':34s} {'instr/op':>10s} {'ns/op':>12s} {'numpy/C':>10s}")
    print(f"{'C solve (crane_trajectory_solve)':34s} {res['c_solve_ir']:10.0f} {res['c_solve_ns']:12.1f}")
    print(f"{'C tick (crane_machine_eval bridge)':34s} {res['c_tick_ir']:10.0f} {res['c_tick_ns']:12.1f}")
    print(f"{'numpy 4x4 odd basis build+solve':34s} {'':10s} {res['np_solve4_ns']:12.0f} {res['ratio_solve4']:10.0f}")
    print(f"{'numpy 8x8 raw basis build+solve':34s} {'':10s} {res['np_solve8_ns']:12.0f} {res['ratio_solve8']:10.0f}")
    print(f"{'scipy 8x8 raw basis build+solve':34s} {'':10s} {res['scipy_solve8_ns']:12.0f} "
          f"{res['scipy_solve8_ns'] / res['c_solve_ns']:10.0f}")
    print(f"{'numpy one tick':34s} {'':10s} {res['np_tick_ns']:12.0f} {res['ratio_tick']:10.0f}")
    print(f"{'(numpy.linalg.solve 4x4 call alone)':34s} {'':10s} {res['np_linalg_solve4_only_ns']:12.0f} "
          f"{res['np_linalg_solve4_only_ns'] / res['c_solve_ns']:10.0f}")
    for mode in ISSUE13_MODES:
        res[f"{mode}_ir"] = instructions_per_op(exe, mode, args.n_callgrind)
        print(f"{mode + ' (issue 13)':34s} {res[f'{mode}_ir']:10.0f}")
    if args.searches:
        for mode in ("search-overlap", "search-cruise"):
            res[f"{mode}_ir"] = instructions_per_op(exe, mode, 1)
            print(f"{mode + ' (one search)':34s} {res[f'{mode}_ir']:10.3e}")
        res["search_ratio"] = res["search-cruise_ir"] / res["search-overlap_ir"]
        print(f"{'search-cruise / search-overlap':34s} {res['search_ratio']:10.2f}")
    if args.annotate:
        for mode in ("solve", "tick"):
            print(f"\nself instructions per {mode} (callgrind_annotate, N = {args.n_callgrind}):")
            for fn, ir in breakdown(exe, mode, args.n_callgrind):
                print(f"  {ir:8.1f}  {fn}")

    missed = []
    for mode in ISSUE13_MODES:
        if res[f"{mode}_ir"] > TARGET_ISSUE13_IR:
            missed.append(f"{mode} {res[f'{mode}_ir']:.0f} > {TARGET_ISSUE13_IR} instructions")
    if args.searches and res["search_ratio"] > TARGET_SEARCH_RATIO:
        missed.append(f"search-cruise {res['search_ratio']:.2f}x the overlap search > {TARGET_SEARCH_RATIO}x")
    if res["c_solve_ir"] > TARGET_SOLVE_IR:
        missed.append(f"solve {res['c_solve_ir']:.0f} > {TARGET_SOLVE_IR} instructions")
    if res["c_tick_ir"] > TARGET_TICK_IR:
        missed.append(f"tick {res['c_tick_ir']:.0f} > {TARGET_TICK_IR} instructions")
    for key, what in (("ratio_solve4", "solve vs numpy 4x4"), ("ratio_solve8", "solve vs numpy 8x8"),
                      ("ratio_tick", "tick vs numpy")):
        if res[key] < TARGET_SPEEDUP:
            missed.append(f"{what}: {res[key]:.0f}x < {TARGET_SPEEDUP:.0f}x")
    res["missed"] = missed
    print("targets: solve <= %d instr, tick <= %d instr, >= %dx numpy: %s" % (
        TARGET_SOLVE_IR, TARGET_TICK_IR, TARGET_SPEEDUP, "all met" if not missed else "MISSED: " + "; ".join(missed)))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    return 1 if (missed and args.strict) else 0


if __name__ == "__main__":
    sys.exit(main())
