"""The project's demo (make demo): plan the seed paper's machines and show the result.

    .venv/bin/crane-demo --build build --out out/demo      (python -m cranebench.demo, the same)

Steps (each a function, so later issues can add the closed-loop simulation as further steps):
  1. plan      the paper's unloading-bridge example and the default harbour-crane example
               (config/crane.ini), both directions (the return starts at the hopper and goes back by
               (-xk, -zk): the time reversal of the transfer), at the configured tc, crane-plan --format json;
  2. shortest  the shortest safe tc of each machine and direction within the drive and sway limits
               (crane-plan --tc auto);
  3. figures   the paper's Figs. 3a-3f, 4, 5 and the harbour drives figure (cranebench.plots),
               for both directions;
  4. closed    the closed-loop bench through the scenario runner (cranebench.scenario: one generated
               scenario per machine, ``closed_loop_scenario``): crane-runtime + sim_plant over real vcan
               (host vcan0 or the project's QEMU VM, one boot, both machines in parallel), lock-step,
               three full automatic cycles (out, discharge, back) of each machine, lcm-logger capturing
               the telemetry; then on the host: plots, per-phase metrics (cranebench.analysis);
  5. report    out/demo/summary.json and short tables on stdout.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from . import analysis
from . import plots as plot_paper_figs
from . import scenario as runner
from .paths import ROOT

MACHINES = ("bridge", "harbour")
HOLD_TIME = 2.0   # [control] hold_time of the demo: HANDBACK's active hold (the 5 s settle window follows)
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


def summary_json(plans: list[Plan], out: Path, closed: dict | None = None) -> Path:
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
    if closed is not None:
        doc["closed_loop"] = closed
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


def machine_feedback(feedback: str, machine: str) -> str:
    """auto: the bridge with its tracking feedback, the harbour crane with its joint servo only (its
    sway feedback is not validated yet, docs/CONTROL.md)."""
    if feedback == "auto":
        return "on" if machine == "bridge" else "off"
    return feedback


def closed_loop_scenario(machine: str, period: float, substeps: int, feedback: str) -> dict:
    """The demo's run of one machine as a crane-scenario document: three full automatic cycles."""
    fb = machine_feedback(feedback, machine)
    return {"machine": machine, "name": machine, "period": period, "substeps": substeps,
            "cycles": {"count": 3}, "runtime_ini": {"control": {"feedback": fb, "hold_time": HOLD_TIME}}}


def closed_loop_runs(out: Path, period: float, substeps: int, feedback: str) -> list[dict]:
    run = out / "closed_loop"
    return [runner.prepare(runner.validate(closed_loop_scenario(m, period, substeps, feedback), f"demo {m}", m),
                           run, index=i)
            for i, m in enumerate(MACHINES)]


def closed_loop_step(build: Path, out: Path, period: float, substeps: int, feedback: str, reuse: bool = False) -> dict:
    specs = closed_loop_runs(out, period, substeps, feedback)
    for s in specs:
        runner.check_config(s, build)
    print(f"closed loop: {', '.join(s['machine'] + ' ' + str(s['cycles']) + ' scans' for s in specs)} "
          f"({period * 1e3:.0f} ms), lock-step over vcan; starting (VM boot + python start-up ~1-2 min)", flush=True)
    if reuse and all(Path(s["trace"]).exists() and Path(s["lcmlog"]).exists() for s in specs):
        rc = 0      # --reuse: analyse the last run's files again (no VM)
        prev = json.loads((out / "summary.json").read_text()).get("closed_loop", {}) if (out / "summary.json").exists() else {}
        wall = prev.get("wall_s", 0.0)
    else:
        rc, wall, _ = runner.execute(specs, out / "closed_loop", build, vcan=True)
    res = runner.summarise(specs, build, rc, wall, {}, vcan=True)
    res["feedback"] = feedback
    for s in specs:
        m = res["machines"][s["machine"]]
        if "error" not in m:
            m["figures"] = analysis.plot_run(s, build, out)
    return res


print_closed_table = runner.print_closed_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Plan the paper's bridge and the default harbour crane, write figures "
                                             "and out/demo/summary.json.")
    ap.add_argument("--build", default=str(ROOT / "build"), help="CMake build directory [build]")
    ap.add_argument("--out", default=str(ROOT / "out" / "demo"), help="output directory [out/demo]")
    ap.add_argument("--no-closed-loop", action="store_true", help="planning part only")
    ap.add_argument("--reuse", action="store_true", help="analyse the last closed-loop run again (no VM run)")
    ap.add_argument("--period", type=float, default=0.02, help="closed loop scan period [s] (0.02: see docs/DEMO.md)")
    ap.add_argument("--substeps", type=int, default=2, help="plant RK4 substeps per scan")
    ap.add_argument("--feedback", choices=("auto", "on", "off"), default="auto",
                    help="runtime [control] feedback; auto: on for the bridge, off for the harbour crane (docs/DEMO.md)")
    args = ap.parse_args(argv)
    build, out = Path(args.build).resolve(), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cli = CranePlanCli(build)
    plans = plan_all(cli)
    make_figures(build, out, plans)
    try:
        closed = None if args.no_closed_loop else closed_loop_step(build, out, args.period, args.substeps,
                                                                    args.feedback, args.reuse)
    except runner.ScenarioFileError as e:
        print(f"demo: error: {e}", file=sys.stderr)
        return 2
    path = summary_json(plans, out, closed)
    print_table(plans)
    if closed is not None:
        print_closed_table(closed)
    print(f"wrote {path} and {len({f for p in plans for f in p.figures})} figures in {out / 'figures'}")
    if closed is not None and closed["exit_code"] != 0:
        print(f"closed loop failed (exit {closed['exit_code']})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
