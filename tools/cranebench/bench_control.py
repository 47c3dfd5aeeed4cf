"""make bench-control: control methods x plant cases on the non-linear plant, over the same vcan path.

    .venv/bin/crane-bench-control --build build [--methods ff,ff+fb] [--cases nominal,...] [--offline]
    (or .venv/bin/python bench/bench_control.py ..., the same)

Each (method, case) is one generated scenario (``scenario(method, case)``: the dict a crane-scenario
file holds) run by the scenario runner's API (cranebench.scenario: prepare, execute; over vcan
crane-runtime + sim_plant lock-step, all runs in ONE vcan boot, in parallel): the paper's bridge example, one transfer to the
hopper (tc 20 s) and the 5 s DISCHARGE dwell after it (the free swing that remains). Metrics at the
transfer's end (cranebench.analysis): residual sway (deg, cm), payload position error, the
same 5 s later, peak trolley force, drive energy, and the RMS rate of the trolley force setpoint
over the run (dF/dt, from the trace: the drive train's wear from setpoint chatter). Ratios are to the
feedforward's value in the same case. --ini SECTION.KEY=VALUE (repeatable) overrides a runtime.ini key
in every run (a runtime option under test, e.g. --ini cycle.start_window=1.0).

Methods (runtime [control], all with the trolley friction feedforward of commissioning):
  ff         the paper's feedforward alone (feedback = off)
  ff+fb      feedforward + the runtime's tracking LQR (feedback = on)
  trapezoid  trapezoidal trolley velocity (thirds) over tc + the trolley servo (reference = trapezoid)
  zv, zvd    the trapezoid shaped by ZV / ZVD tuned at the mid rope length, ending at tc (reference = zv|zvd)
The hoist follows the paper's rope path in every method, so only the horizontal method differs.

Cases (plant side; the runtime always plans for the nominal crane.ini): the baseline sensors are
noise-free (quantisation and the rope sensor's 20 ms latency stay) so that each case changes one
thing: nominal; mass 0.8x / 1.2x (--payload-mass); rope +5 % (--rope-length-error: the true rope
is 5 % longer than the encoder reads); gust (1-cos, 3 kN peak on the payload over 4 s from t = 8 s);
noise (the plant's default rope-angle sensor noise, 0.05 deg std, and rope length noise 1 mm).

--real-cycle: instead, the real grab cycle's rows (issue 15): bench/scenarios/bridge_real_cycle.toml
(3 cycles of dig, transfer, discharge with the grab opening, empty return; the load cell on CAN, the
measured mass, the sensor noise on) with one plant change per row: nominal (every dig fills the
rated cargo), fill 70 % / 110 % of it, the load cell reading 5 % high / low (its gain). Per row, the
worst over the cycles: the empty return's residual sway and horizontal payload error at its end and
5 s later, the residual sway over the whole discharge (grab opening, rope force dropping), the
mass estimate's error at every handover (the start command and the dwell's end, the runtime's
estimate against the plant's true mass; offline only, the telemetry's load_mass), and whether each
issue-15 target is met.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import analysis, closed_loop
from . import scenario as runner
from .paths import ROOT

CRANE = closed_loop.crane_section("bridge")
CLEAN = {"sensors": {"rope_angle": {"noise_std": 0.0}, "rope_length": {"noise_std": 0.0}}}
# plant tables of the cases (sim_plant's scenario format, crane-scenario's [plant])
CASES = {
    "nominal": CLEAN,
    "mass0.8": {**CLEAN, "payload": {"mass": 0.8 * CRANE["m"]}},
    "mass1.2": {**CLEAN, "payload": {"mass": 1.2 * CRANE["m"]}},
    "rope+5%": {**CLEAN, "rope": {"length_error": 0.05 * CRANE["zt"]}},
    "gust": {**CLEAN, "wind": {"gust": [{"start": 8.0, "duration": 4.0, "amplitude": 3000.0}]}},
    "noise": {"sensors": {"rope_angle": {"noise_std": 0.000872664626}, "rope_length": {"noise_std": 0.001}}},
}
# runtime.ini [control] of the methods
METHODS = {"ff": {"feedback": "off"}, "ff+fb": {"feedback": "on"},
           "trapezoid": {"feedback": "off", "reference": "trapezoid"},
           "zv": {"feedback": "off", "reference": "zv"}, "zvd": {"feedback": "off", "reference": "zvd"}}

# --machine harbour: the harbour crane's default example (vessel -> hopper, tc from crane.ini), the
# same plant cases; its rope error is 5 % of the rope at the vessel (sheave height above the vessel
# point, zk + b + tip_height). Methods: the joint servo (the feedforward needs it) and the options.
H_CRANE = closed_loop.crane_section("harbour")
H_ROPE0 = H_CRANE["zk"] + H_CRANE["b"] + H_CRANE["tip_height"]
H_CASES = {
    "nominal": CLEAN,
    "mass0.8": {**CLEAN, "payload": {"mass": 0.8 * H_CRANE["m"]}},
    "mass1.2": {**CLEAN, "payload": {"mass": 1.2 * H_CRANE["m"]}},
    "rope+5%": {**CLEAN, "rope": {"length_error": 0.05 * H_ROPE0}},
    "gust": CASES["gust"],
    "noise": CASES["noise"],
}
H_METHODS = {"servo": {"feedback": "off"},
             "servo+i": {"feedback": "off", "harbour_integral": "on"},
             "cascade": {"feedback": "off", "harbour_sway": "cascade"},
             "cascade+i": {"feedback": "off", "harbour_sway": "cascade", "harbour_integral": "on"}}
MACHINES = {"bridge": (CASES, METHODS), "harbour": (H_CASES, H_METHODS)}


# the real cycle's rows: plant changes on top of bench/scenarios/bridge_real_cycle.toml
REAL_CYCLE_FILE = ROOT / "bench" / "scenarios" / "bridge_real_cycle.toml"
# --real-cycle --machine harbour: the same rows on the harbour crane (joint servo + cascade + integral;
# docs/CONTROL.md "The harbour real cycle": not within its targets yet)
REAL_CYCLE_FILES = {"bridge": REAL_CYCLE_FILE,
                    "harbour": ROOT / "bench" / "scenarios" / "harbour_real_cycle.toml"}
REAL_CASES = {"nominal": {"fill": 1.0}, "fill0.7": {"fill": 0.7}, "fill1.1": {"fill": 1.1},
              "cell+5%": {"fill": 1.0, "gain": 1.05}, "cell-5%": {"fill": 1.0, "gain": 0.95}}
# issue 15's targets
SWAY_TARGET_DEG, HORIZONTAL_TARGET_M, MASS_TARGET = 0.1, 0.02, 0.02


def real_cycle_scenario(case: str, ini: dict[str, dict[str, object]] | None = None,
                        machine: str = "bridge") -> dict:
    """The crane-scenario document of one real-cycle row: the machine's real-cycle scenario with every
    dig's fill fixed at the row's and the load cell's gain."""
    doc = copy.deepcopy(runner.read_file(REAL_CYCLE_FILES[machine]))
    row = REAL_CASES[case]
    doc["name"] = run_name("real" if machine == "bridge" else f"real_{machine}", case)
    dig = doc["plant"]["grab"]["dig"]
    dig["fill_min"] = dig["fill_max"] = row["fill"]
    if "gain" in row:
        doc["plant"]["sensors"]["load_cell"]["gain"] = row["gain"]
    for sec, keys in (ini or {}).items():
        doc.setdefault("runtime_ini", {}).setdefault(sec, {}).update(keys)
    return doc


