"""Per-phase metrics and plots of one closed-loop run.

Sources: the plant's true-state trace (``<run>_trace.npz``: row j = state after j SYNCs, t = j T,
aligned with the runtime's virtual time cycle * T), the runtime's telemetry in the LCM log
(reference path, setpoints, counters), the runtime's --stats-json and the plant's summary.

Residual sway: amplitude of the free small-angle swing sqrt(psi^2 + (psi'/w)^2), w = sqrt(g/l), in deg
and as a payload displacement l * amplitude in cm. Position error: |payload - phase target| (m).
"+5 s": the same metrics 5 s after the phase's end, only where no planned move starts within those
5 s (a DISCHARGE ends when the return starts: its +5 s would measure the next move, not a residual;
those fields are None, with window_5s_note saying why).
Energy: mechanical work of the planned drives (trolley; jib + lever) over the phase, integral of |P| dt
and the net integral of P dt (hoist excluded).

The grab cycle (``grab_summary``, runs whose plant models the grab, issue 15): per cycle the true
mass (the plant's) and the measured one (the runtime's load-cell estimate) full at the transfer's
start and empty at the return's start, the cargo moved (true full - true empty), and the cycle
period: from the transfer's start to the first scan at which the next start could be accepted
(HANDBACK over, the grab closed on the next fill and one load-cell window at rest after it). Over
the run: tonnes and cycles per hour from those periods (docs/DEMO.md "Throughput").
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from . import closed_loop, lcmtypes
from .closed_loop import CAUSES, PHASES

G = 9.81


def load_telemetry(lcmlog: Path, build: Path) -> dict[str, np.ndarray]:
    import lcm
    telemetry_t = lcmtypes.telemetry_t(build)
    rows = []
    for e in lcm.EventLog(str(lcmlog), "r"):
        if e.channel == "CRANE_TELEMETRY":
            m = telemetry_t.decode(e.data)
            rows.append((m.cycle, m.t, m.phase, m.ref_x, m.ref_z, m.ref_psi, m.meas_x, m.meas_z, m.trolley_force,
                         m.slew_torque, m.luff_torque, m.hoist_length, m.e2e_errors, m.rx_rejected, m.missing,
                         m.lockstep_timeouts, m.tx_errors, m.exec_us, m.seq, m.load_mass, m.load_mass_valid))
    keys = ("cycle", "t", "phase", "ref_x", "ref_z", "ref_psi", "meas_x", "meas_z", "trolley_force", "slew_torque",
            "luff_torque", "hoist_length", "e2e_errors", "rx_rejected", "missing", "lockstep_timeouts", "tx_errors",
            "exec_us", "seq", "load_mass", "load_mass_valid")
    a = np.array(rows, dtype=float) if rows else np.zeros((0, len(keys)))
    return {k: a[:, i] for i, k in enumerate(keys)}


def _sway(tr, i):
    psi, psid, l = tr["psi"][i], tr["psi_rate"][i], tr["rope_length"][i]
    amp = math.hypot(psi, psid / math.sqrt(G / l))
    return math.degrees(amp), 100.0 * l * amp


def _poserr(tr, i, target):
    return float(math.hypot(tr["payload_x"][i] - target[0], tr["payload_z"][i] - target[1]))


def _power(tr, machine):
    if machine == "bridge":
        return tr["trolley_output"] * tr["xi_rate"]
    return tr["jib_output"] * tr["phi_rate"] + tr["lever_output"] * tr["theta_rate"]


PHASE_NO = {"transfer": 1, "discharge": 2, "return": 3}


def phase_metrics(run: dict, tr: dict, after: float = 5.0, tel: dict | None = None) -> list[dict]:
    """Per scheduled phase; a phase the runtime did not run as scheduled (start rejected, SAFE_STOP:
    telemetry phase != the phase over its scans) is reported with ran = False and its real phase."""
    T = run["period"]
    n = len(tr["t"])
    P = _power(tr, run["machine"])
    ph_at = {}
    if tel is not None and len(tel.get("phase", ())):
        # the offline loop's telemetry has one row per scan and no cycle column
        cyc = np.asarray(tel.get("cycle", np.arange(len(tel["phase"]))))
        ph_at = dict(zip(cyc.astype(int).tolist(), np.asarray(tel["phase"]).astype(int).tolist()))
    n_after = int(round(after / T))
    moves = sorted(p["start"] for p in run["schedule"] if p["phase"] in ("transfer", "return"))
    out = []
    for ph in run["schedule"]:
        i0, i1 = ph["start"], ph["end"]
        nxt = next((m for m in moves if m >= i1), None)
        if i1 >= n:
            out.append({"cycle": ph["cycle"] + 1, "phase": ph["phase"], "reached": False})
            continue
        seen = {ph_at.get(k) for k in range(i0, i1) if k in ph_at}
        if seen and seen != {PHASE_NO[ph["phase"]]}:
            out.append({"cycle": ph["cycle"] + 1, "phase": ph["phase"], "reached": True, "ran": False,
                        "runtime_phases": sorted(int(x) for x in seen if x is not None)})
            continue
        j = min(n - 1, i1 + n_after)
        sd, sc = _sway(tr, i1)
        free = nxt is None or nxt >= i1 + n_after
        sd5, sc5 = _sway(tr, j) if free else (None, None)
        if run["machine"] == "bridge":
            peaks = {"trolley_force_N": float(np.max(np.abs(tr["trolley_output"][i0:i1 + 1])))}
        else:
            peaks = {"jib_torque_Nm": float(np.max(np.abs(tr["jib_output"][i0:i1 + 1]))),
                     "lever_torque_Nm": float(np.max(np.abs(tr["lever_output"][i0:i1 + 1])))}
        out.append({
            "cycle": ph["cycle"] + 1, "phase": ph["phase"], "reached": True, "ran": True,
            "t_start": i0 * T, "t_end": i1 * T, "target": ph["target"],
            "residual_sway_deg": sd, "residual_sway_cm": sc,
            "position_error_m": _poserr(tr, i1, ph["target"]),
            "position_error_x_m": float(tr["payload_x"][i1] - ph["target"][0]),
            "position_error_z_m": float(tr["payload_z"][i1] - ph["target"][1]),
            "residual_sway_deg_5s": sd5, "residual_sway_cm_5s": sc5,
            "position_error_m_5s": _poserr(tr, j, ph["target"]) if free else None,
            "window_5s_complete": bool(free and i1 + n_after < n),
            **({} if free else {"window_5s_note": f"not measured: the next move starts {(nxt - i1) * T:g} s "
                                                  f"after the phase's end"}),
            "peak": peaks,
            "max_abs_rope_angle_deg": float(np.degrees(np.max(np.abs(tr["psi"][i0:i1 + 1])))),
            "energy_abs_J": float(np.sum(np.abs(P[i0:i1])) * T), "energy_net_J": float(np.sum(P[i0:i1]) * T),
        })
    return out


# the drive setpoints (the commands the drives received) of each machine, by trace key and report name
SETPOINTS = {"bridge": (("trolley_command", "trolley_force_N_s"),),
             "harbour": (("jib_command", "jib_torque_Nm_s"), ("lever_command", "lever_torque_Nm_s"))}


def setpoint_rate_rms(run: dict, tr: dict, i0: int, i1: int) -> dict:
    """RMS over scans i0..i1 of each drive setpoint's scan-to-scan rate [N/s or N m/s]: the wear a
    drive train sees from setpoint chatter (issue 14 item 5). The trace samples once per scan, so
    the difference of consecutive samples over the period is the rate the drive was asked for."""
    T = run["period"]
    out = {}
    for key, name in SETPOINTS[run["machine"]]:
        u = np.asarray(tr[key][i0:i1 + 1], dtype=float)
        out[name] = float(np.sqrt(np.mean(np.square(np.diff(u) / T)))) if len(u) > 1 else None
    return out


def _load_window(run: dict) -> tuple[int, float]:
    """[cycle] load_window_cycles and [cycle] empty_grab_mass of the run's runtime.ini."""
    import craneconfig
    rt = craneconfig.load_runtime(Path(run["ini"]))
    return int(rt.cycle.load_window_cycles), float(rt.cycle.empty_grab_mass)


