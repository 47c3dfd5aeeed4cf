#!/usr/bin/env python3
"""The project's demo (make demo): plan the seed paper's machines and show the result.

    .venv/bin/python tools/demo.py --build build --out out/demo

Steps (each a function, so later issues can add the closed-loop simulation as further steps):
  1. plan      the paper's unloading-bridge example and the default harbour-crane example
               (config/crane.ini), both directions (the return starts at the hopper and goes back by
               (-xk, -zk): the time reversal of the transfer), at the configured tc, crane-plan --format json;
  2. shortest  the shortest safe tc of each machine and direction within the drive and sway limits
               (crane-plan --tc auto);
  3. figures   the paper's Figs. 3a-3f, 4, 5 and the harbour drives figure (tools/plot_paper_figs.py),
               for both directions;
  4. report    out/demo/summary.json and a short table on stdout.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import plot_paper_figs  # noqa: E402

MACHINES = ("bridge", "harbour")
DIRECTIONS = ("transfer", "return")


@dataclass
class Plan:
    machine: str
    direction: str
    summary: dict          # crane-plan --format json at the configured tc
    shortest: dict         # crane-plan --tc auto --format json
    figures: list[str] = field(default_factory=list)


class CranePlanCli:
    def __init__(self, build: Path):
        self.exe = build / "bin" / "crane-plan"
        if not self.exe.is_file():
            raise SystemExit(f"{self.exe} not found: build first (make build)")

    def json(self, machine: str, *args: str) -> dict:
        cmd = [str(self.exe), machine, "--format", "json", *args]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed: {proc.stderr.strip()}")
        return json.loads(proc.stdout)


def direction_args(cli: CranePlanCli, machine: str, direction: str) -> list[str]:
    """The transfer runs vessel -> hopper with the configured (xk, zk); the return runs back from the
    hopper, i.e. starts at (x0 + xk, z0 + zk) with displacement (-xk, -zk)."""
    if direction == "transfer":
        return ["--direction", "transfer"]
    p = cli.json(machine)["parameters"]
    return ["--direction", "return", "--x0", repr(p["x0"] + p["xk"]), "--z0", repr(p["z0"] + p["zk"]),
            "--xk", repr(-p["xk"]), "--zk", repr(-p["zk"])]


def plan_all(cli: CranePlanCli) -> list[Plan]:
    plans = []
    for machine in MACHINES:
        for direction in DIRECTIONS:
            args = direction_args(cli, machine, direction)
            summary = cli.json(machine, *args)
            shortest = cli.json(machine, *args, "--tc", "auto")
            plans.append(Plan(machine, direction, summary, shortest))
    return plans


def make_figures(build: Path, out: Path, plans: list[Plan]) -> None:
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    exe = build / "bin" / "crane-plan"
    for direction in DIRECTIONS:
        bridge = [str(p) for p in plot_paper_figs.bridge_figures(exe, figdir, direction, 0.01)]
        harbour = [str(plot_paper_figs.harbour_figure(exe, figdir, direction, 0.01))]
        for p in plans:
            if p.direction == direction:
                p.figures = bridge if p.machine == "bridge" else harbour


def _peaks(summary: dict) -> dict:
    return {name: {"value": v["value"], "time": v["time"], "limit": v["limit"], "utilisation": v["value"] / v["limit"]}
            for name, v in summary["peaks"].items()}


def summary_json(plans: list[Plan], out: Path) -> Path:
    doc = {"description": "crane-plan results for the seed paper's bridge example and the default harbour crane "
                          "(config/crane.ini); 'planned' at the configured tc, 'shortest_safe' with --tc auto",
           "plans": []}
    for p in plans:
        s, a = p.summary, p.shortest
        doc["plans"].append({
            "machine": p.machine, "direction": p.direction,
            "planned": {"tc": s["tc"], "tau": s["tau"], "J": s["J"], "peaks": _peaks(s),
                        "binding_limit": s["binding_limit"], "utilisation": s["utilisation"]},
            "shortest_safe": {"tc": a["tc"], "tau": a["tau"], "J": a["J"], "binding_limit": a["binding_limit"],
                              "utilisation": a["utilisation"], "peaks": _peaks(a)},
            "parameters": s["parameters"], "figures": p.figures})
    path = out / "summary.json"
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return path


def print_table(plans: list[Plan]) -> None:
    print(f"{'machine':8s} {'direction':9s} {'tc [s]':>7s} {'tau [s]':>7s} {'J':>8s} {'binding limit':>17s} "
          f"{'use':>6s} | {'shortest safe tc':>16s} {'binding limit':>17s}")
    for p in plans:
        s, a = p.summary, p.shortest
        print(f"{p.machine:8s} {p.direction:9s} {s['tc']:7.2f} {s['tau']:7.2f} {s['J']:8.4f} {s['binding_limit']:>17s} "
              f"{100 * s['utilisation']:5.1f}% | {a['tc']:14.3f} s {a['binding_limit']:>17s}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Plan the paper's bridge and the default harbour crane, write figures "
                                             "and out/demo/summary.json.")
    ap.add_argument("--build", default=str(ROOT / "build"), help="CMake build directory [build]")
    ap.add_argument("--out", default=str(ROOT / "out" / "demo"), help="output directory [out/demo]")
    args = ap.parse_args(argv)
    build, out = Path(args.build).resolve(), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cli = CranePlanCli(build)
    plans = plan_all(cli)
    make_figures(build, out, plans)
    path = summary_json(plans, out)
    print_table(plans)
    print(f"wrote {path} and {len({f for p in plans for f in p.figures})} figures in {out / 'figures'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
