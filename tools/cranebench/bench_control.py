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
--cases full adds issue 14's whole list (full_cases: mass 0.4x / 1.5x, rope -5 % / +-10 %, gusts of
3 and 6 kN of both signs, friction 2x, drive lag 2x, a steady 1 kN wind, the noise on 10 seeds);
--cycle runs the whole cycle (the return and the 5 s after it too) and OUT/bench_control_targets.md
gives every phase end and 5 s later against issue 14's targets (docs/BENCHMARKS.md).

--shortest: every row at the shortest safe cycle (issue 13's shortest-cycle row per method) instead of
the crane.ini tc: the transfer planned by the runtime with tc = auto and the settings of its one
description (bench/scenarios/bridge_shortest_cruise.toml, harbour_shortest.toml for --machine harbour:
its [cycles] tc, [runtime_ini.cycle] and its [runtime_ini.control] keys but feedback and hold_time,
as the demo's shortest run); the methods keep their own [control]. The classic references shape
their trolley move over the tc found. Output bench_control_shortest.json.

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
# issue 14's full case list (extra rows: the cases above keep their names and plant tables, so the
# baseline traces still compare): mass 0.4x / 1.5x, rope -5 % / +-10 %, gusts of 3 and 6 kN of both
# signs, trolley friction 2x, drive lag 2x (every drive and the hoist), the sensor noise over 10 seeds
# (noise = the plant's default seed 1, noise-s2 .. noise-s10; the report gives the worst of the ten).
NOISE_SEEDS = 10


def _gust(amplitude: float) -> dict:
    return {**CLEAN, "wind": {"gust": [{"start": 8.0, "duration": 4.0, "amplitude": amplitude}]}}


def full_cases(base: dict, m: float, rope0: float, drives: dict[str, float], friction: dict | None) -> dict:
    """The full case list of one machine: base (the original six) plus the extra rows."""
    out = dict(base)
    for f in (0.4, 1.5):
        out[f"mass{f}"] = {**CLEAN, "payload": {"mass": f * m}}
    for e in (-0.05, 0.10, -0.10):
        out[f"rope{e * 100:+.0f}%"] = {**CLEAN, "rope": {"length_error": e * rope0}}
    # a steady wind on the payload (not in the issue's list: the steady-force rejection, item 2)
    out["wind+1k"] = {**CLEAN, "wind": {"mean": 1000.0}}
    out["gust-3k"] = _gust(-3000.0)
    out["gust+6k"] = _gust(6000.0)
    out["gust-6k"] = _gust(-6000.0)
    if friction is not None:
        out["friction2x"] = {**CLEAN, "friction": {k: 2.0 * v for k, v in friction.items()}}
    out["lag2x"] = {**CLEAN, "drives": {n: {"tau": 2.0 * t} for n, t in drives.items() if n != "hoist"},
                    "hoist": {"tau": 2.0 * drives["hoist"]}}
    for k in range(2, NOISE_SEEDS + 1):  # noise runs on the plant's default seed, 1
        out[f"noise-s{k}"] = {**base["noise"], "seed": k}
    return out


def _plant_defaults(machine: str) -> tuple[dict[str, float], dict | None]:
    """The plant's drive lags and (bridge) trolley friction, from sim_plant's own defaults."""
    from sim_plant import params as sp
    p = sp.default_params(machine)
    drives = {n: d.tau for n, d in p.drives.items()} | {"hoist": p.hoist.tau}
    # the harbour plant has no joint friction (sim_plant: Coulomb level 0, no viscous term)
    fr = {"coulomb_coeff": p.friction.coulomb_coeff, "viscous": p.friction.viscous} if machine == "bridge" else None
    return drives, fr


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
ORIGINAL_CASES = tuple(CASES)
CASES = full_cases(CASES, CRANE["m"], CRANE["zt"], *_plant_defaults("bridge"))
H_CASES = full_cases(H_CASES, H_CRANE["m"], H_ROPE0, *_plant_defaults("harbour"))
MACHINES = {"bridge": (CASES, METHODS), "harbour": (H_CASES, H_METHODS)}


# --shortest: the shortest safe cycle's settings, one description per machine
SHORTEST_FILES = {"bridge": ROOT / "bench" / "scenarios" / "bridge_shortest_cruise.toml",
                  "harbour": ROOT / "bench" / "scenarios" / "harbour_shortest.toml"}


def shortest_keys(machine: str) -> tuple[object, dict[str, dict[str, object]]]:
    """The tc and the runtime.ini overrides of the machine's shortest-cycle scenario (module doc)."""
    fast = runner.read_file(SHORTEST_FILES[machine])
    rt = fast.get("runtime_ini", {})
    control = {k: v for k, v in rt.get("control", {}).items() if k not in ("feedback", "hold_time")}
    return fast["cycles"]["tc"], {"cycle": dict(rt.get("cycle", {})), "control": control}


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


# issue 14's targets: every phase end and 5 s later
SWAY_NOMINAL_DEG = 0.01


def phase_ends(spec: dict, phases: list[dict], tr: dict, after: float = 5.0) -> list[dict]:
    """Per transfer / return that ran: residual sway and the horizontal (x) / vertical (z) payload
    error at its end and 5 s later (the dwell's / the settle's end; None where the trace ends first)."""
    n = len(tr["t"])
    out = []
    for ph in phases:
        if ph["phase"] not in ("transfer", "return") or not ph.get("reached") or not ph.get("ran", True):
            continue
        i1 = int(round(ph["t_end"] / spec["period"]))
        j = i1 + int(round(after / spec["period"]))
        ok = j < n
        out.append({"phase": ph["phase"], "sway_deg": ph["residual_sway_deg"],
                    "sway_deg_5s": _sway(tr, j) if ok else None,
                    "x_err_m": ph["position_error_x_m"], "z_err_m": ph["position_error_z_m"],
                    "x_err_m_5s": float(tr["payload_x"][j] - ph["target"][0]) if ok else None,
                    "z_err_m_5s": float(tr["payload_z"][j] - ph["target"][1]) if ok else None})
    return out


def safe_stopped(tel: dict) -> bool:
    """Whether the runtime entered SAFE_STOP (or FAULT) at any scan of the run (its telemetry)."""
    ph = np.asarray(tel.get("phase", ()), dtype=int)
    bad = [closed_loop.PHASES.index("SAFE_STOP"), closed_loop.PHASES.index("FAULT")]
    return bool(np.isin(ph, bad).any())


def targets(r: dict) -> dict:
    """Issue 14's targets for one row: sway < 0.1 deg (0.01 nominal) and |x| < 2 cm at every phase
    end and 5 s later, no SAFE_STOP; None where the row has no figure for it."""
    pe = r.get("phase_ends") or []
    lim = SWAY_NOMINAL_DEG if r["case"] == "nominal" else SWAY_TARGET_DEG
    sw = [v for p in pe for v in (p["sway_deg"], p["sway_deg_5s"]) if v is not None]
    xe = [abs(v) for p in pe for v in (p["x_err_m"], p["x_err_m_5s"]) if v is not None]
    return {"sway": (max(sw) < lim) if sw else None, "horizontal": (max(xe) < HORIZONTAL_TARGET_M) if xe else None,
            "no_safe_stop": None if "safe_stop" not in r else not r["safe_stop"],
            "sway_max_deg": max(sw, default=None), "x_err_max_m": max(xe, default=None),
            "z_err_max_m": max((abs(p["z_err_m"]) for p in pe), default=None)}


def targets_table(rows: list[dict], machine: str, args, path: str) -> str:
    """The markdown table of the issue-14 figures (docs/BENCHMARKS.md): per method and case the sway
    and horizontal error at each phase end / 5 s later, the vertical error (a rope bias the encoder
    cannot see), SAFE_STOP, the RMS setpoint rates; the noise seeds folded into their worst."""
    f = lambda v, fmt, k=1.0: "-" if v is None else format(k * v, fmt)  # noqa: E731
    yn = lambda v: "-" if v is None else ("yes" if v else "**NO**")  # noqa: E731
    rates = [n for _, n in analysis.SETPOINTS[machine]]
    unit, k = ("kN/s", 1e-3) if machine == "bridge" else ("MN m/s", 1e-6)
    lines = [f"{machine}, {args.period * 1e3:.0f} ms scan, {path}; "
             f"{'transfer + return' if args.cycle else 'transfer'}: sway deg / |x| cm at each phase end and 5 s later "
             f"(T = transfer, R = return); z: vertical error at the end (cm); targets sway < {SWAY_TARGET_DEG} deg "
             f"(nominal < {SWAY_NOMINAL_DEG}), |x| < {HORIZONTAL_TARGET_M * 100:.0f} cm, no SAFE_STOP", "",
             "| method | case | T sway end / +5 s | T x end / +5 s | R sway end / +5 s | R x end / +5 s | z T / R | "
             "SAFE_STOP | " + " | ".join(f"{n.split('_')[0]} rate {unit}" for n in rates) + " | targets |",
             "|---|---|---|---|---|---|---|---|" + "---|" * len(rates) + "---|"]
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        c = "noise (worst of %d)" % NOISE_SEEDS if r["case"].startswith("noise") else r["case"]
        groups.setdefault((r["method"], c), []).append(r)
    for (m, c), rs in groups.items():
        # the worst row of the group: the one with the largest sway (then the largest error)
        def key(r):
            t = r.get("targets", {})
            return (t.get("sway_max_deg") or 0.0, t.get("x_err_max_m") or 0.0)
        r = max(rs, key=key)
        if "note" in r and not r.get("phase_ends"):
            lines.append(f"| {m} | {c} | {r['note']} |")
            continue
        pe = {p["phase"]: p for p in r.get("phase_ends", [])}

        def cell(ph, a, b, kk, fmt):
            p = pe.get(ph)
            return "-" if p is None else f"{f(p[a], fmt, kk)} / {f(p[b], fmt, kk)}"
        def absx(ph, a, b):
            p = pe.get(ph)
            return "-" if p is None else f"{f(p[a] and abs(p[a]), '.2f', 100)} / {f(p[b] and abs(p[b]), '.2f', 100)}"
        t = r.get("targets", {})
        met = all(t.get(q) is not False for q in ("sway", "horizontal", "no_safe_stop"))
        zs = " / ".join(f(pe[ph]["z_err_m"], ".1f", 100) if ph in pe else "-" for ph in ("transfer", "return"))
        rr = r.get("setpoint_rate_rms", {})
        lines.append(f"| {m} | {c} | {cell('transfer', 'sway_deg', 'sway_deg_5s', 1.0, '.4f')} | "
                     f"{absx('transfer', 'x_err_m', 'x_err_m_5s')} | {cell('return', 'sway_deg', 'sway_deg_5s', 1.0, '.4f')} | "
                     f"{absx('return', 'x_err_m', 'x_err_m_5s')} | {zs} | {('**yes**' if r['safe_stop'] else 'no') if 'safe_stop' in r else '-'} | "
                     + " | ".join(f(rr.get(n), ".2f", k) for n in rates) + f" | {'yes' if met else '**NO**'}"
                     + (f" ({r['note']})" if "note" in r else "") + " |")
    return "\n".join(lines) + "\n"


def run_name(method: str, case: str) -> str:
    return f"{method.replace('+', '_')}_{case.replace('+', 'p').replace('%', 'pc').replace('.', '_')}"


def scenario(method: str, case: str, period: float = 0.02, substeps: int = 2,
             ini: dict[str, dict[str, object]] | None = None, machine: str = "bridge",
             shortest: bool = False, cycle: bool = False) -> dict:
    """The crane-scenario document of one bench run: one transfer and its 5 s DISCHARGE dwell
    (cycle: the whole cycle, the return and the 5 s after it too).
    ini: runtime.ini overrides {section: {key: value}} on top of the method's [control] (and with
    shortest, on top of the shortest cycle's settings, which the method's [control] overrides)."""
    cases, methods = MACHINES[machine]
    cycles: dict[str, object] = {"count": 1, "stop_after": "settle" if cycle else "discharge"}
    runtime_ini: dict[str, dict[str, object]] = {"control": {}}
    if shortest:
        cycles["tc"], fast = shortest_keys(machine)
        for sec, keys in fast.items():
            runtime_ini.setdefault(sec, {}).update(keys)
    runtime_ini["control"].update(methods[method])
    for sec, keys in (ini or {}).items():
        runtime_ini.setdefault(sec, {}).update(keys)
    return {"machine": machine, "name": run_name(method, case), "period": period, "substeps": substeps,
            "cycles": cycles, "runtime_ini": runtime_ini, "plant": cases[case]}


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
    ap.add_argument("--cases", default=None,
                    help="comma-separated cases, or full (issue 14's whole list); default: the original six")
    ap.add_argument("--fb-cases", default=None, help="cases for ff+fb (default: --cases)")
    ap.add_argument("--period", type=float, default=0.02)
    ap.add_argument("--substeps", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="analyse the last run's files again (no VM run)")
    ap.add_argument("--offline", action="store_true",
                    help="tuning only: cranebench.offline_loop (memory port, no kernel CAN); NOT the bench's numbers")
    ap.add_argument("--ini", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="runtime.ini override in every run (repeatable)")
    ap.add_argument("--shortest", action="store_true",
                    help="every row at the shortest safe cycle (tc = auto, the settings of "
                         "bench/scenarios/<machine>_shortest*.toml; output bench_control_shortest.json)")
    ap.add_argument("--cycle", action="store_true",
                    help="the whole cycle: transfer, 5 s dwell, return, 5 s settle (every phase end and 5 s later)")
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
    # left out: the original six (the baseline's, and what a vcan boot runs in parallel); "full": all
    cases = [c for c in (args.cases or ",".join(ORIGINAL_CASES)).split(",") if c]
    if cases == ["full"]:
        cases = list(all_cases)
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
            doc = scenario(m, c, args.period, args.substeps, ini, machine, args.shortest, cycle=args.cycle)
            try:
                s = runner.prepare(runner.validate(doc, f"bench {m} x {c}", doc["name"]), out, index=i)
                runner.check_config(s, build)
            except runner.ScenarioFileError as e:
                print(f"bench_control: {e}", file=sys.stderr)
                return 2
            s["method"], s["case"] = m, c
            specs.append(s)
            i += 1
    tels: dict = {}
    if args.reuse and (out / result_name(args)).exists():
        rc, wall = 0, json.loads((out / result_name(args)).read_text())["wall_s"]
    else:
        rc, wall, tels = runner.execute(specs, out, build, vcan=not args.offline, timeout=3600.0)
    rows = []
    for s in specs:
        r = {"method": s["method"], "case": s["case"]}
        try:
            # offline: no runtime stats (final_phase / cause null), as the bench has always reported
            # the harbour rows name a SAFE_STOP offline too (the offline loop's telemetry: final phase, cause)
            tel_f = out / f"{s['name']}_telemetry.npz"
            otel = dict(np.load(tel_f)) if ((machine == "harbour" or args.shortest) and args.offline
                                            and tel_f.exists()) else None
            if s.get("tc_auto"):
                # tc = auto (--shortest): the phases' times are the runtime's, read back from its telemetry
                tel = tels.get(s["name"]) or otel or analysis.load_telemetry(Path(s["lcmlog"]), build)
                s["schedule"] = closed_loop.schedule_from_telemetry(s["schedule"], tel)
            sm = analysis.run_summary(s, build, wall, offline_tel=otel)
            if not args.offline:
                analysis.warn_telemetry(sm, "bench_control")
            ph = sm["phases"][0]
            r.update(final_phase=sm["final_phase"], cause=sm["cause"])
            if ph["reached"] and not ph.get("ran", True):
                r["note"] = f"transfer did not complete: {sm['final_phase']} ({sm['cause']})"
            elif ph["reached"]:
                r["tc_s"] = round(ph["t_end"] - ph["t_start"], 6)   # the transfer's planned time (auto: found)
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
                r["phase_ends"] = phase_ends(s, sm["phases"], tr)
            tel_f = out / f"{s['name']}_telemetry.npz"
            if tel_f.exists():
                r["safe_stop"] = safe_stopped(dict(np.load(tel_f)))
            r["targets"] = targets(r)
            if "note" not in r and (not args.offline or otel is not None) and \
                    sm["final_phase"] not in ("DISCHARGE", "RETURN_TO_VESSEL") + \
                    (("HANDBACK", "WAIT_HANDOVER") if args.cycle else ()):
                r["note"] = f"ended in {sm['final_phase']} ({sm['cause']})"
        except (OSError, ValueError, KeyError) as e:
            r["note"] = f"no result: {e}"
        rows.append(r)
    path = "memory port, offline (tuning, not the bench)" if args.offline else "lock-step over vcan"
    (out / "bench_control_targets.md").write_text(targets_table(rows, machine, args, path))
    if machine == "harbour":
        return harbour_report(rows, args, path, wall, rc, out)
    zvd = {r["case"]: r for r in rows if r["method"] == "zvd"}
    tc_text = "the shortest safe tc (auto: per row, column tc)" if args.shortest else f"{CRANE['tc']} s"
    print(f"\nbench-control (bridge, transfer tc = {tc_text}, {args.period * 1e3:.0f} ms scan, {path}, "
          f"wall {wall:.0f} s); x/z: payload error at the transfer's end; zvd/x: ZVD's residual sway over this one's")
    print(f"{'method':9s} {'case':8s} {'tc s':>6s} {'sway deg':>9s} {'sway cm':>8s} {'zvd/x':>7s} {'x err m':>8s} "
          f"{'z err m':>8s} {'+5s deg':>8s} {'+5s m':>7s} {'peak kN':>8s} {'energy kJ':>9s} {'dF/dt kN/s':>10s}  note")
    for r in rows:
        b = zvd.get(r["case"], {})
        if "residual_sway_deg" in r:
            ratio = b["residual_sway_deg"] / r["residual_sway_deg"] if b.get("residual_sway_deg") else float("nan")
            r["zvd_sway_ratio"] = ratio
            print(f"{r['method']:9s} {r['case']:8s} {r['tc_s']:6.2f} {r['residual_sway_deg']:9.4f} "
                  f"{r['residual_sway_cm']:8.2f} {ratio:7.1f} "
                  f"{r['position_error_x_m']:8.4f} {r['position_error_z_m']:8.4f} {r['residual_sway_deg_5s']:8.4f} "
                  f"{r['position_error_m_5s']:7.4f} "
                  f"{r['peak_force_N'] / 1e3:8.2f} {r['energy_abs_J'] / 1e3:9.1f} "
                  f"{r['setpoint_rate_rms']['trolley_force_N_s'] / 1e3:10.2f}  {r.get('note', '')}")
        else:
            print(f"{r['method']:9s} {r['case']:8s} {'-':>9s}  {r.get('note', '')}")
    doc = {"machine": "bridge", "period_s": args.period, "plant_substeps": args.substeps, "wall_s": wall,
           "path": path, "exit_code": rc, "shortest": args.shortest, "rows": rows}
    name = result_name(args)
    (out / name).write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out / name}")
    return 0 if rc == 0 else 1


def result_name(args) -> str:
    """bench_control.json, or bench_control_shortest.json for the shortest-cycle rows."""
    return "bench_control_shortest.json" if args.shortest else "bench_control.json"


def harbour_report(rows: list[dict], args, path: str, wall: float, rc: int, out: Path) -> int:
    """The harbour crane's table: sway and horizontal (x) / vertical (z) payload error at the
    transfer's end and at the dwell's end 5 s later, peak jib torque, RMS torque rates."""
    tc_text = "the shortest safe tc (auto)" if args.shortest else f"{H_CRANE['tc']} s"
    print(f"\nbench-control (harbour, transfer tc = {tc_text}, {args.period * 1e3:.0f} ms scan, {path}, "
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
           "path": path, "exit_code": rc, "shortest": args.shortest, "rows": rows}
    name = result_name(args)
    (out / name).write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {out / name}")
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