def measured_mass(tr: dict, tel: dict, scan: int, window: int) -> tuple[float | None, str]:
    """The runtime's mass estimate at ``scan`` (a phase entry, where it is taken): the telemetry's
    load_mass where the telemetry marks it valid (load_mass_valid: the estimate a start or the
    return's plan takes; both paths carry it, the LCM telemetry over vcan and the offline loop's),
    else, for telemetry without the field, the mean of the load-cell readings of the ``window``
    scans before, from the plant's trace (the runtime's estimate averages the same readings over
    the same window at rest, rope vertical and hoist still: docs/DEMO.md)."""
    lm = tel.get("load_mass") if tel else None
    if lm is not None and "cycle" in tel and "load_mass_valid" in tel:
        rows = np.nonzero(np.asarray(tel["cycle"]).astype(int) == scan)[0]
        if len(rows) and np.asarray(tel["load_mass_valid"])[rows[0]] > 0.5:
            return float(np.asarray(lm)[rows[0]]), "runtime"
        return None, "none"      # the runtime had no estimate there: nothing to stand in for it
    lc = tr.get("load_cell")
    if lc is None or scan < window:
        return None, "none"
    # trace row j: the reading sent after SYNC j, read by the runtime in scan j + 1
    return float(np.mean(lc[scan - window:scan]) / G), "load cell readings"


