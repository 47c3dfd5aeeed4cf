"""crane-scenario: run one documented scenario file through the closed loop and write its summary.

    crane-scenario run FILE --out DIR [--vcan] [--candump] [--build BUILD]

FILE (.toml or .json; every key but ``machine`` optional)::

    machine = "bridge"              # bridge | harbour
    name = "bridge_gust"            # file prefix in DIR [the file's stem]
    period = 0.02                   # scan period [s] (runtime [runtime] period, plant cycle)
    substeps = 2                    # plant RK4 substeps per scan

    [cycles]                        # automatic cycles: out to the hopper, DISCHARGE, back
    count = 3                       # 1..3
    start = [0.0, 0.0]              # the first cycle's start point (x, z) [m]; a cycle starts where
                                    # the previous one ended
    end_points = [[0.0, 0.0], [0.0, -1.0], [0.0, -2.0]]   # each cycle's vessel end point (x, z) [m]
    tc = 20.0                       # transfer and return time [s] [crane.ini tc], or "auto": the
                                    # runtime's shortest safe tc per phase (the phases' times are
                                    # then read from the runtime's telemetry)
    dwell = 5.0                     # DISCHARGE dwell [s]
    handback = 0.5                  # HANDBACK [s] (after the active hold)
    settle = 5.0                    # wait in WAIT_HANDOVER before the next start [s]
    stop_after = "settle"           # end the run after this phase of the last cycle:
                                    # transfer | discharge | return | settle

    [runtime_ini.control]           # overrides of runtime.ini keys (config/runtime.ini's sections)
    feedback = "on"
    hold_time = 2.0
    [crane_ini.bridge]              # overrides of crane.ini keys (config/crane.ini's sections):
    m = 15000.0                     # what runtime AND plant take as the crane

    [plant]                         # sim_plant's scenario format (sim_plant/scenario.py):
    seed = 7                        # the true plant: payload mass, rope-length error, gusts,
    [plant.payload]                 # friction, drive lags, sensor noise, CAN faults, ...
    mass = 15000.0
    [[plant.wind.gust]]
    start = 8.0
    duration = 4.0
    amplitude = 3000.0

Without --vcan the run is the offline path (build/bin/crane-offline-loop + the plant in-process,
cranebench.offline_loop); with --vcan crane-runtime + sim_plant over real vcan (host vcan0 or the
QEMU VM, cranebench.closed_loop). --candump writes DIR/<name>_candump.log (candump -L format).

DIR/summary.json: the schema of out/demo/summary.json's "closed_loop" part (cranebench.analysis):
per machine the phases (residual sway deg / cm, position error x / z, the same 5 s later, peaks,
energy), final_phase and the cause of a SAFE_STOP, frames, telemetry, timing.

A bad file (unknown key, wrong type, out-of-range value) exits with status 2 naming the key, its
value and the allowed range. Checked here: this file's own keys, the plant table (sim_plant's
scenario schema), runtime.ini / crane.ini override sections and keys (cranebench.runini); the
runtime.ini values' ranges are crane-runtime's own check (--check-config), run before the run.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from . import analysis, closed_loop, runini
from .paths import CRANE_INI, ROOT

PROG = "crane-scenario"
PHASE_ORDER = ("transfer", "discharge", "return", "settle")

NUM = lambda lo, hi, unit="": ("float", lo, hi, unit)  # noqa: E731
TOP = {"period": NUM(1e-4, 1.0, "s"), "substeps": ("int", 1, 1000, "")}
CYCLES = {"count": ("int", 1, len(closed_loop.END_POINTS), ""), "tc": NUM(0.1, 1000.0, "s"),
          "dwell": NUM(0.0, 1000.0, "s"), "handback": NUM(0.0, 1000.0, "s"), "settle": NUM(0.0, 1000.0, "s"),
          "start_delay": NUM(0.0, 1000.0, "s")}
POINT = NUM(-1000.0, 1000.0, "m")
# runtime.ini keys the runner writes from this file's own keys: set those instead
MANAGED = {("machine", "kind"): "machine", ("machine", "crane"): "crane_ini",
           ("runtime", "period"): "period", ("runtime", "timebase"): "(lock-step, fixed)",
           ("can", "interface"): "(the run's bus)", ("lcm", "url"): "(the run's LCM bus)",
           ("cycle", "transfer_tc"): "cycles.tc", ("cycle", "return_tc"): "cycles.tc",
           ("cycle", "dwell"): "cycles.dwell", ("cycle", "handback"): "cycles.handback",
           **{("cycle", f"end_{a}{i}"): "cycles.end_points" for i in range(3) for a in "xz"}}
MANAGED_PLANT = {"cycle": "period", "substeps": "substeps", "duration": "cycles"}
KEYS = ("machine", "name", "period", "substeps", "cycles", "runtime_ini", "crane_ini", "plant")


class ScenarioFileError(ValueError):
    """A bad scenario file: the message names the file, the key, its value and the allowed range."""


def _leaf(src, key, value, spec):
    from sim_plant.scenario import ScenarioError, check_leaf
    try:
        return check_leaf(src, key, value, spec)
    except ScenarioError as e:
        raise ScenarioFileError(str(e)) from None


def _point(src, key, v):
    if not (isinstance(v, list) and len(v) == 2):
        raise ScenarioFileError(f"{src}: {key} = {v!r} must be a point [x, z] (m)")
    return tuple(_leaf(src, f"{key}[{i}]", c, POINT) for i, c in enumerate(v))


def read_file(path: Path) -> dict:
    src = str(path)
    try:
        text = path.read_bytes()
    except OSError as e:
        raise ScenarioFileError(f"{src}: cannot read the scenario ({e.strerror})") from None
    try:
        if path.suffix == ".json":
            return json.loads(text)
        if path.suffix == ".toml":
            return tomllib.loads(text.decode("utf-8"))
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ScenarioFileError(f"{src}: syntax error: {e}") from None
    raise ScenarioFileError(f"{src}: unknown scenario format {path.suffix!r} (use .toml or .json)")


def validate(doc: dict, src: str, name: str = "scenario") -> dict:
    """The checked scenario with every default filled in (raises ScenarioFileError)."""
    from sim_plant.params import ConfigError, default_params
    from sim_plant.scenario import ScenarioError, check_resolvable, load_scenario_data
    if not isinstance(doc, dict):
        raise ScenarioFileError(f"{src}: the document must be a table")
    for k in doc:
        if k not in KEYS:
            raise ScenarioFileError(f"{src}: unknown key {k} (allowed: {', '.join(KEYS)})")
    machine = doc.get("machine")
    if machine not in ("bridge", "harbour"):
        raise ScenarioFileError(f"{src}: machine = {machine!r} must be \"bridge\" or \"harbour\"")
    name = doc.get("name", name)
    if not isinstance(name, str) or not name or not all(c.isalnum() or c in "_-." for c in name):
        raise ScenarioFileError(f"{src}: name = {name!r} must be a non-empty file prefix (letters, digits, _-.)")
    out = {"machine": machine, "name": name, "period": 0.02, "substeps": 2}
    for k, spec in TOP.items():
        if k in doc:
            out[k] = _leaf(src, k, doc[k], spec)
    cyc = doc.get("cycles", {})
    if not isinstance(cyc, dict):
        raise ScenarioFileError(f"{src}: cycles = {cyc!r} must be a table")
    c = {"count": 3, "dwell": 5.0, "handback": 0.5, "settle": 5.0, "start_delay": 0.5, "tc": None,
         "start": (0.0, 0.0), "end_points": closed_loop.END_POINTS, "stop_after": "settle"}
    for k, v in cyc.items():
        if k == "tc" and v == "auto":
            c[k] = "auto"   # the runtime's shortest safe tc per phase ([cycle] transfer_tc = return_tc = auto)
        elif k in CYCLES:
            c[k] = _leaf(src, f"cycles.{k}", v, CYCLES[k])
        elif k == "start":
            c[k] = _point(src, "cycles.start", v)
        elif k == "end_points":
            n = len(closed_loop.END_POINTS)
            if not isinstance(v, list) or not 1 <= len(v) <= n:
                raise ScenarioFileError(f"{src}: cycles.end_points = {v!r} must be a list of 1..{n} points [x, z]")
            pts = [_point(src, f"cycles.end_points[{i}]", p) for i, p in enumerate(v)]
            c[k] = tuple(pts + list(closed_loop.END_POINTS[len(pts):]))
        elif k == "stop_after":
            if v not in PHASE_ORDER:
                raise ScenarioFileError(f"{src}: cycles.stop_after = {v!r} must be one of {', '.join(PHASE_ORDER)}")
            c[k] = v
        else:
            raise ScenarioFileError(f"{src}: unknown key cycles.{k} (allowed: "
                                    f"{', '.join([*CYCLES, 'start', 'end_points', 'stop_after'])})")
    if "end_points" in cyc and len(cyc["end_points"]) < c["count"]:
        raise ScenarioFileError(f"{src}: cycles.end_points has {len(cyc['end_points'])} points for "
                                f"cycles.count = {c['count']}")
    out["cycles"] = c
    try:
        rt = runini.check_overrides(doc.get("runtime_ini", {}), runini.RUNTIME_INI, "runtime_ini")
        cr = runini.check_overrides(doc.get("crane_ini", {}), CRANE_INI, "crane_ini")
    except runini.IniError as e:
        raise ScenarioFileError(f"{src}: {e}") from None
    for (sect, key), instead in MANAGED.items():
        if key in rt.get(sect, {}):
            raise ScenarioFileError(f"{src}: runtime_ini.{sect}.{key} = {rt[sect][key]!r} is set by the runner "
                                    f"(use {instead})")
    out["runtime_ini"], out["crane_ini"] = rt, cr
    plant = doc.get("plant", {})
    if not isinstance(plant, dict):
        raise ScenarioFileError(f"{src}: plant = {plant!r} must be a table (sim_plant's scenario format)")
    for k, instead in MANAGED_PLANT.items():
        if k in plant:
            raise ScenarioFileError(f"{src}: plant.{k} = {plant[k]!r} is set by the runner (use {instead})")
    out["plant"] = plant
    # the plant table against sim_plant's schema and the (possibly overridden) crane, now: a bad
    # key fails here, with exit 2, not in the plant process of a vcan run
    try:
        params = default_params(machine, _crane_ini_for(out, None))
        scn = load_scenario_data(plant, params, f"{src}: plant")
        scn.params.cycle, scn.params.substeps = out["period"], out["substeps"]
        check_resolvable(scn.params, f"{src}: plant")
    except (ScenarioError, ConfigError) as e:
        raise ScenarioFileError(str(e)) from None
    return out


def _crane_ini_for(scn: dict, out: Path | None) -> Path:
    """config/crane.ini, or (crane_ini overrides) a copy in ``out`` (a temporary one to validate)."""
    if not scn["crane_ini"]:
        return CRANE_INI
    if out is None:
        import tempfile
        out = Path(tempfile.mkdtemp(prefix="crane-scenario-"))
    return runini.write_crane_ini(out / f"{scn['name']}_crane.ini", scn["crane_ini"])


def load(path: str | Path) -> dict:
    path = Path(path)
    return validate(read_file(path), str(path), path.stem)


def prepare(scn: dict, out: Path, index: int = 0, candump: bool = False) -> dict:
    """The run spec of a validated scenario (cranebench.closed_loop.make_run): its runtime.ini,
    commands, plant scenario and crane.ini copy written to ``out``. ``index``: the run's bus and
    LCM port when several runs share one vcan boot."""
    out.mkdir(parents=True, exist_ok=True)
    name, machine, c = scn["name"], scn["machine"], scn["cycles"]
    crane_ini = _crane_ini_for(scn, out)
    ctl = scn["runtime_ini"].get("control", {})
    feedback = ctl.get("feedback", runini.reference_value("control", "feedback"))
    hold_time = float(ctl.get("hold_time", runini.reference_value("control", "hold_time")))
    # the active hold at the start of HANDBACK: the feedback law's, or the harbour crane's joint servo's
    hold = hold_time if (feedback == "on" or machine == "harbour") else 0.0
    plant_args = ()
    if scn["plant"]:
        f = out / f"{name}_scenario.json"
        f.write_text(json.dumps(scn["plant"]), encoding="utf-8")
        plant_args = ("--scenario", str(f))
    spec = closed_loop.make_run(name, machine, out, cycles=c["count"], period=scn["period"],
                                substeps=scn["substeps"], dwell=c["dwell"], handback=c["handback"],
                                settle=c["settle"], start_delay=c["start_delay"], tc=c["tc"],
                                channel=f"vcan{index}", lcm_port=7667 + index, ini=scn["runtime_ini"] or None,
                                plant_args=plant_args, hold=hold, crane_ini=crane_ini, start=c["start"],
                                end_points=c["end_points"], candump=candump)
    if c["stop_after"] != "settle":
        last = [p for p in spec["schedule"] if p["cycle"] == c["count"] - 1 and p["phase"] == c["stop_after"]][0]
        spec["cycles"] = last["end"] + 1
    spec["feedback"] = feedback
    return spec


def check_config(spec: dict, build: Path, src: str | None = None) -> None:
    """crane-runtime's own check of the run's runtime.ini (ranges, units): ScenarioFileError if it fails."""
    exe = build / "bin" / "crane-runtime"
    if not exe.is_file():
        raise SystemExit(f"{PROG}: {exe} not found: build first (make build)")
    r = subprocess.run([str(exe), "--check-config", "--config", spec["ini"]], capture_output=True, text=True)
    if r.returncode != 0:
        raise ScenarioFileError(f"{src or spec['name']}: runtime_ini: crane-runtime refuses the run's runtime.ini "
                                f"(written from the overrides): {r.stderr.strip()}")


def execute(specs: list[dict], out: Path, build: Path, vcan: bool, timeout: float = 1500.0,
            parallel: int = 6) -> tuple[int, float, dict]:
    """Run the specs: offline one after the other, or over vcan in one boot. Returns the exit code,
    the wall time and the offline telemetry per run name."""
    t0 = time.monotonic()
    tels = {}
    if vcan:
        rc = closed_loop.run_specs(specs, out / "spec.json", build, timeout=timeout, parallel=parallel)
    else:
        import numpy as np
        from . import offline_loop
        rc = 0
        for s in specs:
            tels[s["name"]] = offline_loop.run_offline(s, build)
            np.savez(out / f"{s['name']}_telemetry.npz", **tels[s["name"]])
    return rc, time.monotonic() - t0, tels


def summarise(specs: list[dict], build: Path, rc: int, wall: float, tels: dict, vcan: bool) -> dict:
    """The closed-loop summary of out/demo/summary.json: per machine run_summary + figures."""
    fb = sorted({s.get("feedback", "?") for s in specs})
    res = {"exit_code": rc, "wall_s": wall, "feedback": fb[0] if len(fb) == 1 else ",".join(fb),
           "period_s": specs[0]["period"], "plant_substeps": _substeps(specs[0]),
           "path": "lock-step over vcan" if vcan else "offline (memory port, crane-offline-loop)", "machines": {}}
    for s in specs:
        if not Path(s["trace"]).exists():
            res["machines"][s["machine"]] = {"error": "no trace (run failed)"}
            continue
        if s.get("tc_auto"):
            tel = tels.get(s["name"]) or analysis.load_telemetry(Path(s["lcmlog"]), build)
            s["schedule"] = closed_loop.schedule_from_telemetry(s["schedule"], tel)
        m = analysis.run_summary(s, build, wall, offline_tel=tels.get(s["name"]))
        analysis.warn_telemetry(m, PROG)
        if s.get("candump"):
            m["candump"] = _candump_check(s["candump"], m["frames"], vcan)
        res["machines"][s["machine"]] = m
    return res


def _candump_check(path: str, frames: dict, vcan: bool) -> dict:
    """The bus log's frame count against the frames the two ends sent; a shortfall is a WARNING."""
    n = sum(1 for _ in open(path, encoding="utf-8")) if Path(path).exists() else 0
    parts = (frames["runtime_sent"], frames["plant_sent"] if vcan else frames["runtime_received"])
    on_bus = None if None in parts else sum(parts)
    if on_bus is not None and n < on_bus:
        print(f"{PROG}: WARNING: {path} holds {n} of the {on_bus} frames sent on the bus "
              f"(candump dropped {on_bus - n})", file=sys.stderr, flush=True)
    return {"file": path, "frames": n, "frames_sent_on_bus": on_bus}