def _sway(tr: dict, i: int) -> float:
    """The payload's sway amplitude [deg] at scan i (angle and rate, as cranebench.analysis)."""
    psi, psid, l = tr["psi"][i], tr["psi_rate"][i], tr["rope_length"][i]
    return math.degrees(math.hypot(psi, psid / math.sqrt(analysis.G / l)))


def real_cycle_metrics(spec: dict, tr: dict, tel: dict | None, after: float = 5.0) -> dict:
    """The worst over the run's cycles of the issue-15 figures (module doc). Scans index the trace
    and the offline telemetry alike (one row per scan)."""
    n = len(tr["t"])
    n_after = int(round(after / spec["period"]))
    sch = spec["schedule"]
    ret, dis, mass = [], [], []
    for ph in sch:
        i0, i1 = ph["start"], ph["end"]
        if i1 >= n:
            continue
        if ph["phase"] == "return":
            j = min(n - 1, i1 + n_after)
            ret.append({"sway_deg": _sway(tr, i1), "sway_deg_5s": _sway(tr, j),
                        "x_err_m": abs(float(tr["payload_x"][i1]) - ph["target"][0]),
                        "x_err_m_5s": abs(float(tr["payload_x"][j]) - ph["target"][0])})
        if ph["phase"] == "discharge":
            dis.append(max(_sway(tr, i) for i in range(i0, i1 + 1)))
        if ph["phase"] in ("transfer", "return") and tel is not None and "load_mass" in tel and i0 < len(tel["load_mass"]):
            true = float(tr["payload_mass"][i0])
            mass.append({"phase": ph["phase"], "cycle": ph["cycle"] + 1, "true_kg": true,
                         "estimate_kg": float(tel["load_mass"][i0]),
                         "error": float(tel["load_mass"][i0]) / true - 1.0})
    worst = lambda k: max((r[k] for r in ret), default=None)  # noqa: E731
    out = {"cycles_run": len(ret), "return_sway_deg": worst("sway_deg"), "return_sway_deg_5s": worst("sway_deg_5s"),
           "return_x_err_m": worst("x_err_m"), "return_x_err_m_5s": worst("x_err_m_5s"),
           "discharge_max_sway_deg": max(dis, default=None), "handovers": mass,
           "mass_error_max": max((abs(m["error"]) for m in mass), default=None)}
    done = len(ret) == sum(1 for p in sch if p["phase"] == "return")
    out["targets"] = {
        "return_sway": done and out["return_sway_deg"] < SWAY_TARGET_DEG and out["return_sway_deg_5s"] < SWAY_TARGET_DEG,
        "return_horizontal": done and out["return_x_err_m"] < HORIZONTAL_TARGET_M
        and out["return_x_err_m_5s"] < HORIZONTAL_TARGET_M,
        "discharge_sway": bool(dis) and out["discharge_max_sway_deg"] < SWAY_TARGET_DEG,
        "mass_estimate": None if not mass else out["mass_error_max"] < MASS_TARGET}
    return out


