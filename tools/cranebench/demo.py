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
               scenario per run, ``closed_loop_scenario``): crane-runtime + sim_plant over real vcan
               (host vcan0 or the project's QEMU VM, one boot, the runs in parallel), lock-step,
               three full automatic cycles (out, discharge, back) of each run, lcm-logger capturing
               the telemetry; then on the host: plots, per-phase metrics (cranebench.analysis).
               The bridge runs the real grab cycle (bench/scenarios/bridge_real_cycle.toml: dig with a
               seeded fill, transfer, discharge with the grab opening, empty return, the load cell on
               CAN and the runtime planning with the measured mass; the shipped runtime.ini's
               empty_grab_mass), once at the shipped tc and once at the runtime's shortest cycle
               (the settings of bench/scenarios/bridge_shortest_cruise.toml: tc = auto, programme =
               smooth, lift = cruise, 80 % utilisation, the returns' hoist lead and position weight);
               the harbour crane its constant-mass cycle;
  5. report    out/demo/summary.json (per cycle true / measured mass and cargo, tonnes and cycles per
               hour for both bridge runs side by side) and short tables on stdout.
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
from . import runini
from . import scenario as runner
from .paths import ROOT

MACHINES = ("bridge", "harbour")
HOLD_TIME = 2.0   # [control] hold_time of the demo: HANDBACK's active hold (the 5 s settle window follows)
DIRECTIONS = ("transfer", "return")
REAL_CYCLE = ROOT / "bench" / "scenarios" / "bridge_real_cycle.toml"
SHORTEST_CYCLE = ROOT / "bench" / "scenarios" / "bridge_shortest_cruise.toml"
SHORTEST = "bridge_shortest"    # the bridge's real cycle at the runtime's shortest safe tc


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


def shortest_cycle_keys(path: Path = SHORTEST_CYCLE) -> tuple[dict, dict, dict]:
    """The shortest safe cycle's settings, from their one description (bench/scenarios/
    bridge_shortest_cruise.toml; harbour_shortest.toml for the harbour crane): its [cycles] tc, its
    [runtime_ini.cycle] and its [runtime_ini.control] keys but feedback and hold_time (the run's
    own). The end points stay the run's own, so the shortest cycle moves what the tc = 20 s cycle
    moves (both clear of crane.ini's coaming, docs/RUNTIME.md "The end points and the coaming")."""
    fast = runner.read_file(path)
    rt = fast.get("runtime_ini", {})
    control = {k: v for k, v in rt.get("control", {}).items() if k not in ("feedback", "hold_time")}
    return {"tc": fast["cycles"]["tc"]}, dict(rt.get("cycle", {})), control


def real_cycle_scenario(name: str, period: float, substeps: int, feedback: str, shortest: bool = False) -> dict:
    """The bridge's real grab cycle: bench/scenarios/bridge_real_cycle.toml (one description of it),
    with the shipped runtime.ini's empty_grab_mass for the runtime and the plant's empty grab (the
    runner's default would be the full mass), the demo's period, feedback and hold. shortest: at the
    runtime's shortest safe cycle (shortest_cycle_keys: tc = auto, smooth programme, cruise lift)."""
    doc = runner.read_file(REAL_CYCLE)
    egm = float(runini.reference_value("cycle", "empty_grab_mass"))
    rt = doc.setdefault("runtime_ini", {})
    rt.setdefault("cycle", {})["empty_grab_mass"] = egm
    rt["control"] = {**rt.get("control", {}), "feedback": machine_feedback(feedback, "bridge"), "hold_time": HOLD_TIME}
    doc.setdefault("plant", {}).setdefault("grab", {})["empty_mass"] = egm
    doc.update(name=name, period=period, substeps=substeps)
    if shortest:
        cycles, cycle, control = shortest_cycle_keys()
        doc["cycles"] = {**doc.get("cycles", {}), **cycles}
        rt["cycle"].update(cycle)
        rt["control"].update(control)
    return doc


def closed_loop_scenario(machine: str, period: float, substeps: int, feedback: str) -> dict:
    """The demo's run of one machine as a crane-scenario document: three full automatic cycles; the
    bridge's is the real grab cycle (real_cycle_scenario), the harbour crane's carries a constant mass."""
    if machine == "bridge":
        return real_cycle_scenario(machine, period, substeps, feedback)
    fb = machine_feedback(feedback, machine)
    return {"machine": machine, "name": machine, "period": period, "substeps": substeps,
            "cycles": {"count": 3}, "runtime_ini": {"control": {"feedback": fb, "hold_time": HOLD_TIME}}}


def closed_loop_docs(period: float, substeps: int, feedback: str) -> list[dict]:
    """The runs of the closed-loop step: both machines, then the bridge at its shortest cycle."""
    return [*(closed_loop_scenario(m, period, substeps, feedback) for m in MACHINES),
            real_cycle_scenario(SHORTEST, period, substeps, feedback, shortest=True)]


def closed_loop_runs(out: Path, period: float, substeps: int, feedback: str) -> list[dict]:
    run = out / "closed_loop"
    return [runner.prepare(runner.validate(d, f"demo {d['name']}", d["name"]), run, index=i)
            for i, d in enumerate(closed_loop_docs(period, substeps, feedback))]


def throughput(res: dict) -> dict:
    """The bridge's throughput at the shipped tc and at its shortest safe cycle, side by side."""
    out = {}
    for key, m in (("shipped_tc", res["machines"].get("bridge", {})), ("shortest", res.get("shortest_cycle", {}))):
        g = m.get("grab")
        if g:
            out[key] = {"tc": m.get("tc_s"), "move_time_s": [c["move_time_s"] for c in g["cycles"]],
                        **{k: g[k] for k in ("cycles_per_hour", "tonnes_per_hour", "tonnes_per_hour_rated",
                                             "cargo_kg", "time_s", "cycles_counted", "rated_cargo_kg")}}
    return out


def closed_loop_step(build: Path, out: Path, period: float, substeps: int, feedback: str, reuse: bool = False,
                     vcan: bool = True) -> dict:
    specs = closed_loop_runs(out, period, substeps, feedback)
    for s in specs:
        runner.check_config(s, build)
    print(f"closed loop: {', '.join(s['machine'] + ' ' + str(s['cycles']) + ' scans' for s in specs)} "
          f"({period * 1e3:.0f} ms), " + ("lock-step over vcan; starting (VM boot + python start-up ~1-2 min)"
                                          if vcan else "offline (memory port)"), flush=True)
    tels = {}
    main_specs = [s for s in specs if s["name"] != SHORTEST]
    short = [s for s in specs if s["name"] == SHORTEST]
    if reuse and vcan and all(Path(s["trace"]).exists() and Path(s["lcmlog"]).exists() for s in specs):
        rc = 0      # --reuse: analyse the last run's files again (no VM)
        prev = json.loads((out / "summary.json").read_text()).get("closed_loop", {}) if (out / "summary.json").exists() else {}
        wall = prev.get("wall_s", 0.0)
    else:
        # the shortest-cycle run in a boot of its own: a third plant starting in the TCG VM while
        # two runs load it missed the runner's start-up timeout (2 min) on a loaded host
        rc, wall, tels = runner.execute(main_specs, out / "closed_loop", build, vcan=vcan)
        rc2, wall2, tels2 = runner.execute(short, out / "closed_loop", build, vcan=vcan)
        rc, wall, tels = max(rc, rc2), wall + wall2, {**tels, **tels2}
    res = runner.summarise(main_specs, build, rc, wall, tels, vcan=vcan)
    res["feedback"] = feedback
    # the shortest cycle is a second bridge run: its own summary (machines are keyed by machine)
    res["shortest_cycle"] = {"name": SHORTEST, "transfer_tc": "auto", "return_tc": "auto", "programme": "smooth",
                             "lift": "cruise",
                             **runner.summarise(short, build, rc, wall, tels, vcan=vcan)["machines"]["bridge"]}
    for s in specs:
        m = res["shortest_cycle"] if s["name"] == SHORTEST else res["machines"][s["machine"]]
        if "error" not in m and Path(s["lcmlog"]).exists():     # the plots read the LCM log (vcan runs)
            m["figures"] = analysis.plot_run(s, build, out)
    res["throughput"] = throughput(res)
    return res


def print_closed_table(res: dict) -> None:
    runner.print_closed_table({k: v for k, v in res.items() if k not in ("shortest_cycle", "throughput")})
    short = res.get("shortest_cycle")
    if short:
        print(f"\nthe bridge at its shortest safe cycle (tc = auto, programme = smooth, lift = cruise, 80 % of every limit):")
        runner.print_closed_table({**res, "machines": {"bridge": short}})
    print_grab_table(res)


def _kg(v) -> str:
    return "-" if v is None else f"{v:9.0f}"


def print_grab_table(res: dict) -> None:
    runs = [("tc " + ("%g s" % m["tc_s"] if isinstance(m.get("tc_s"), (int, float)) else "auto"), m)
            for m in (res["machines"].get("bridge"), res.get("shortest_cycle")) if m and m.get("grab")]
    if not runs:
        return
    print("\nreal grab cycle (bridge; masses in kg: true / measured by the load cell):")
    print(f"{'run':9s} {'cyc':>3s} {'full true':>9s} {'measured':>9s} {'empty true':>10s} {'measured':>9s} "
          f"{'cargo':>9s} {'move [s]':>8s} {'period [s]':>10s}")
    for name, m in runs:
        for c in m["grab"]["cycles"]:
            per = "-" if c["cycle_period_s"] is None else f"{c['cycle_period_s']:10.2f}"
            print(f"{name:9s} {c['cycle']:3d} {_kg(c['true_full_mass_kg'])} {_kg(c['measured_full_mass_kg'])} "
                  f"{_kg(c['true_empty_mass_kg']):>10s} {_kg(c['measured_empty_mass_kg'])} {_kg(c['cargo_kg'])} "
                  f"{c['move_time_s']:8.2f} {per:>10s}")
    print(f"{'run':9s} {'cargo [t]':>9s} {'time [s]':>9s} {'cycles/h':>9s} {'t/h':>7s} {'t/h at rated cargo':>19s}")
    for name, m in runs:
        g = m["grab"]
        f = lambda v, fmt: "-" if v is None else format(v, fmt)  # noqa: E731
        print(f"{name:9s} {g['cargo_kg'] / 1e3:9.2f} {g['time_s']:9.2f} {f(g['cycles_per_hour'], '9.1f')} "
              f"{f(g['tonnes_per_hour'], '7.1f')} {f(g['tonnes_per_hour_rated'], '19.1f')}")
    print("(period: from the transfer's start until the next start can be accepted: HANDBACK over, the grab "
          "closed on the next fill, one load-cell window at rest; docs/DEMO.md)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Plan the paper's bridge and the default harbour crane, write figures "
                                             "and out/demo/summary.json.")
    ap.add_argument("--build", default=str(ROOT / "build"), help="CMake build directory [build]")
    ap.add_argument("--out", default=str(ROOT / "out" / "demo"), help="output directory [out/demo]")
    ap.add_argument("--no-closed-loop", action="store_true", help="planning part only")
    ap.add_argument("--reuse", action="store_true", help="analyse the last closed-loop run again (no VM run)")
    ap.add_argument("--offline", action="store_true",
                    help="closed loop over the offline path (crane-offline-loop, memory port; no vcan, no VM)")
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
                                                                    args.feedback, args.reuse, not args.offline)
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