def grab_summary(run: dict, tr: dict, tel: dict | None) -> dict | None:
    """Per-cycle masses, cargo and cycle period, and the run's throughput (module docstring);
    None without a grab in the plant."""
    if "payload_mass" not in tr or "grab_state" not in tr:
        return None
    T = run["period"]
    window, egm = _load_window(run)
    mass, gs = tr["payload_mass"], tr["grab_state"].astype(int)
    n = len(mass)
    ph = tel["phase"].astype(int) if tel and len(tel.get("phase", ())) else None
    cyc = tel["cycle"].astype(int) if ph is not None else None
    sch = run["schedule"]
    cycles = []
    for k in range(len(sch) // 3):
        tx, ret = sch[3 * k], sch[3 * k + 2]
        i0, ir, i1 = tx["start"], ret["start"], ret["end"]
        if i1 >= n:
            break
        full_meas, src = measured_mass(tr, tel, i0, window)
        empty_meas, _ = measured_mass(tr, tel, ir, window)
        # ready for the next start: HANDBACK over (the runtime back in WAIT_HANDOVER) and the grab
        # full again (closed on the next fill, FULL = 0) with one load-cell window after it
        hb_end = None
        if ph is not None:
            after = np.nonzero((cyc >= i1) & (ph == 0))[0]
            hb_end = int(cyc[after[0]]) if len(after) else None
        closed = np.nonzero(gs[i1:] == 0)[0]
        grab_ready = int(i1 + closed[0]) + window if len(closed) else None
        ready = None if hb_end is None or grab_ready is None or grab_ready >= n else max(hb_end, grab_ready)
        cycles.append({
            "cycle": k + 1, "t_start": i0 * T,
            "true_full_mass_kg": float(mass[i0]), "measured_full_mass_kg": full_meas,
            "true_empty_mass_kg": float(mass[ir]), "measured_empty_mass_kg": empty_meas,
            "cargo_kg": float(mass[i0] - mass[ir]),
            "measured_cargo_kg": None if full_meas is None or empty_meas is None else full_meas - empty_meas,
            "move_time_s": (i1 - i0) * T,
            "cycle_period_s": None if ready is None else (ready - i0) * T,
            "measured_mass_source": src})
    periods = [c["cycle_period_s"] for c in cycles]
    done = [c for c in cycles if c["cycle_period_s"] is not None]
    time_s = sum(c["cycle_period_s"] for c in done)
    cargo = sum(c["cargo_kg"] for c in done)
    rated = float(closed_loop.crane_section(run["machine"], _crane_of(run))["m"]) - egm
    return {"cycles": cycles, "cycles_counted": len(done), "cargo_kg": cargo, "time_s": time_s,
            "tonnes_per_hour": 3.6 * cargo / time_s if time_s > 0 else None,
            "cycles_per_hour": 3600.0 * len(done) / time_s if time_s > 0 else None,
            "rated_cargo_kg": rated,
            "tonnes_per_hour_rated": 3.6 * rated * len(done) / time_s if time_s > 0 else None,
            "empty_grab_mass_kg": egm, "load_window_cycles": window,
            "complete": len(done) == len(sch) // 3 and None not in periods}


def _crane_of(run: dict) -> Path:
    pa = run["plant_args"]
    return Path(pa[pa.index("--config") + 1]) if "--config" in pa else closed_loop.CRANE_INI


def offline_stats(tel: dict) -> dict:
    """final_phase and cause of an offline run (crane-offline-loop reports numbers, no --stats-json)."""
    if not len(tel.get("phase", ())):
        return {}
    return {"final_phase": PHASES[int(tel["phase"][-1])], "cause": CAUSES[int(tel["cause"][-1])],
            "cause_detail": int(tel["detail"][-1]),
            **({"tx_frames": int(np.sum(tel["tx_frames"])), "rx_frames": int(np.sum(tel["rx_frames"]))}
               if "tx_frames" in tel else {})}


def run_summary(run: dict, build: Path, wall_s: float | None = None, offline_tel: dict | None = None) -> dict:
    """The run's summary (the demo's closed_loop.machines.<machine>, crane-scenario's summary.json).
    offline_tel: the offline loop's telemetry, for final_phase and cause where no stats file exists."""
    tr = dict(np.load(run["trace"]))
    tel = load_telemetry(Path(run["lcmlog"]), build) if Path(run["lcmlog"]).exists() else {}
    stats = json.loads(Path(run["stats"]).read_text()) if Path(run["stats"]).exists() else {}
    if not stats and offline_tel is not None:
        stats = offline_stats(offline_tel)
    ps = json.loads(Path(run["plant_summary"]).read_text()) if Path(run["plant_summary"]).exists() else {}
    if (tel or offline_tel) is not None and len((tel or offline_tel).get("phase", ())):
        # the phases as they ran: a start waits for the load cell's estimate (schedule_after_weighing);
        # kept in the run, so the caller's further figures use the same scans
        run["schedule"] = closed_loop.schedule_after_weighing(run["schedule"], tel or offline_tel)
    phases = phase_metrics(run, tr, tel=tel or offline_tel or None)

    grab = grab_summary(run, tr, tel or offline_tel)
    sch = run["schedule"]
    cycle_times = [(sch[3 * k + 2]["end"] - sch[3 * k]["start"]) * run["period"] for k in range(len(sch) // 3)]
    last = {k: (int(v[-1]) if len(v) else None) for k, v in tel.items()
            if k in ("e2e_errors", "rx_rejected", "missing", "lockstep_timeouts", "tx_errors")}
    seq = tel.get("seq", np.zeros(0))
    return {
        "machine": run["machine"], "period_s": run["period"], "tc_s": run["tc"], "dwell_s": run["dwell"],
        "scan_cycles": run["cycles"], "simulated_s": run["cycles"] * run["period"],
        "cycle_time_s": cycle_times,
        "phases": phases,
        "timing": {k: stats.get(k) for k in ("exec_min_us", "exec_mean_us", "exec_max_us", "overruns",
                                              "lockstep_timeouts", "timebase")}
                  | ({"wall_s": wall_s, "wall_ms_per_scan": 1e3 * wall_s / run["cycles"]} if wall_s else {}),
        "frames": {"runtime_sent": stats.get("tx_frames"), "runtime_received": stats.get("rx_frames"),
                   "runtime_rejected": last.get("rx_rejected"), "runtime_e2e_errors": stats.get("e2e_errors"),
                   "runtime_missing": stats.get("missing"), "runtime_tx_errors": stats.get("tx_errors"),
                   "plant_sent": ps.get("can", {}).get("frames_sent"),
                   "plant_received": ps.get("can", {}).get("frames_received"),
                   "plant_rejected": sum(ps.get("can", {}).get("setpoints_rejected", {}).values())
                   if ps.get("can") else None},
        "telemetry": {"messages_logged": int(len(seq)),
                      "sequence_gaps": int(np.sum(np.diff(seq) != 1)) if len(seq) > 1 else 0},
        **({"grab": grab} if grab is not None else {}),
        "final_phase": stats.get("final_phase"), "cause": stats.get("cause"),
        **({"cause_detail": stats["cause_detail"]} if "cause_detail" in stats else {}),
        "files": {k: run[k] for k in ("trace", "lcmlog", "stats", "runtime_log", "plant_log", "ini", "commands")},
    }


def telemetry_problems(summary: dict) -> list[str]:
    """Gaps in the runtime's LCM telemetry (its seq advances per publish attempt, so a missing message
    is a gap) and a log with fewer messages than scans: each a line to report loudly."""
    t = summary.get("telemetry", {})
    out = []
    if t.get("sequence_gaps"):
        out.append(f"{summary['machine']}: LCM telemetry has {t['sequence_gaps']} sequence gap(s) "
                   f"({t['messages_logged']} messages logged): lost messages, the telemetry-based metrics are incomplete")
    elif t.get("messages_logged", 0) and t["messages_logged"] < summary["scan_cycles"]:
        out.append(f"{summary['machine']}: LCM telemetry has {t['messages_logged']} messages for "
                   f"{summary['scan_cycles']} scans")
    return out


def warn_telemetry(summary: dict, prog: str) -> int:
    """Print telemetry_problems on stderr as WARNING lines; returns how many."""
    probs = telemetry_problems(summary)
    for p in probs:
        print(f"{prog}: WARNING: {p}", file=sys.stderr, flush=True)
    return len(probs)


def plot_run(run: dict, build: Path, out: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tr = dict(np.load(run["trace"]))
    tel = load_telemetry(Path(run["lcmlog"]), build)
    name, machine = run["name"], run["machine"]
    auto = tel["phase"] >= 1
    files = []
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(tr["payload_x"], tr["payload_z"], label="actual payload (plant)", lw=1.2)
    ax.plot(np.where(auto, tel["ref_x"], np.nan), np.where(auto, tel["ref_z"], np.nan), "--",
            label="planned payload path (runtime reference)", lw=1.0)
    ax.set_xlabel("x [m]"); ax.set_ylabel("z [m]"); ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{machine}: payload path, 3 automatic cycles (closed loop over vcan)")
    ax.grid(True); ax.legend()
    p = out / f"{name}_path.png"; fig.tight_layout(); fig.savefig(p, dpi=110); plt.close(fig); files.append(str(p))

    t = tr["t"]
    fig, axs = plt.subplots(5, 1, figsize=(11, 12), sharex=True)
    axs[0].plot(t, tr["payload_x"], label="x actual"); axs[0].plot(tel["t"], np.where(auto, tel["ref_x"], np.nan), "--", label="x planned")
    axs[0].plot(t, tr["payload_z"], label="z actual"); axs[0].plot(tel["t"], np.where(auto, tel["ref_z"], np.nan), "--", label="z planned")
    axs[0].set_ylabel("payload [m]")
    axs[1].plot(t, np.degrees(tr["psi"]), label="actual"); axs[1].plot(tel["t"], np.where(auto, np.degrees(tel["ref_psi"]), np.nan), "--", label="planned")
    axs[1].set_ylabel("rope angle [deg]")
    if machine == "bridge":
        axs[2].plot(t, tr["trolley_output"] / 1e3, label="drive output F (plant)")
        axs[2].plot(tel["t"], tel["trolley_force"] / 1e3, "--", label="setpoint F_d (runtime)")
        axs[2].set_ylabel("trolley force [kN]")
    else:
        axs[2].plot(t, tr["jib_output"] / 1e6, label="M_A output"); axs[2].plot(tel["t"], tel["slew_torque"] / 1e6, "--", label="M_A setpoint")
        axs[2].plot(t, tr["lever_output"] / 1e6, label="M_B output"); axs[2].plot(tel["t"], tel["luff_torque"] / 1e6, "--", label="M_B setpoint")
        axs[2].set_ylabel("torque [MN m]")
    axs[3].plot(t, tr["rope_length"], label="actual")
    axs[3].plot(tel["t"], np.where(tel["hoist_length"] > 0, tel["hoist_length"], np.nan), "--", label="setpoint")
    axs[3].set_ylabel("rope length [m]")
    axs[4].plot(tel["t"], tel["phase"], drawstyle="steps-post"); axs[4].set_ylabel("phase")
    axs[4].set_yticks(range(5)); axs[4].set_yticklabels(["WAIT", "TRANSFER", "DISCHARGE", "RETURN", "HANDBACK"])
    axs[4].set_xlabel("t [s]")
    for a in axs[:4]:
        a.grid(True); a.legend(loc="upper right", fontsize=8)
    axs[4].grid(True)
    fig.suptitle(f"{machine}: planned (runtime) vs actual (plant), lock-step over vcan")
    p = out / f"{name}_signals.png"; fig.tight_layout(); fig.savefig(p, dpi=100); plt.close(fig); files.append(str(p))
    return files