def safe_stops(tel: dict | None) -> list[tuple[int, str]] | None:
    """The scans at which the runtime entered SAFE_STOP, with the cause (offline telemetry; None
    without it). A row with one is not a measurement of the targets: the figures after it are the
    stopped machine's."""
    if tel is None or "phase" not in tel:
        return None
    ph = np.asarray(tel["phase"]).astype(int)
    stop = closed_loop.PHASES.index("SAFE_STOP")
    return [(int(i), closed_loop.CAUSES[int(tel["cause"][i])]) for i in range(len(ph))
            if ph[i] == stop and (i == 0 or ph[i - 1] != stop)]


def real_cycle_main(args, ini: dict, build: Path, out: Path) -> int:
    # --cases names real-cycle rows here; left out, every row
    cases = list(REAL_CASES) if args.cases is None else [c for c in args.cases.split(",") if c]
    specs = []
    for i, c in enumerate(cases):
        if c not in REAL_CASES:
            raise SystemExit(f"unknown real-cycle case {c} (implemented: {', '.join(REAL_CASES)})")
        doc = real_cycle_scenario(c, ini, args.machine)
        try:
            s = runner.prepare(runner.validate(doc, f"bench real cycle x {c}", doc["name"]), out, index=i)
            runner.check_config(s, build)
        except runner.ScenarioFileError as e:
            print(f"bench_control: {e}", file=sys.stderr)
            return 2
        s["case"] = c
        specs.append(s)
    rc, wall, tels = runner.execute(specs, out, build, vcan=not args.offline, timeout=3600.0)
    rows = []
    for s in specs:
        method = "ff+fb (real cycle)" if args.machine == "bridge" else "cascade+i (real cycle)"
        r = {"method": method, "case": s["case"], **REAL_CASES[s["case"]]}
        try:
            sm = analysis.run_summary(s, build, wall, offline_tel=tels.get(s["name"]))
            r.update(final_phase=sm["final_phase"], cause=sm["cause"])
            r.update(real_cycle_metrics(s, dict(np.load(s["trace"])), tels.get(s["name"])))
            r["safe_stops"] = safe_stops(tels.get(s["name"]))
        except (OSError, ValueError, KeyError) as e:
            r["note"] = f"no result: {e}"
        rows.append(r)
    path = "memory port, offline (tuning, not the bench)" if args.offline else "lock-step over vcan"
    f = lambda v, fmt: "-" if v is None else format(v, fmt)  # noqa: E731
    yn = lambda v: "-" if v is None else ("yes" if v else "NO")  # noqa: E731
    print(f"\nbench-control, the real grab cycle ({REAL_CYCLE_FILES[args.machine].name}, {path}, wall {wall:.0f} s): worst "
          f"over the cycles; targets sway < {SWAY_TARGET_DEG} deg, horizontal < {HORIZONTAL_TARGET_M * 100:.0f} cm, "
          f"mass within {MASS_TARGET * 100:.0f} %")
    print(f"{'case':8s} {'ret deg':>8s} {'+5s deg':>8s} {'ret cm':>7s} {'+5s cm':>7s} {'disch deg':>9s} "
          f"{'mass err %':>10s}  targets (return sway / horizontal / discharge / mass)  final")
    for r in rows:
        if "targets" not in r:
            print(f"{r['case']:8s} {r.get('note', '')}")
            continue
        t = r["targets"]
        me = r["mass_error_max"]
        print(f"{r['case']:8s} {f(r['return_sway_deg'], '8.4f')} {f(r['return_sway_deg_5s'], '8.4f')} "
              f"{f(r['return_x_err_m'] and 100 * r['return_x_err_m'], '7.2f')} "
              f"{f(r['return_x_err_m_5s'] and 100 * r['return_x_err_m_5s'], '7.2f')} "
              f"{f(r['discharge_max_sway_deg'], '9.4f')} {f(me and 100 * me, '10.2f')}  "
              f"{yn(t['return_sway'])} / {yn(t['return_horizontal'])} / {yn(t['discharge_sway'])} / "
              f"{yn(t['mass_estimate'])}  {r['final_phase']} {r['cause'] or ''}"
              + "".join(f"; SAFE_STOP at scan {k} ({c})" for k, c in r.get("safe_stops") or []))
    doc = {"machine": args.machine, "scenario": str(REAL_CYCLE_FILES[args.machine].relative_to(ROOT)), "wall_s": wall,
           "path": path,
           "exit_code": rc, "rows": rows}
    (out / "bench_control_real_cycle.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out / 'bench_control_real_cycle.json'}")
    return 0 if rc == 0 else 1