def _substeps(spec: dict) -> int | None:
    pa = spec["plant_args"]
    return int(pa[pa.index("--substeps") + 1]) if "--substeps" in pa else None


def _f(v, fmt: str, unit: str = "") -> str:
    return "-" if v is None else format(v, fmt) + unit


def print_closed_table(res: dict) -> None:
    print(f"\nclosed loop (feedback {res['feedback']}, {res['period_s'] * 1e3:.0f} ms scan, "
          f"{res.get('path', 'lock-step over vcan')}, wall {res['wall_s']:.0f} s):")
    print(f"{'machine':8s} {'cyc':>3s} {'phase':9s} {'sway end':>9s} {'sway +5s':>9s} {'pos err':>8s} "
          f"{'+5s':>7s} {'peak':>12s} {'energy |P|':>11s}")
    for mach, m in res["machines"].items():
        if "phases" not in m:
            print(f"{mach:8s} {m.get('error')}")
            continue
        for ph in m["phases"]:
            if not ph["reached"]:
                print(f"{mach:8s} {ph['cycle']:3d} {ph['phase']:9s} not reached")
                continue
            if not ph.get("ran", True):
                names = ["WAIT", "TRANSFER", "DISCHARGE", "RETURN", "HANDBACK", "SAFE_STOP", "FAULT"]
                print(f"{mach:8s} {ph['cycle']:3d} {ph['phase']:9s} did not run (runtime: "
                      f"{', '.join(names[i] for i in ph['runtime_phases'])})")
                continue
            pk = " ".join(f"{v / (1e3 if 'force' in k else 1e6):.2f}" for k, v in ph["peak"].items())
            unit = "kN" if mach == "bridge" else "MNm"
            print(f"{mach:8s} {ph['cycle']:3d} {ph['phase']:9s} {ph['residual_sway_deg']:7.3f}deg "
                  f"{_f(ph['residual_sway_deg_5s'], '7.3f', 'deg'):>10s} {ph['position_error_m']:7.3f}m "
                  f"{_f(ph['position_error_m_5s'], '6.3f', 'm'):>7s} "
                  f"{pk:>8s} {unit:3s} {ph['energy_abs_J'] / 1e3:9.1f}kJ")
        f = m["frames"]
        cause = f" ({m['cause']})" if m.get("cause") not in (None, "none") else ""
        print(f"{mach:8s} cycle time {', '.join(f'{c:.1f}' for c in m['cycle_time_s'])} s; frames runtime sent "
              f"{f['runtime_sent']} received {f['runtime_received']} rejected {f['runtime_rejected']}, plant sent "
              f"{f['plant_sent']} received {f['plant_received']} rejected {f['plant_rejected']}; lock-step timeouts "
              f"{m['timing']['lockstep_timeouts']}; final {m['final_phase']}{cause}")
    print("(+5s: '-' where the next move starts within 5 s of the phase's end, e.g. after DISCHARGE)")


