#!/usr/bin/env python3
"""The cia402 bus profile against the native one on the same closed-loop runs (issue 16).

Reads two output directories of ``bench/bench_control.py`` (the same runs, one with
``--ini can.profile=cia402``; offline or over vcan), and for every run and every phase end (the
last scan of each phase the runtime's telemetry reports; over vcan, where the bench keeps only the
LCM log, the phase ends of the run's schedule) compares the plant's true payload position (x, z) and
rope angle psi. Target: |dx|, |dz| <= 1 mm and |dpsi| <= 0.005 deg at every phase end.

Usage: compare_profiles.py NATIVE_DIR CIA402_DIR [--markdown]   (exit 1 when a run misses the target)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

POS_TOL, ANGLE_TOL_DEG = 1e-3, 0.005


def phase_ends(phase: np.ndarray) -> list[int]:
    """Scan indices of the last scan of each phase (and the run's last scan)."""
    ends = [int(i) for i in np.nonzero(np.diff(phase) != 0)[0]]
    return ends + [len(phase) - 1]


def scheduled_ends(d: Path, run: str) -> list[int]:
    """The vcan bench keeps no telemetry arrays: the phase ends of the run's schedule (spec.json)."""
    spec = json.loads((d / "spec.json").read_text())
    sched = [r for r in spec["runs"] if r["name"] == run][0]["schedule"]
    return sorted({int(e["end"]) - 1 for e in sched})


def compare(native: Path, cia: Path, run: str) -> dict:
    rn, rc = (np.load(d / f"{run}_trace.npz") for d in (native, cia))
    if (native / f"{run}_telemetry.npz").exists():
        tn, tc = (np.load(d / f"{run}_telemetry.npz") for d in (native, cia))
        if not np.array_equal(tn["phase"], tc["phase"]):
            diff = int(np.argmax(tn["phase"] != tc["phase"])) if len(tn["phase"]) == len(tc["phase"]) else -1
            return {"run": run, "ok": False, "why": f"phase sequences differ (first at scan {diff})"}
        ends = phase_ends(tn["phase"])
    else:
        ends = scheduled_ends(native, run)
        if ends != scheduled_ends(cia, run):
            return {"run": run, "ok": False, "why": "the runs' schedules differ"}
    worst = {"dx": 0.0, "dz": 0.0, "dpsi_deg": 0.0, "ends": 0}
    for k in ends:
        i = k + 1          # the trace has the initial state first: sample k + 1 is after scan k
        if i >= len(rn["t"]) or i >= len(rc["t"]):
            continue
        worst["dx"] = max(worst["dx"], abs(float(rn["payload_x"][i] - rc["payload_x"][i])))
        worst["dz"] = max(worst["dz"], abs(float(rn["payload_z"][i] - rc["payload_z"][i])))
        worst["dpsi_deg"] = max(worst["dpsi_deg"], math.degrees(abs(float(rn["psi"][i] - rc["psi"][i]))))
        worst["ends"] += 1
    ok = worst["dx"] <= POS_TOL and worst["dz"] <= POS_TOL and worst["dpsi_deg"] <= ANGLE_TOL_DEG
    return {"run": run, "ok": ok, "why": "", **worst}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("native", type=Path)
    ap.add_argument("cia402", type=Path)
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args(argv)
    runs = sorted(p.name[: -len("_trace.npz")] for p in a.native.glob("*_trace.npz"))
    rows = [compare(a.native, a.cia402, r) for r in runs if (a.cia402 / f"{r}_trace.npz").exists()]
    if a.markdown:
        print("| run | phase ends | max dx [mm] | max dz [mm] | max dpsi [deg] | within 1 mm / 0.005 deg |")
        print("|---|---|---|---|---|---|")
    for r in rows:
        if r["why"]:
            line = f"{r['run']}: {r['why']}"
            print(f"| {r['run']} | - | - | - | - | no: {r['why']} |" if a.markdown else line)
        elif a.markdown:
            print(f"| {r['run']} | {r['ends']} | {1e3 * r['dx']:.3f} | {1e3 * r['dz']:.3f} | {r['dpsi_deg']:.5f} | "
                  f"{'yes' if r['ok'] else 'NO'} |")
        else:
            print(f"{r['run']:<22} ends {r['ends']:3d}  dx {1e3 * r['dx']:8.3f} mm  dz {1e3 * r['dz']:8.3f} mm  "
                  f"dpsi {r['dpsi_deg']:.5f} deg  {'ok' if r['ok'] else 'MISSED'}")
    missed = [r["run"] for r in rows if not r["ok"]]
    print(f"{len(rows) - len(missed)} of {len(rows)} runs within the target", file=sys.stderr)
    return 1 if missed or not rows else 0


if __name__ == "__main__":
    sys.exit(main())