def run_name(method: str, case: str) -> str:
    return f"{method.replace('+', '_')}_{case.replace('+', 'p').replace('%', 'pc').replace('.', '_')}"


def scenario(method: str, case: str, period: float = 0.02, substeps: int = 2,
             ini: dict[str, dict[str, object]] | None = None, machine: str = "bridge") -> dict:
    """The crane-scenario document of one bench run: one transfer and its 5 s DISCHARGE dwell.
    ini: runtime.ini overrides {section: {key: value}} on top of the method's [control]."""
    cases, methods = MACHINES[machine]
    runtime_ini: dict[str, dict[str, object]] = {"control": dict(methods[method])}
    for sec, keys in (ini or {}).items():
        runtime_ini.setdefault(sec, {}).update(keys)
    return {"machine": machine, "name": run_name(method, case), "period": period, "substeps": substeps,
            "cycles": {"count": 1, "stop_after": "discharge"},
            "runtime_ini": runtime_ini, "plant": cases[case]}


def parse_ini(items: list[str]) -> dict[str, dict[str, object]]:
    """--ini SECTION.KEY=VALUE items as runtime_ini overrides (numbers as numbers)."""
    out: dict[str, dict[str, object]] = {}
    for it in items:
        key, sep, value = it.partition("=")
        sec, dot, name = key.partition(".")
        if not sep or not dot or not sec or not name:
            raise SystemExit(f"--ini {it!r}: expected SECTION.KEY=VALUE, e.g. cycle.start_window=1.0")
        try:
            v: object = float(value)
        except ValueError:
            v = value
        out.setdefault(sec, {})[name] = v
    return out