def run_file(path: Path, out: Path, build: Path, vcan: bool = False, candump: bool = False) -> int:
    try:
        scn = load(path)
        spec = prepare(scn, out, candump=candump)
        check_config(spec, build, str(path))
    except ScenarioFileError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    print(f"{PROG}: {scn['name']}: {scn['machine']}, {scn['cycles']['count']} cycle(s), {spec['cycles']} scans "
          f"({spec['cycles'] * spec['period']:.1f} s simulated), {'vcan' if vcan else 'offline'}", flush=True)
    rc, wall, tels = execute([spec], out, build, vcan)
    res = summarise([spec], build, rc, wall, tels, vcan)
    res["scenario"] = str(path)
    (out / "summary.json").write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    print_closed_table(res)
    print(f"wrote {out / 'summary.json'}")
    return 0 if rc == 0 and all("error" not in m for m in res["machines"].values()) else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scenario file, write DIR/summary.json")
    r.add_argument("file", type=Path, help="scenario file (.toml or .json)")
    r.add_argument("--out", type=Path, required=True, help="output directory")
    r.add_argument("--vcan", action="store_true", help="crane-runtime + sim_plant over real vcan (host or VM)")
    r.add_argument("--candump", action="store_true", help="write the bus log (candump -L) to DIR")
    r.add_argument("--build", type=Path, default=ROOT / "build", help="CMake build directory [build]")
    c = sub.add_parser("check", help="validate a scenario file only")
    c.add_argument("file", type=Path)
    args = ap.parse_args(argv)
    if args.cmd == "check":
        try:
            scn = load(args.file)
        except ScenarioFileError as e:
            print(f"{PROG}: error: {e}", file=sys.stderr)
            return 2
        print(json.dumps(scn, indent=1, default=str))
        return 0
    return run_file(args.file, args.out, args.build.resolve(), args.vcan, args.candump)


if __name__ == "__main__":
    sys.exit(main())
