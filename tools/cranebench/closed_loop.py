"""Closed-loop bench driver: crane-runtime + sim_plant over real vcan0, lock-step, LCM captured.

Two halves:
  * host side (used by cranebench.scenario, .demo and .bench_control): ``make_run`` writes one run's
    runtime configuration, the operator command script (three automatic cycles) and its expected
    phase schedule into a JSON spec; ``run_specs`` executes the spec list in ONE vcan boot
    (tools/vcan-vm/with-vcan.sh: host vcan0 if the kernel has it, else the QEMU VM);
  * inside (``python -m cranebench.closed_loop inside SPEC.json``): for each run, sequentially,
    lcm-logger (the real binary, SIGINT flushes), ``python -m sim_plant ... --mode lockstep`` and
    ``crane-runtime --timebase lockstep --commands ...``; waits for the runtime's last cycle, stops
    the plant and the logger. Progress (machine, cycle, phase, time left) from the runtime's event
    lines on stderr. LCM multicast only inside the VM (lo only, route 224/4 to lo) or inside a
    network namespace of its own (host vcan: re-executed under ``unshare --net`` with its own vcan0).

Timing: lock-step, so the results do not depend on the VM's (slow, TCG) timing; the run time does.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from . import runini
from .paths import CRANE_INI, ROOT
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
# crane_phase_name / crane_cause_name of runtime/src/program.c, by number (the offline loop reports
# numbers); tests/python/bench/test_runner.py checks both lists against program.c.
PHASES = ("WAIT_HANDOVER", "TRANSFER_TO_HOPPER", "DISCHARGE", "RETURN_TO_VESSEL", "HANDBACK", "SAFE_STOP", "FAULT")
CAUSES = ("none", "feedback_missing", "drive_fault", "heartbeat_lost", "setpoint_limit", "setpoint_rate",
          "status_missing", "bus_off", "operator_stop", "plan_error", "overrun", "internal", "load_change",
          "load_cell")
# The vessel end points of the three cycles (the hold is emptied downwards). 2 m apart at most: the
# return to -2 m lowers 10 m in tau = 10 s, 1.9 m/s peak against the 2 m/s hoist limit (-4 m would
# need 2.25 m/s, a planning error at the hopper).
END_POINTS = ((0.0, 0.0), (0.0, -1.0), (0.0, -2.0))


# ----------------------------------------------------------------------------------------------- host side
# [safety] ramp_cycles + brake_delay_cycles of the runtime (defaults; the generated ini keeps them)
BRAKE_IN_CYCLES = 50 + 20
# sim_plant/params.py FrictionParams: 0.006 of the wheel load, 500 N s/m
FRICTION_COEFF = 0.006
FRICTION_VISCOUS = 500.0


def crane_section(machine: str, path: Path = CRANE_INI) -> dict[str, float]:
    """[machine] keys of crane.ini as floats (the demo needs tc, m, xk, zk), read through the schema."""
    import dataclasses
    import craneconfig
    values = dataclasses.asdict(getattr(craneconfig.load_crane(path, machine), machine))
    return {k: float(v) for k, v in values.items() if isinstance(v, (int, float))}


def make_run(name: str, machine: str, out: Path, *, cycles: int = 3, period: float = 0.01, dwell: float = 5.0,
             handback: float = 0.5, settle: float = 5.0, start_delay: float = 0.5, empty_grab_mass: float | None = None,
             ini: dict | None = None, plant_args: tuple[str, ...] = (), substeps: int | None = None,
             tc: float | None = None, channel: str = "vcan0", lcm_port: int = 7667,
             max_cycles: int | None = None, hold: float = 0.0, start_tolerance: float = 10.0,
             crane_ini: Path = CRANE_INI, start: tuple[float, float] = (0.0, 0.0),
             end_points: tuple[tuple[float, float], ...] = END_POINTS, candump: bool = False) -> dict:
    """One run: `cycles` full automatic cycles (out, discharge, back). The next start is issued
    `settle` s after the runtime is back in WAIT_HANDOVER, so every phase end has 5 s of free swing
    after it (the transfer's within the DISCHARGE dwell >= 5 s). `hold`: the feedback law's active hold
    at the start of HANDBACK ([control] hold_time; HANDBACK lasts hold + handback). `ini`: runtime.ini
    overrides {section: {key: value}}, replacing the keys written here (cranebench.runini).
    `crane_ini`: the crane description of runtime and plant; `start`: the first cycle's start point,
    `end_points`: the vessel end points of the cycles (the runtime's [cycle] end_x0..end_z2)."""
    out.mkdir(parents=True, exist_ok=True)
    if not 1 <= cycles <= len(END_POINTS) or len(end_points) != len(END_POINTS):
        raise ValueError(f"cycles = {cycles} outside [1, {len(END_POINTS)}] or not {len(END_POINTS)} end points")
    cr = crane_section(machine, crane_ini)
    tc = cr["tc"] if tc is None else tc
    # tc = "auto": the runtime chooses each phase's tc; the commands are spaced for crane.ini's tc per
    # phase (the shortest safe tc is shorter; a longer one makes the next start rejected, reported as a
    # phase not run) and the schedule is read back from the telemetry (schedule_from_telemetry)
    tc_auto = tc == "auto"
    tc_plan = cr["tc"] if tc_auto else tc
    egm = cr["m"] if empty_grab_mass is None else empty_grab_mass
    ini_path = out / f"{name}_runtime.ini"
    base = {"machine": {"kind": machine, "crane": crane_ini},
            "runtime": {"period": period, "timebase": "lockstep", "lockstep_timeout": 2.0, "rt_priority": 0},
            "cycle": {**{f"end_{a}{i}": e[j] for i, e in enumerate(end_points) for j, a in enumerate("xz")},
                      "transfer_tc": tc, "return_tc": tc, "dwell": dwell, "handback": handback,
                      "empty_grab_mass": egm, "start_tolerance": start_tolerance},
            "can": {"interface": channel},
            "lcm": {"url": f"udpm://239.255.76.67:{lcm_port}?ttl=0"},
            # the trolley's travel resistance as identified at commissioning (the plant's nominal values)
            "control": {"friction_coeff": FRICTION_COEFF if machine == "bridge" else 0.0,
                        "friction_viscous": FRICTION_VISCOUS if machine == "bridge" else 0.0}}
    runini.write_runtime_ini(ini_path, base, ini, header=f"generated by cranebench.closed_loop (run {name})")
    cyc_ov = (ini or {}).get("cycle", {})
    hopper = (float(cyc_ov.get("hopper_x", cr["xk"])), float(cyc_ov.get("hopper_z", cr["zk"])))
    n_tc = math.ceil(tc_plan / period - 1e-9)
    n_dw = int(round(dwell / period))
    # HANDBACK: the active hold, then the manual hold of at least the brake-in (the runtime's
    # default ramp_cycles + brake_delay_cycles, docs/CONTROL.md "HANDBACK's brake-in")
    safety = (ini or {}).get("safety", {})
    brake_in = BRAKE_IN_CYCLES if not safety else sum(
        int(safety.get(k, runini.reference_value("safety", k))) for k in ("ramp_cycles", "brake_delay_cycles"))
    n_hb = int(round(hold / period)) + max(int(round(handback / period)), brake_in)
    n_settle = int(round(settle / period))
    c = int(round(start_delay / period))
    cmds, sched = [], []
    for k in range(cycles):
        if k > 0:   # a SAFE_STOP in the previous cycle needs an explicit reset (rejected, harmless, otherwise)
            cmds.append(f"{c - int(round((handback + hold + 1.0) / period))} reset")
        cmds.append(f"{c} start {start[0]} {start[1]} {k}")
        end = tuple(end_points[k])
        sched += [{"cycle": k, "phase": "transfer", "start": c, "end": c + n_tc, "target": list(hopper)},
                  {"cycle": k, "phase": "discharge", "start": c + n_tc, "end": c + n_tc + n_dw, "target": list(hopper)},
                  {"cycle": k, "phase": "return", "start": c + n_tc + n_dw, "end": c + 2 * n_tc + n_dw,
                   "target": list(end)}]
        c += 2 * n_tc + n_dw + n_hb + n_settle
        start = end
    total = c + 1 if max_cycles is None else max_cycles
    cmd_file = out / f"{name}_commands.txt"
    cmd_file.write_text("".join(x + "\n" for x in cmds), encoding="utf-8")
    pa = ["--cycle", repr(period), *plant_args]
    profile = (ini or {}).get("can", {}).get("profile")
    if profile is not None:
        pa += ["--profile", str(profile)]     # the plant's drives speak the runtime's bus profile
    if crane_ini != CRANE_INI:
        pa += ["--config", str(crane_ini)]
    if substeps is not None:
        pa += ["--substeps", str(substeps)]
    return {"name": name, "machine": machine, "channel": channel, "lcm_url": f"udpm://239.255.76.67:{lcm_port}?ttl=0",
            "ini": str(ini_path), "commands": str(cmd_file), "cycles": total,
            "period": period, "tc": tc, "tc_auto": tc_auto, "dwell": dwell, "handback": handback, "hold": hold, "settle": settle,
            "schedule": sched, "plant_args": pa,
            "trace": str(out / f"{name}_trace.npz"), "plant_summary": str(out / f"{name}_plant_summary.json"),
            "stats": str(out / f"{name}_runtime_stats.json"), "lcmlog": str(out / f"{name}.lcmlog"),
            "runtime_log": str(out / f"{name}_runtime.log"), "plant_log": str(out / f"{name}_plant.log"),
            "candump": str(out / f"{name}_candump.log") if candump else None}


def schedule_after_weighing(sched: list[dict], tel: dict) -> list[dict]:
    """The schedule shifted, cycle by cycle, to the scan its transfer really began: a start command
    waits for the load cell's mass estimate ([cycle] load_wait, docs/RUNTIME.md "The start's wait
    for the load cell"), so the transfer begins up to load_wait after the command. Each cycle's
    phases keep their planned lengths and move by the delay of the first TRANSFER_TO_HOPPER scan at
    or after the command; a cycle whose transfer is not found keeps its planned scans (the analysis
    then reports it as not run). Idempotent: a schedule read from the telemetry stays as it is."""
    ph = [int(x) for x in tel.get("phase", ())]
    cyc = [int(x) for x in tel.get("cycle", range(len(ph)))]
    starts = [cyc[i] for i in range(len(ph)) if ph[i] == 1 and (i == 0 or ph[i - 1] != 1)]
    out, shift, nxt = [], 0, None
    for p in sched:
        if p["phase"] == "transfer":
            later = [c for c in starts if c >= p["start"]]
            # not beyond the next cycle's command: that transfer would be the next cycle's
            nxt = next((q["start"] for q in sched if q["phase"] == "transfer" and q["start"] > p["start"]), None)
            shift = later[0] - p["start"] if later and (nxt is None or later[0] < nxt) else 0
        out.append({**p, "start": p["start"] + shift, "end": p["end"] + shift})
    return out


def schedule_from_telemetry(sched: list[dict], tel: dict) -> list[dict]:
    """The phases as the runtime ran them (tc = auto): each scheduled transfer, discharge and return
    gets the scans of its phase in the telemetry (phase 1, 2, 3 of crane_phase_t), in order; a
    phase not found keeps its planned scans (the analysis then reports it as not run)."""
    ph = [int(x) for x in tel.get("phase", ())]
    cyc = [int(x) for x in tel.get("cycle", range(len(ph)))]
    runs, i = [], 0
    while i < len(ph):
        j = i
        while j < len(ph) and ph[j] == ph[i]:
            j += 1
        runs.append((ph[i], cyc[i], cyc[j] if j < len(ph) else cyc[-1] + 1))
        i = j
    no = {"transfer": 1, "discharge": 2, "return": 3}
    out, r = [], 0
    for p in sched:
        k = next((n for n in range(r, len(runs)) if runs[n][0] == no[p["phase"]]), None)
        if k is None:
            out.append(dict(p))
            continue
        out.append({**p, "start": runs[k][1], "end": runs[k][2]})
        r = k + 1
    return out


def run_specs(specs: list[dict], spec_file: Path, build: Path, timeout: float = 1500.0, parallel: int = 6) -> int:
    """Run every spec in one vcan boot, at most `parallel` at a time (the plants' Python start-up in
    the TCG VM takes ~7 s each, tens of them at once miss the start-up timeout); returns the exit
    code. Output is streamed."""
    spec_file.parent.mkdir(parents=True, exist_ok=True)
    spec_file.write_text(json.dumps({"build": str(build), "runs": specs, "parallel": parallel}, indent=1),
                         encoding="utf-8")
    env = dict(os.environ, CRANE_VCAN_VM_TIMEOUT=str(int(timeout)), PYTHONUNBUFFERED="1")
    # the VM writes only into its read-write shares (run-in-vm.sh: default the working directory, ROOT):
    # output directories outside the tree are shared too
    rw = [d for d in os.environ.get("CRANE_VCAN_VM_RW", str(ROOT)).split(":") if d]
    for d in sorted({str(Path(s["trace"]).parent.resolve()) for s in specs} | {str(spec_file.parent.resolve())}):
        if not any(d == r or d.startswith(r.rstrip("/") + "/") for r in rw):
            rw.append(d)
    env["CRANE_VCAN_VM_RW"] = ":".join(rw)
    # ~150 MB per plant + runtime
    env.setdefault("CRANE_VCAN_VM_MEM", str(max(1024, 512 + 200 * min(len(specs), parallel))))
    cmd = [str(ROOT / "tools" / "vcan-vm" / "with-vcan.sh"), sys.executable, "-m", "cranebench.closed_loop",
           "inside", str(spec_file.resolve())]
    return subprocess.call(cmd, env=env, cwd=str(ROOT))


# ----------------------------------------------------------------------------------------------- inside
def _lcm_logger() -> str:
    import lcm
    site = os.path.dirname(os.path.dirname(lcm.__file__))
    exe = os.path.join(site, "bin", "lcm-logger")
    if not os.path.isfile(exe):
        raise SystemExit(f"closed_loop: {exe} missing (the lcm wheel's real binary)")
    return exe


def _net_setup() -> None:
    subprocess.run(["ip", "link", "set", "lo", "up"], check=False)
    r = subprocess.run(["ip", "route", "show", "224.0.0.0/4"], capture_output=True, text=True)
    if "lo" not in r.stdout:
        subprocess.run(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)


def _fmt(s: float) -> str:
    s = max(0, int(round(s)))
    return f"{s // 60}:{s % 60:02d}"


class Progress:
    """Progress of one run from the runtime's phase-change lines; time left from the measured cycle rate."""
    EV = re.compile(r"cycle (\d+): (\[rejected\] )?(\w+) -> (\w+) \((\w+)")

    def __init__(self, run: dict, t0: float):
        self.run = run
        self.t0 = t0
        self.run_t0 = time.monotonic()
        self.last = (0, self.run_t0)   # (scan cycle, wall) of the last known point
        self.rate = None               # scan cycles / s of wall time
        self.done = False
        self.lock = threading.Lock()

    def begin(self):
        with self.lock:
            self.run_t0 = time.monotonic()
            self.last = (0, self.run_t0)

    def _where(self, cyc: int) -> str:
        for ph in self.run["schedule"]:
            if ph["start"] <= cyc < ph["end"]:
                return f"cycle {ph['cycle'] + 1}/3 {ph['phase']}"
        return "handback / settle" if cyc > 0 else "starting"

    def line(self, cyc: int, what: str) -> str:
        r = self.run
        left = None if self.rate is None else (r["cycles"] - cyc) / self.rate
        eta = "?" if left is None else _fmt(left)
        return (f"[{_fmt(time.monotonic() - self.t0)}] {r['name']:>10s}: scan {cyc:5d}/{r['cycles']}, "
                f"{what}, ~{eta} left")

    def event(self, text: str):
        m = self.EV.search(text)
        if not m:
            return
        cyc = int(m.group(1))
        with self.lock:
            now = time.monotonic()
            if cyc > 50:
                self.rate = cyc / max(1e-3, now - self.run_t0)
            self.last = (cyc, now)
            rej = " REJECTED" if m.group(2) else ""
            print(self.line(cyc, f"{self._where(cyc)}{rej}: {m.group(3)} -> {m.group(4)} ({m.group(5)})"), flush=True)

    def plant_cycle(self, cyc: int):
        """The plant's own progress line (every 100 SYNCs): the best current-cycle estimate."""
        with self.lock:
            now = time.monotonic()
            if cyc >= 100:
                self.rate = cyc / max(1e-3, now - self.run_t0)
            self.last = (cyc, now)

    def tick(self):
        with self.lock:
            if self.done:
                return
            cyc0, w0 = self.last
            cyc = cyc0 if self.rate is None else int(cyc0 + self.rate * (time.monotonic() - w0))
            cyc = min(cyc, self.run["cycles"])
            print(self.line(cyc, "~" + self._where(cyc)), flush=True)


def _pump(stream, logf, cb=None):
    for line in iter(stream.readline, ""):
        logf.write(line)
        logf.flush()
        if cb is not None:
            cb(line)


def run_one(run: dict, build: Path, prog: Progress, env: dict) -> int:
    """One run: logger, plant (waits for its 'ready'), runtime; returns when all three are done."""
    print(f"closed_loop: {run['name']}: {run['machine']}, {run['cycles']} lock-step cycles "
          f"({run['cycles'] * run['period']:.1f} s simulated)", flush=True)
    for k in ("trace", "lcmlog", "stats", "plant_summary"):
        Path(run[k]).unlink(missing_ok=True)
    logger = subprocess.Popen([_lcm_logger(), f"--lcm-url={run['lcm_url']}", "-q", "-f", run["lcmlog"]], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    dump = None
    if run.get("candump"):     # the bus log, candump -L format (can-utils; the VM sees the host's binaries)
        dump_f = open(run["candump"], "w", encoding="utf-8")
        # an 8 MiB socket buffer (root: beyond rmem_max): the default one overflows in the TCG VM
        dump = subprocess.Popen(["candump", "-L", "-r", str(1 << 23), run["channel"]], env=env, stdout=dump_f,
                                stderr=subprocess.DEVNULL)
        dump_f.close()
    plant_log = open(run["plant_log"], "w", encoding="utf-8")
    plant = subprocess.Popen([sys.executable, "-m", "sim_plant", "--machine", run["machine"], "--channel", run["channel"],
                              "--mode", "lockstep", "--trace", run["trace"], "--summary", run["plant_summary"],
                              "--max-cycles", str(run["cycles"]), "--progress", "100", *run["plant_args"]],
                             cwd=str(ROOT), env=env, stdout=plant_log, stderr=subprocess.PIPE, text=True)
    ready = threading.Event()

    def plant_line(line):
        if "ready" in line:
            ready.set()
        elif line.startswith("sim_plant: cycle "):
            prog.plant_cycle(int(line.split()[2]))
    th_p = threading.Thread(target=_pump, args=(plant.stderr, plant_log, plant_line), daemon=True)
    th_p.start()
    t_wait = time.monotonic()
    while not ready.wait(0.2):
        if plant.poll() is not None or time.monotonic() - t_wait > 120:
            print(f"closed_loop: sim_plant did not start (see {run['plant_log']})", file=sys.stderr, flush=True)
            plant.kill()
            logger.send_signal(signal.SIGINT)
            if dump is not None:
                dump.send_signal(signal.SIGINT)
            return 1
    time.sleep(0.3)
    prog.begin()
    rt_log = open(run["runtime_log"], "w", encoding="utf-8")
    rt = subprocess.Popen([str(build / "bin" / "crane-runtime"), "--config", run["ini"], "--interface", run["channel"],
                           "--timebase", "lockstep", "--commands", run["commands"], "--cycles", str(run["cycles"]),
                           "--stats-json", run["stats"]], env=env, stdout=rt_log, stderr=subprocess.PIPE, text=True)
    th_r = threading.Thread(target=_pump, args=(rt.stderr, rt_log, prog.event), daemon=True)
    th_r.start()
    rc = rt.wait()
    prog.done = True
    th_r.join(5)
    try:
        plant.wait(timeout=30)        # it stops by itself after --max-cycles SYNCs
    except subprocess.TimeoutExpired:
        plant.send_signal(signal.SIGTERM)
        plant.wait(timeout=60)
    th_p.join(5)
    time.sleep(0.3)
    for p in (logger, dump):
        if p is None:
            continue
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
    rt_log.close()
    plant_log.close()
    print(f"closed_loop: {run['name']}: runtime exit {rc}, plant exit {plant.returncode}, "
          f"{time.monotonic() - prog.run_t0:.0f} s wall", flush=True)
    return rc or plant.returncode or 0


def inside(spec_file: Path) -> int:
    spec = json.loads(spec_file.read_text())
    if os.environ.get("VCAN_VM") != "1" and not os.environ.get("CRANE_NETNS"):
        # host vcan0: LCM only in a network namespace of its own, with its own lo and vcan0
        if os.geteuid() != 0 or shutil.which("unshare") is None:
            print("closed_loop: host vcan needs root + unshare for a private network namespace; "
                  "use CRANE_VCAN=vm", file=sys.stderr)
            return 125
        sh = ("ip link set lo up && ip link add dev vcan0 type vcan && ip link set up vcan0 && exec "
              + " ".join(map(str, [sys.executable, "-m", "cranebench.closed_loop", "inside", spec_file])))
        return subprocess.call(["unshare", "--net", "sh", "-c", sh], env=dict(os.environ, CRANE_NETNS="1"))
    _net_setup()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    build = Path(spec["build"])
    for run in spec["runs"]:          # one vcan interface per parallel run
        ch = run["channel"]
        if not os.path.isdir(f"/sys/class/net/{ch}"):
            subprocess.run(["ip", "link", "add", "dev", ch, "type", "vcan"], check=True)
            subprocess.run(["ip", "link", "set", "up", ch], check=True)
    t0 = time.monotonic()
    progs = [Progress(r, t0) for r in spec["runs"]]
    rcs = [None] * len(progs)

    slots = threading.Semaphore(int(spec.get("parallel", len(progs))))

    def worker(i):
        with slots:
            rcs[i] = run_one(spec["runs"][i], build, progs[i], env)
    ths = [threading.Thread(target=worker, args=(i,), daemon=True) for i in range(len(progs))]
    for th in ths:              # in parallel: lock-step round trips in the VM are latency-bound
        th.start()
    while any(th.is_alive() for th in ths):
        for th in ths:
            th.join(20.0 / len(ths))
        for p in progs:
            p.tick()
    print(f"closed_loop: all runs done in {_fmt(time.monotonic() - t0)}", flush=True)
    return max(int(rc or 0) for rc in rcs)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "inside":
        sys.exit(inside(Path(sys.argv[2])))
    print("usage: python -m cranebench.closed_loop inside SPEC.json (the host side is cranebench.scenario's)", file=sys.stderr)
    sys.exit(2)