def ph_start(spec: dict) -> int:
    """The first scan of the run's transfer."""
    return int(spec["schedule"][0]["start"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_control"))
    ap.add_argument("--machine", choices=list(MACHINES), default="bridge",
                    help="harbour: methods servo, servo+i, cascade, cascade+i (the joint servo's options)")
    ap.add_argument("--methods", default=None)
    ap.add_argument("--cases", default=None)
    ap.add_argument("--fb-cases", default=None, help="cases for ff+fb (default: --cases)")
    ap.add_argument("--period", type=float, default=0.02)
    ap.add_argument("--substeps", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="analyse the last run's files again (no VM run)")
    ap.add_argument("--offline", action="store_true",
                    help="tuning only: cranebench.offline_loop (memory port, no kernel CAN); NOT the bench's numbers")
    ap.add_argument("--ini", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="runtime.ini override in every run (repeatable)")
    ap.add_argument("--real-cycle", action="store_true",
                    help="the real grab cycle's rows instead (--cases from: " + ", ".join(REAL_CASES).replace("%", "%%") + ")")
    args = ap.parse_args(argv)
    ini = parse_ini(args.ini)
    machine = args.machine
    all_cases, all_methods = MACHINES[machine]
    build, out = Path(args.build).resolve(), Path(args.out)
    if args.real_cycle:
        return real_cycle_main(args, ini, build, out)
    methods = [m for m in (args.methods or ",".join(all_methods)).split(",") if m]
    cases = [c for c in (args.cases or ",".join(all_cases)).split(",") if c]
    for m in methods:
        if m not in all_methods:
            raise SystemExit(f"unknown method {m} for the {machine} crane (implemented: {', '.join(all_methods)})")
    specs = []
    i = 0
    fb_cases = cases if args.fb_cases is None else [c for c in args.fb_cases.split(",") if c]
    for m in methods:
        for c in (fb_cases if m == "ff+fb" else cases):
            if c not in all_cases:
                raise SystemExit(f"unknown case {c} (implemented: {', '.join(all_cases)})")
            doc = scenario(m, c, args.period, args.substeps, ini, machine)
            try:
                s = runner.prepare(runner.validate(doc, f"bench {m} x {c}", doc["name"]), out, index=i)
                runner.check_config(s, build)
            except runner.ScenarioFileError as e:
                print(f"bench_control: {e}", file=sys.stderr)
                return 2
            s["method"], s["case"] = m, c
            specs.append(s)
            i += 1
    if args.reuse and (out / "bench_control.json").exists():
        rc, wall = 0, json.loads((out / "bench_control.json").read_text())["wall_s"]
    else:
        rc, wall, _ = runner.execute(specs, out, build, vcan=not args.offline, timeout=3600.0)
    rows = []
    for s in specs:
        r = {"method": s["method"], "case": s["case"]}
        try:
            # offline: no runtime stats (final_phase / cause null), as the bench has always reported
            # the harbour rows name a SAFE_STOP offline too (the offline loop's telemetry: final phase, cause)
            tel_f = out / f"{s['name']}_telemetry.npz"
            otel = dict(np.load(tel_f)) if (args.offline and tel_f.exists()) else None
            sm = analysis.run_summary(s, build, wall, offline_tel=otel)
            if not args.offline:
                analysis.warn_telemetry(sm, "bench_control")
            ph = sm["phases"][0]
            r.update(final_phase=sm["final_phase"], cause=sm["cause"])
            if ph["reached"] and not ph.get("ran", True):
                r["note"] = f"transfer did not complete: {sm['final_phase']} ({sm['cause']})"
            elif ph["reached"]:
                r.update({k: ph[k] for k in ("residual_sway_deg", "residual_sway_cm", "position_error_m",
                                             "position_error_x_m", "position_error_z_m",
                                             "residual_sway_deg_5s", "position_error_m_5s", "energy_abs_J")})
                # over the transfer and the dwell after it (the whole run): chatter and the hold's hunting
                tr = dict(np.load(s["trace"]))
                if machine == "bridge":
                    r["peak_force_N"] = ph["peak"]["trolley_force_N"]
                else:
                    r["peak_torque_Nm"] = ph["peak"]["jib_torque_Nm"]
                    # the horizontal / vertical error 5 s later (the dwell's end), from the trace
                    j = min(len(tr["t"]) - 1, int(round(ph["t_end"] / s["period"])) + int(round(5.0 / s["period"])))
                    r["position_error_x_m_5s"] = float(tr["payload_x"][j] - ph["target"][0])
                    r["position_error_z_m_5s"] = float(tr["payload_z"][j] - ph["target"][1])
                r["setpoint_rate_rms"] = analysis.setpoint_rate_rms(s, tr, ph_start(s), len(tr["t"]) - 1)
            if "note" not in r and (not args.offline or otel is not None) and \
                    sm["final_phase"] not in ("DISCHARGE", "RETURN_TO_VESSEL"):
                r["note"] = f"ended in {sm['final_phase']} ({sm['cause']})"
        except (OSError, ValueError, KeyError) as e:
            r["note"] = f"no result: {e}"
        rows.append(r)
    path = "memory port, offline (tuning, not the bench)" if args.offline else "lock-step over vcan"
    if machine == "harbour":
        return harbour_report(rows, args, path, wall, rc, out)
    zvd = {r["case"]: r for r in rows if r["method"] == "zvd"}
    print(f"\nbench-control (bridge, transfer tc = {CRANE['tc']} s, {args.period * 1e3:.0f} ms scan, {path}, "
          f"wall {wall:.0f} s); x/z: payload error at the transfer's end; zvd/x: ZVD's residual sway over this one's")
    print(f"{'method':9s} {'case':8s} {'sway deg':>9s} {'sway cm':>8s} {'zvd/x':>7s} {'x err m':>8s} {'z err m':>8s} "
          f"{'+5s deg':>8s} {'peak kN':>8s} {'energy kJ':>9s} {'dF/dt kN/s':>10s}  note")
    for r in rows:
        b = zvd.get(r["case"], {})
        if "residual_sway_deg" in r:
            ratio = b["residual_sway_deg"] / r["residual_sway_deg"] if b.get("residual_sway_deg") else float("nan")
            r["zvd_sway_ratio"] = ratio
            print(f"{r['method']:9s} {r['case']:8s} {r['residual_sway_deg']:9.4f} {r['residual_sway_cm']:8.2f} {ratio:7.1f} "
                  f"{r['position_error_x_m']:8.4f} {r['position_error_z_m']:8.4f} {r['residual_sway_deg_5s']:8.4f} "
                  f"{r['peak_force_N'] / 1e3:8.2f} {r['energy_abs_J'] / 1e3:9.1f} "
                  f"{r['setpoint_rate_rms']['trolley_force_N_s'] / 1e3:10.2f}  {r.get('note', '')}")
        else:
            print(f"{r['method']:9s} {r['case']:8s} {'-':>9s}  {r.get('note', '')}")
    doc = {"machine": "bridge", "period_s": args.period, "plant_substeps": args.substeps, "wall_s": wall,
           "path": path, "exit_code": rc, "rows": rows}
    (out / "bench_control.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out / 'bench_control.json'}")
    return 0 if rc == 0 else 1


def harbour_report(rows: list[dict], args, path: str, wall: float, rc: int, out: Path) -> int:
    """The harbour crane's table: sway and horizontal (x) / vertical (z) payload error at the
    transfer's end and at the dwell's end 5 s later, peak jib torque, RMS torque rates."""
    print(f"\nbench-control (harbour, transfer tc = {H_CRANE['tc']} s, {args.period * 1e3:.0f} ms scan, {path}, "
          f"wall {wall:.0f} s); payload error at the transfer's end and 5 s later")
    print(f"{'method':9s} {'case':8s} {'sway deg':>9s} {'x err cm':>8s} {'z err cm':>8s} {'+5s deg':>8s} "
          f"{'+5s x cm':>8s} {'+5s z cm':>8s} {'peak MNm':>8s} {'dMA/dt':>8s} {'dMB/dt':>8s}  note")
    for r in rows:
        if "residual_sway_deg" in r:
            rr = r["setpoint_rate_rms"]
            print(f"{r['method']:9s} {r['case']:8s} {r['residual_sway_deg']:9.4f} {100 * r['position_error_x_m']:8.2f} "
                  f"{100 * r['position_error_z_m']:8.2f} {r['residual_sway_deg_5s']:8.4f} "
                  f"{100 * r['position_error_x_m_5s']:8.2f} {100 * r['position_error_z_m_5s']:8.2f} "
                  f"{r['peak_torque_Nm'] / 1e6:8.3f} {rr['jib_torque_Nm_s'] / 1e6:8.3f} "
                  f"{rr['lever_torque_Nm_s'] / 1e6:8.3f}  {r.get('note', '')}")
        else:
            print(f"{r['method']:9s} {r['case']:8s} {'-':>9s}  {r.get('note', '')}")
    doc = {"machine": "harbour", "period_s": args.period, "plant_substeps": args.substeps, "wall_s": wall,
           "path": path, "exit_code": rc, "rows": rows}
    (out / "bench_control.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out / 'bench_control.json'}")
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
