"""Fault-injection matrix (issue 7) on real vcan: crane-runtime on vcan1, the plant on vcan0, the
fault-injecting gateway (gateway.py) between them, candump on the runtime's interface checking
every frame (busmon.py). Lock-step, the bridge crane, short transfers (2 s).

Each row asserts the cycle of detection and of the safe state against bounds taken from the
documented timeouts (docs/RUNTIME.md, "Safety reactions and their bounds"): N =
feedback_timeout_cycles, R = ramp_cycles, B = brake_delay_cycles, "detection" counted from the
first cycle in which the fault is visible (an answer to SYNC k is read in cycle k + 1), the safe
state = the holding sequence done (bridge: Enable 0 and brakes closed, R + B cycles after the
trigger). The rows record what they measured through the `matrix_row` fixture;
tools/cranebench/fault_matrix.py turns them into the table in docs/RELIABILITY.md.
"""
from __future__ import annotations

import configparser
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import LCM_URL, ROOT

HERE = os.path.dirname(os.path.abspath(__file__))
import busmon  # noqa: E402  (this directory: pytest's import path; cranecan, sim_plant installed)
import gateway  # noqa: E402
import peer  # noqa: E402
from cranecan.catalogue import Catalogue  # noqa: E402

PERIOD = 0.010
# N is the runtime's default; R and B are shorter than the defaults (50, 20) so that the rows in which
# the plant is silent cost fewer lock-step timeouts in the VM. The ramp still passes the runtime's
# cross-field check (R * rate * T >= limit: 10 * 2e6 * 0.01 >= 6e4 N, 10 * 20 * 0.01 >= 2 m/s).
N_FB, R, B = 3, 10, 5
HOIST_ACCEL = 20.0
LT = 1.0                          # lock-step timeout [s]: long enough for a loaded TCG VM
START = 10                        # start command cycle: the first heartbeats and statuses are in
# A short transfer the drives can do in 2 s (crane-plan --tc auto: 2 s for 1 cm, the acceleration
# binds): every row stays inside the transfer, which keeps the VM time of the matrix short.
TC = 2.0
HOPPER_X, HOPPER_Z = 0.01, 0.3
TC_CYCLES = int(round(TC / PERIOD))
F = START + 15                    # the SYNC whose answer a fault first hits: mid-transfer
STOP_RUN = F + N_FB + R + B + 6   # cycles: a fault, its detection and the whole holding sequence
WINDOW = 80                       # cycles of the rows in which control must go on
TRANSFER = [(START, "TRANSFER_TO_HOPPER")]
REQUIRED = ("TrolleyFeedback", "HoistFeedback", "RopeAngle")   # the bridge's feedback set

_crane = configparser.ConfigParser(inline_comment_prefixes=(";",))
_crane.read(os.path.join(ROOT, "config", "crane.ini"))
_rt = configparser.ConfigParser(inline_comment_prefixes=(";",))
_rt.read(os.path.join(ROOT, "config", "runtime.ini"))
LIMITS = dict(max_force=float(_crane["bridge.limits"]["drive_force"]),
              max_hoist_speed=float(_crane["bridge.limits"]["hoist_speed"]),
              force_rate=float(_rt["safety"]["force_rate"]), hoist_accel=HOIST_ACCEL,
              period=PERIOD)

RUNTIME_INI = """
[machine]
kind = bridge
crane = {root}/config/crane.ini
[runtime]
period = {period}
timebase = {timebase}
lockstep_timeout = {lt}
rt_priority = {prio}
[cycle]
hopper_x = {hopper_x}
hopper_z = {hopper_z}
end_x0 = 0.0
end_z0 = 0.0
transfer_tc = {tc}
return_tc = {tc}
dwell = 0.1
handback = 0.1
empty_grab_mass = 5000.0
; the rows' peer has no load cell and every row starts at a fixed scan: the configured masses, no
; load cell (the load-cell rows below configure it themselves, as the shipped runtime.ini does)
mass_source = configured
[safety]
feedback_timeout_cycles = {n}
ramp_cycles = {r}
brake_delay_cycles = {b}
hoist_accel = {hoist_accel}
[can]
interface = vcan1
load_cell = off
[lcm]
url = {url}
"""

EVENT = re.compile(r"crane-runtime: cycle (\d+): (\[rejected\] )?(\w+) -> (\w+) \((\w+), detail (-?\d+)\) ?(.*)")


def events(stderr: str) -> list[dict]:
    out = []
    for line in stderr.splitlines():
        m = EVENT.match(line)
        if m:
            out.append(dict(cycle=int(m[1]), rejected=bool(m[2]), frm=m[3], to=m[4], cause=m[5], text=m[7]))
    return out


def changes(ev):
    return [(e["cycle"], e["to"]) for e in ev if not e["rejected"]]


def write_ini(path, *, lt=LT, timebase="lockstep", prio=0, hopper_x=HOPPER_X, url=""):
    path.write_text(RUNTIME_INI.format(root=ROOT, period=PERIOD, timebase=timebase, lt=lt, prio=prio,
                                       hopper_x=hopper_x, hopper_z=HOPPER_Z, tc=TC, n=N_FB, r=R, b=B, hoist_accel=HOIST_ACCEL, url=url))


_TEMPLATE = Catalogue()   # never used here: each forked helper starts from its own copy


class Proc:
    """A helper (peer, gateway, sim_plant) forked from this test process, which has imported python-can,
    cantools, numpy and parsed the DBC already: under TCG on a busy host a fresh Python needs tens
    of seconds to get that far, more than a whole row. It prints 'ready' on stdout once bound."""

    def __init__(self, fn, argv, log, ready="ready", now=True, wait=600.0):
        self.log_path, self.ready, self.wait, self.name = log, ready, wait, fn.__module__
        r, w = os.pipe()
        logf = open(log, "w")
        pid = os.fork()
        if pid == 0:   # child: never returns into pytest
            rc = 1
            try:
                os.close(r)
                os.dup2(w, 1)
                os.dup2(logf.fileno(), 2)
                sys.stdout = open(1, "w", buffering=1, closefd=False)
                sys.stderr = open(2, "w", buffering=1, closefd=False)
                signal.signal(signal.SIGTERM, signal.SIG_DFL)
                signal.signal(signal.SIGINT, signal.SIG_DFL)
                rc = fn(argv) or 0
            except SystemExit as e:
                rc = e.code if isinstance(e.code, int) else 1
            except BaseException:  # noqa: B902 - the child reports everything, then exits
                import traceback
                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(rc)
        os.close(w)
        logf.close()
        self.pid, self.rc = pid, None
        self.out = os.fdopen(r, "r")
        if now:
            self.wait_ready()

    def poll(self):
        if self.rc is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid == self.pid:
                self.rc = os.waitstatus_to_exitcode(status)
        return self.rc

    def readline(self):
        return self.out.readline()

    def wait_ready(self):
        deadline = time.monotonic() + self.wait
        while self.ready is not None:
            line = self.out.readline()
            if line.strip() == self.ready or not line or time.monotonic() > deadline:
                break
        if self.poll() is not None:
            raise RuntimeError(f"{self.name} did not start: {open(self.log_path).read()[-2000:]}")

    def stop(self, timeout=60.0):
        if self.poll() is None:
            os.kill(self.pid, signal.SIGTERM)
        deadline = time.monotonic() + timeout
        while self.poll() is None:
            if time.monotonic() > deadline:
                os.kill(self.pid, signal.SIGKILL)
                os.waitpid(self.pid, 0)
                self.rc = -9
                break
            time.sleep(0.05)
        self.out.close()


def peer_main(argv):
    return peer.main(argv, cat=_TEMPLATE)


def gateway_main(argv):
    return gateway.main(argv, cat=_TEMPLATE)


def start_capture(path):
    p = subprocess.Popen(["candump", "-L", "vcan1"], stdout=open(path, "w"), stderr=subprocess.DEVNULL)
    time.sleep(0.3)   # bound before the first frame: the monitor must see every frame
    return p


def run_row(tmp_path, build, name, *, cycles, gw=(), peer_args=(), lt=LT, script=f"{START} start 0 0 0\n",
            hopper_x=HOPPER_X, url="", no_lcm=True, env=None):
    """One lock-step run through the gateway; returns stats, events, gateway log, monitor result."""
    ini = tmp_path / f"{name}.ini"
    write_ini(ini, lt=lt, hopper_x=hopper_x, url=url)
    cmds = tmp_path / f"{name}.cmd"
    cmds.write_text(script)
    stats, cap = tmp_path / f"{name}.stats.json", tmp_path / f"{name}.candump"
    dump = start_capture(cap)
    pe = Proc(peer_main, ["--channel", "vcan0", "--log", str(tmp_path / f"{name}.peer.json"), "--idle", "30",
                          *peer_args], tmp_path / f"{name}.peer.log", now=False)
    g = Proc(gateway_main, ["--a", "vcan1", "--b", "vcan0", "--idle", "30", "--log", str(tmp_path / f"{name}.gw.json"),
                            *gw], tmp_path / f"{name}.gw.log", now=False)
    pe.wait_ready()     # both start in parallel: Python starts slowly in the VM
    g.wait_ready()
    try:
        argv = [os.path.join(build, "bin", "crane-runtime"), "--config", str(ini), "--commands", str(cmds),
                "--cycles", str(cycles), "--stats-json", str(stats)] + (["--no-lcm"] if no_lcm else [])
        rt = subprocess.run(argv, capture_output=True, text=True, timeout=600, env=env)
    finally:
        g.stop()
        pe.stop()
        dump.send_signal(signal.SIGTERM)
        dump.wait(timeout=10)
    assert rt.returncode == 0, rt.stderr
    mon = busmon.check(busmon.parse_candump(str(cap)), **LIMITS)
    return dict(stats=json.loads(stats.read_text()), ev=events(rt.stderr), err=rt.stderr,
                peer=json.loads((tmp_path / f"{name}.peer.json").read_text()),
                gw=json.loads((tmp_path / f"{name}.gw.json").read_text()), mon=mon)


def holding_cycle(mon, after):
    """First cycle >= after whose Command has Enable 0 and the brakes closed: the holding state."""
    for c in mon["cycles"]:
        cmd = c.get("Command")
        if cmd and int(cmd["Tick"]) >= after and int(cmd["Enable"]) == 0 and int(cmd["BrakeRelease"]) == 0:
            return int(cmd["Tick"])
    return None


def stop_of(ev):
    return next(((e["cycle"], e["cause"]) for e in ev if e["to"] == "SAFE_STOP" and not e["rejected"]), None)


def record_stop(row, r, fault_sync, cause):
    """Detection and safe-state cycles of a SAFE_STOP expected for a fault first answering SYNC fault_sync."""
    stop = stop_of(r["ev"])
    row.update(detect_bound=N_FB if cause == "feedback_missing" else 1, safe_bound=None)
    row["safe_bound"] = row["detect_bound"] + R + B
    if stop is not None:
        row["detect"] = stop[0] - fault_sync
        row["cause"] = stop[1]
        hold = holding_cycle(r["mon"], stop[0])
        row["safe"] = None if hold is None else hold - fault_sync
    row["violations"] = len(r["mon"]["violations"])
    return stop


def assert_monitor_clean(r):
    assert r["mon"]["violations"] == [], r["mon"]["violations"][:10]
    assert r["mon"]["runtime_frames"] > 0


def assert_stop(row, r, fault_sync, cause):
    stop = record_stop(row, r, fault_sync, cause)
    assert stop is not None, f"no SAFE_STOP; {r['err'][-1500:]}"
    assert stop[1] == cause, r["err"][-1500:]
    assert 1 <= row["detect"] <= row["detect_bound"], (row, r["err"][-1500:])
    assert row["safe"] is not None and row["safe"] <= row["safe_bound"], (row, r["err"][-1500:])
    assert_monitor_clean(r)


def bad_cycles(actions, names=REQUIRED):
    """Cycles in which a required feedback message is missing, from what the gateway did."""
    return sorted({i + 1 for i, name, act in actions if name in names and act == "loss"})


def predicted_stop(bad, n=N_FB, first=START + 1):
    """The documented rule: SAFE_STOP in the N-th consecutive bad cycle of an automatic phase."""
    run, last = 0, None
    for c in bad:
        run = run + 1 if last == c - 1 else 1
        last = c
        if run >= n and c > first:
            return c
    return None


# ---------------------------------------------------------------------------------------------

def test_reference_run_is_clean(tmp_path, build, vcan1, matrix_row):
    """No fault: the schedule of the automatic cycle, and a clean bus. Every row is measured against it."""
    matrix_row.update(id="reference", fault="none (reference run through the gateway)",
                      injection="gateway forwards everything",
                      reaction="the transfer runs as planned: 0 lock-step timeouts, 0 E2E errors")
    r = run_row(tmp_path, build, "ref", cycles=WINDOW)
    matrix_row["violations"] = len(r["mon"]["violations"])
    assert changes(r["ev"]) == TRANSFER, r["err"][-1500:]
    assert r["stats"]["lockstep_timeouts"] == 0 and r["stats"]["e2e_errors"] == 0
    assert_monitor_clean(r)
    assert len(r["mon"]["cycles"]) == WINDOW


def test_plant_stops_responding(tmp_path, build, vcan1, matrix_row):
    f = F
    matrix_row.update(id="plant_silent", fault="the plant stops responding mid-transfer",
                      injection=f"peer answers nothing from SYNC {f} on (feedback, status, heartbeat)",
                      reaction="SAFE_STOP (feedback_missing), ramp, brakes, disabled")
    r = run_row(tmp_path, build, "silent", cycles=STOP_RUN, peer_args=["--mute-from", str(f)])
    assert_stop(matrix_row, r, f, "feedback_missing")
    assert r["stats"]["lockstep_timeouts"] >= N_FB


def test_runtime_killed_drive_watchdog_brakes(tmp_path, build, vcan1, matrix_row):
    """SIGKILL of the runtime mid-transfer: nothing more from it; the plant's drive-side watchdog
    (sim_plant, 50 ms) must report the RPDO timeout and brake. In lock-step the plant's clock is the
    SYNC, so after the kill the test keeps that clock with SYNC alone (as the drive's own timer does
    on a real bus)."""
    import can
    import numpy as np
    cut = START + 90   # 0.9 s into the transfer: the trolley at its top speed (crane-plan: 0.12 m/s)
    wd_cycles = int(math.ceil(0.05 / PERIOD))
    matrix_row.update(id="runtime_killed", fault="the runtime is killed mid-transfer (SIGKILL)",
                      injection=f"gateway cuts after SYNC {cut}, the runtime is SIGKILLed; SYNC goes on",
                      reaction="drive watchdog (sim_plant): RPDO timeout 0x8250, brake",
                      detect_bound=wd_cycles + 2)
    scn = tmp_path / "kill.scn.json"
    scn.write_text(json.dumps({"friction": {"coulomb_coeff": 0.0, "viscous": 0.0},
                               "sensors": {"rope_angle": {"noise_std": 0.0, "quantum": 0.0, "latency": 0.0}}}))
    ini = tmp_path / "kill.ini"
    write_ini(ini)
    cmds = tmp_path / "kill.cmd"
    cmds.write_text(f"{START} start 0 0 0\n")
    cap = tmp_path / "kill.candump"
    trace = tmp_path / "kill.npz"
    dump = start_capture(cap)
    import sim_plant.cli
    plant = Proc(sim_plant.cli.main, ["--machine", "bridge", "--channel", "vcan0", "--mode", "lockstep",
                                      "--scenario", str(scn), "--trace", str(trace)], tmp_path / "kill.plant.log",
                 ready=None)
    # sim_plant says it is ready on stderr
    deadline = time.monotonic() + 600.0
    while "sim_plant: ready" not in open(plant.log_path).read():
        assert plant.poll() is None and time.monotonic() < deadline, open(plant.log_path).read()
        time.sleep(0.1)
    g = Proc(gateway_main, ["--a", "vcan1", "--b", "vcan0", "--idle", "60", "--log", str(tmp_path / "kill.gw.json"),
                            "--cut-at", str(cut)], tmp_path / "kill.gw.log")
    bus = None
    try:
        rt = subprocess.Popen([os.path.join(build, "bin", "crane-runtime"), "--config", str(ini), "--commands",
                               str(cmds), "--no-lcm"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        line = g.readline()
        assert line.strip() == f"cut {cut}", line
        rt.send_signal(signal.SIGKILL)
        rt.wait(timeout=30)
        bus = can.Bus(interface="socketcan", channel="vcan0")
        time.sleep(0.5)
        while bus.recv(timeout=0.0) is not None:
            pass                       # the answers to the runtime's last SYNC
        cat = Catalogue()
        statuses = []
        for k in range(60):
            bus.send(can.Message(arbitration_id=0x080, data=[(cut + 1 + k) % 240 + 1], is_extended_id=False))
            got = {}
            while "TrolleyFeedback" not in got or "TrolleyStatus" not in got:
                m = bus.recv(timeout=30.0)
                assert m is not None, "the plant stopped answering SYNC"
                d = cat.decode(m.arbitration_id, bytes(m.data))
                if d.name is not None and d.reason in ("ok", "wrong_sequence"):
                    # the first frame after our gap is a Profile 11 WRONGSEQUENCE: counted, no values
                    got[d.name] = d.values
            statuses.append(got["TrolleyStatus"])
    finally:
        if bus is not None:
            bus.shutdown()
        g.stop()
        plant.stop(timeout=120)
        dump.send_signal(signal.SIGTERM)
        dump.wait(timeout=10)
    tr = dict(np.load(trace))
    mon = busmon.check(busmon.parse_candump(str(cap)), **LIMITS)
    matrix_row["violations"] = len(mon["violations"])
    first = next((k for k, s in enumerate(statuses) if int(s.get("ErrorCode", -1)) == 0x8250), None)
    v = np.abs(tr["xi_rate"])
    n_cut = cut + 1                      # plant cycles run with the runtime's setpoints (SYNC 0..cut)
    v_cut = float(v[n_cut])
    brake_cycles = wd_cycles + 2 + int(math.ceil(v_cut / 1.0 / PERIOD))   # watchdog, then 1 m/s^2 brake
    rest = next((k for k in range(n_cut, len(v)) if v[k] < 1e-6), None)
    matrix_row.update(detect=None if first is None else first + 1, safe_bound=brake_cycles,
                      safe=None if rest is None else rest - n_cut,
                      note=f"trolley at {v_cut:.2f} m/s when the runtime died")
    assert_monitor_clean({"mon": mon})
    assert 0.02 < v_cut < 0.5      # moving when the runtime died (the test is not idle); 60 SYNCs brake it
    assert first is not None and first + 1 <= matrix_row["detect_bound"], statuses[:10]
    assert rest is not None and rest - n_cut <= brake_cycles, (v_cut, v[n_cut:n_cut + 80])


@pytest.mark.parametrize("p,seed", [(0.01, 1), (0.10, 1)], ids=["1pct", "10pct"])
def test_frame_loss(tmp_path, build, vcan1, matrix_row, p, seed):
    """Seeded loss of every plant frame after the start. The expected reaction is computed from what
    the gateway dropped by the documented rule (N consecutive cycles with a required frame missing ->
    SAFE_STOP), independently of the runtime."""
    pct = int(round(p * 100))
    matrix_row.update(id=f"loss_{pct}pct", fault=f"{pct} % frame loss (every plant frame)",
                      injection=f"gateway drops with p = {p}, seed {seed}, from SYNC {START}",
                      detect_bound=N_FB)
    r = run_row(tmp_path, build, f"loss{pct}", cycles=WINDOW, gw=["--loss", f"{p}:{START}", "--seed", str(seed)])
    bad = bad_cycles(r["gw"]["actions"])
    pred = predicted_stop([c for c in bad if c < WINDOW])
    drops = sum(1 for a in r["gw"]["actions"] if a[2] == "loss")
    matrix_row["note"] = f"{drops} frames dropped, {len(bad)} cycles with a required frame missing"
    stop = stop_of(r["ev"])
    spurious = r["stats"]["lockstep_timeouts"] - len(bad)
    if pred is None:
        matrix_row.update(reaction="no N-cycle gap: the cycle completes, losses counted", safe_bound=None)
        matrix_row["violations"] = len(r["mon"]["violations"])
        assert stop is None or spurious > 0, (stop, bad)
        if stop is None:
            assert changes(r["ev"]) == TRANSFER
        assert r["stats"]["missing"] >= len(bad)
        assert_monitor_clean(r)
    else:
        # the first cycle of the N-cycle gap is pred - N + 1: detection counted from there
        matrix_row["reaction"] = f"SAFE_STOP at cycle {pred} predicted from the drops"
        assert_stop(matrix_row, r, pred - N_FB, "feedback_missing")
        if spurious == 0:
            assert stop[0] == pred, (stop, pred, bad)
        else:
            assert stop[0] <= pred


@pytest.mark.parametrize("d", [1, 4])
def test_delayed_frames(tmp_path, build, vcan1, matrix_row, d):
    f = F
    matrix_row.update(id=f"delay_{d}", fault=f"every plant frame delayed by {d} cycle{'s' if d > 1 else ''}",
                      injection=f"gateway holds frames from SYNC {f} on for {d} SYNCs")
    cycles = WINDOW if d < N_FB else STOP_RUN
    r = run_row(tmp_path, build, f"delay{d}", cycles=cycles, gw=["--delay", f"{d}:{f}"])
    # the feedback set of every SYNC from f on went through the delay line
    assert sum(1 for x in r["gw"]["actions"] if x[2] == "delay") >= len(REQUIRED) * (cycles - f - 1)
    if d < N_FB:
        # d cycles without feedback at the onset (fewer than N), then feedback at least d cycles old:
        # the held frames land behind the node's answer latency and the lock-step timeouts let the
        # runtime run ahead, so their age drifts (2..3 SYNCs in the TCG VM). Within the freshness
        # window (docs/CAN.md "Freshness") nothing is detectable beyond the onset gap; beyond it the
        # frames are stale and the invalid-feedback reaction follows. Both are bounded outcomes.
        matrix_row.update(reaction=f"{d} missing cycle(s) at the onset, then feedback {d}+ cycle(s) old: within "
                                   "the freshness window no reaction; older: stale, SAFE_STOP (feedback_missing)",
                          detect_bound=N_FB, safe_bound=None)
        matrix_row["violations"] = len(r["mon"]["violations"])
        stop = stop_of(r["ev"])
        matrix_row["note"] = (f"E2E errors {r['stats']['e2e_errors']}, lock-step timeouts "
                              f"{r['stats']['lockstep_timeouts']}, phase changes {changes(r['ev'])}")
        if stop is None:
            assert changes(r["ev"]) == TRANSFER, r["err"][-1500:]
            assert r["stats"]["e2e_errors"] == 0
        else:
            assert stop[1] == "feedback_missing", r["err"][-1500:]
            assert stop[0] > f and r["stats"]["e2e_errors"] >= N_FB, r["err"][-1500:]   # stale frames
        assert_monitor_clean(r)
    else:
        matrix_row["reaction"] = "SAFE_STOP (feedback_missing): the first N cycles get nothing"
        assert_stop(matrix_row, r, f, "feedback_missing")


def test_corrupted_frames(tmp_path, build, vcan1, matrix_row):
    one, f = F - 10, F
    matrix_row.update(id="corrupt_crc", fault="corrupted frames (one payload bit flipped)",
                      injection=f"TrolleyFeedback corrupted at SYNC {one} (once) and {f}..{f + N_FB - 1}",
                      reaction="CRC error counted; one frame: no reaction; N in a row: SAFE_STOP")
    r = run_row(tmp_path, build, "corrupt", cycles=STOP_RUN,
                gw=["--corrupt", f"TrolleyFeedback:{one}:{one + 1}", "--corrupt", f"TrolleyFeedback:{f}:{f + N_FB}"])
    assert r["stats"]["e2e_errors"] >= 1 + N_FB, r["err"][-1500:]
    assert stop_of(r["ev"])[0] > one + 1, r["err"][-1500:]        # the single one did not stop it
    assert_stop(matrix_row, r, f, "feedback_missing")


def test_replayed_single_frame(tmp_path, build, vcan1, matrix_row):
    f, k = F, 5
    matrix_row.update(id="replay_one", fault="a replayed frame (stale counter)",
                      injection=f"TrolleyFeedback of SYNC {f - k} sent again in place of SYNC {f}'s",
                      reaction="E2E error counted (and the next frame: counter jump), below N: no stop",
                      detect_bound=1)
    r = run_row(tmp_path, build, "replay1", cycles=WINDOW, gw=["--replay", f"TrolleyFeedback:{f}:{f + 1}:{k}"])
    matrix_row["violations"] = len(r["mon"]["violations"])
    matrix_row["detect"] = 1 if r["stats"]["e2e_errors"] >= 1 else None
    assert r["stats"]["e2e_errors"] in (1, 2)
    assert changes(r["ev"]) == TRANSFER
    assert_monitor_clean(r)


HEAVY_GAP = ("no load supervision without a load cell ([can] load_cell = off; the shipped default is required) and no "
             "tracking supervision: with the feedback off the runtime runs a grab three times heavier than "
             "configured through the transfer into the discharge; with the load cell the start is refused "
             "(the heavy_grab row)")


def test_replayed_sequence(tmp_path, build, vcan1, matrix_row):
    f, k, n = F, 5, 10
    matrix_row.update(id="replay_run", fault="a replayed run of frames (old sequence)",
                      injection=f"TrolleyFeedback of SYNC i-{k} in place of SYNC i's, i = {f}..{f + n - 1}",
                      reaction="the first frame: E2E counter jump; the rest, in sequence for Profile 11: "
                               "stale freshness (their SYNC echo is 5 SYNCs old, window 2), each one counted "
                               "as an E2E error: SAFE_STOP (feedback_missing) after N", detect_bound=N_FB)
    r = run_row(tmp_path, build, "replayn", cycles=STOP_RUN + n,
                gw=["--replay", f"TrolleyFeedback:{f}:{f + n}:{k}"])
    matrix_row["note"] = f"E2E errors {r['stats']['e2e_errors']}, phase changes {changes(r['ev'])}"
    matrix_row["violations"] = len(r["mon"]["violations"])
    assert sum(1 for x in r["gw"]["actions"] if x[2].startswith("replay")) == n   # the fault happened
    assert_monitor_clean(r)
    assert r["stats"]["e2e_errors"] >= N_FB, r["err"][-1500:]     # every replayed frame up to the stop
    assert_stop(matrix_row, r, f, "feedback_missing")


def test_error_frames_error_passive(tmp_path, build, vcan1, matrix_row):
    a, b, n = F, F + 40, 40
    matrix_row.update(id="error_frames", fault="error-frame flood (controller error passive)",
                      injection=f"{n} error frames (CRTL + PROT, RX passive) per cycle on vcan1, SYNC {a}..{b - 1}",
                      reaction="counted by the port, error passive still communicates: no reaction")
    r = run_row(tmp_path, build, "errfr", cycles=WINDOW, gw=["--error-frames", f"{a}:{b}:{n}"])
    matrix_row["violations"] = len(r["mon"]["violations"])
    assert sum(1 for x in r["gw"]["actions"] if x[2] == f"error_frames {n}") == b - a   # the flood happened
    assert changes(r["ev"]) == TRANSFER, r["err"][-1500:]
    assert r["stats"]["e2e_errors"] == 0
    assert_monitor_clean(r)


def test_bus_off(tmp_path, build, vcan1, matrix_row):
    f = F
    matrix_row.update(id="bus_off", fault="bus-off of the runtime's controller",
                      injection=f"bus-off error frame after SYNC {f}; 'restarted' after 2.5 s of silence",
                      reaction="SAFE_STOP (bus_off) the cycle it is read; nothing sent while off; "
                               "the holding sequence goes on from where it is after the restart")
    r = run_row(tmp_path, build, "busoff", cycles=STOP_RUN, gw=["--bus-off", f"{f}:2.5"])
    assert_stop(matrix_row, r, f, "bus_off")
    assert stop_of(r["ev"])[0] == f + 1
    # while bus-off the port sends nothing: the Command ticks on the wire skip the silent cycles
    ticks = [int(c["Command"]["Tick"]) for c in r["mon"]["cycles"] if "Command" in c]
    gaps = [(t0, t1) for t0, t1 in zip(ticks, ticks[1:]) if t1 != t0 + 1]
    matrix_row["note"] = f"silent cycles on the wire: {gaps}"
    assert len(gaps) == 1 and gaps[0][0] == f, gaps   # cycle f + 1 already knows: silent from there


@pytest.mark.skipif(not os.path.exists("/usr/bin/stress-ng"), reason="stress-ng missing")
def test_cpu_overload_overruns(tmp_path, build, vcan1, lcm_env, matrix_row):
    """Real-time timebase (SCHED_FIFO 80) on the memory interface, so a slow Python peer cannot stop it
    first; stress-ng at SCHED_FIFO 90 on the same CPU takes 90 % of it in 40 ms slices."""
    import lcm
    from craneruntime import telemetry_t
    k = int(_rt["runtime"]["overrun_fault_cycles"])
    matrix_row.update(id="overrun", fault="CPU overload forcing overruns (stress-ng)",
                      injection="stress-ng --cpu 1 --cpu-load 90 --cpu-load-slice 40, SCHED_FIFO 90, same CPU",
                      reaction=f"FAULT (overrun) after {k} consecutive overruns", detect_bound=1)
    ini = tmp_path / "ovr.ini"
    write_ini(ini, timebase="realtime", prio=80, url=LCM_URL)
    stats = tmp_path / "ovr.json"
    tel = []
    lc = lcm.LCM(LCM_URL)
    lc.subscribe("CRANE_TELEMETRY", lambda c, d: tel.append(telemetry_t.decode(d)))
    stress = subprocess.Popen(["taskset", "-c", "1", "stress-ng", "--cpu", "1", "--cpu-load", "90",
                               "--cpu-load-slice", "40", "--sched", "fifo", "--sched-prio", "90", "-t", "60"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        rt = subprocess.Popen(["taskset", "-c", "1", os.path.join(build, "bin", "crane-runtime"), "--config",
                               str(ini), "--interface", "memory", "--cycles", "150", "--stats-json", str(stats)],
                              env=lcm_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        while rt.poll() is None:
            lc.handle_timeout(50)
        err = rt.stderr.read()
        for _ in range(20):
            lc.handle_timeout(20)
    finally:
        stress.send_signal(signal.SIGTERM)
        stress.wait(timeout=30)
    assert rt.returncode == 0, err
    st = json.loads(stats.read_text())
    ev = events(err)
    fault = next((e["cycle"] for e in ev if e["to"] == "FAULT"), None)
    matrix_row["note"] = f"{st['overruns']} overruns in {st['cycles']} cycles, {len(tel)} telemetry messages"
    assert st["overruns"] >= k, st
    assert fault is not None and st["final_phase"] == "FAULT" and st["cause"] == "overrun", (st, ev)
    by_cycle = {m.cycle: m.overruns for m in tel}
    # telemetry of cycle c carries the overruns counted up to the end of cycle c - 1: the k-th
    # consecutive one ended cycle fault - 1
    if all(c in by_cycle for c in (fault - k, fault)):
        assert by_cycle[fault] - by_cycle[fault - k] == k
        matrix_row["detect"] = 1
    matrix_row.update(safe_bound=1, safe=1)


def test_lcm_unavailable(tmp_path, build, vcan1, lcm_env, matrix_row):
    """LCM cannot even be opened (no multicast route): control runs the whole cycle unchanged and every
    publish is counted as failed."""
    matrix_row.update(id="lcm_down", fault="LCM unavailable (no multicast route)",
                      injection="the 224.0.0.0/4 route removed before the start",
                      reaction="control goes on, every publish counted as failed")
    subprocess.run(["ip", "route", "del", "224.0.0.0/4", "dev", "lo"], check=True)
    try:
        r = run_row(tmp_path, build, "lcm", cycles=WINDOW, url=LCM_URL, no_lcm=False)
    finally:
        subprocess.run(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)
    st = r["stats"]
    matrix_row["note"] = (f"{st['telemetry_published']} telemetry publish attempts, "
                          f"{st['telemetry_failures']} failures counted (telemetry and events)")
    matrix_row["violations"] = len(r["mon"]["violations"])
    assert changes(r["ev"]) == TRANSFER, r["err"][-1500:]
    assert st["telemetry_failures"] >= WINDOW
    assert_monitor_clean(r)


def test_infeasible_limits_reject_the_start(tmp_path, build, vcan1, matrix_row):
    """A transfer the drive cannot do (9 m in 2 s needs more than 60 kN): the start is rejected at
    phase entry, nothing automatic is ever sent (never a clamp)."""
    matrix_row.update(id="infeasible", fault="infeasible limits (a 9 m transfer in 2 s)",
                      injection="start command for a plan far beyond the drive's force, speed and "
                                "acceleration limits", detect_bound=0,
                      reaction="start rejected at phase entry, stays WAIT_HANDOVER, MANUAL")
    r = run_row(tmp_path, build, "infeas", cycles=START + 20, hopper_x=9.0)
    rej = [e for e in r["ev"] if e["rejected"]]
    matrix_row["note"] = rej[0]["text"] if rej else "no rejection"
    matrix_row["violations"] = len(r["mon"]["violations"])
    assert changes(r["ev"]) == [] and [e["cycle"] for e in rej] == [START], r["err"]
    matrix_row["detect"] = 0
    assert all(int(c["Command"]["Mode"]) != busmon.MODE_AUTOMATIC and int(c["Command"]["Enable"]) == 0
               for c in r["mon"]["cycles"] if "Command" in c)
    assert_monitor_clean(r)


def test_heavier_grab(tmp_path, build, vcan1, matrix_row):
    m = 3.0 * float(_crane["bridge"]["m"])
    matrix_row.update(id="heavy_grab_no_load_cell", fault=f"a grab far heavier than configured ({m / 1000:.1f} t vs "
                                             f"{float(_crane['bridge']['m']) / 1000:.1f} t), "
                                             "load cell off ([can] load_cell = off)",
                      injection="peer's true mass", reaction="expected: detected before the discharge",
                      detect_bound=TC_CYCLES)
    end = START + TC_CYCLES
    r = run_row(tmp_path, build, "heavy", cycles=end + 20, peer_args=["--payload-mass", str(m)])
    matrix_row["violations"] = len(r["mon"]["violations"])
    x_end = r["peer"][end]["x"]
    matrix_row["note"] = (f"at the end of the transfer the payload is at x = {x_end * 1000:.1f} mm of "
                          f"{HOPPER_X * 1000:.1f} mm planned; phase changes {changes(r['ev'])}")
    assert_monitor_clean(r)
    assert abs(x_end - HOPPER_X) > 0.2 * HOPPER_X      # the fault is real: the grab ends far off
    nominal = [(START, "TRANSFER_TO_HOPPER"), (end, "DISCHARGE"), (end + 10, "RETURN_TO_VESSEL")]
    if changes(r["ev"]) == nominal:
        pytest.xfail(HEAVY_GAP)
    stop = stop_of(r["ev"])
    assert stop is not None and stop[0] <= end, r["ev"]


# ------------------------------------------------------------------------- load cell rows (host)
# The load cell (RopeLoad 0x286, issue 15) and the load supervision (docs/RUNTIME.md "Load
# supervision"): crane-runtime's program over the offline path (crane-offline-loop, the memory
# port, sim_plant in-process with its load cell; cranebench.offline_loop), so these rows need no
# bus and run on the host. The fault is injected into the plant's RopeLoad values before they are
# encoded (the frame keeps its E2E protection: a sensor fault, not a bus fault). Every frame both
# ways is written in candump -L format and checked by the same bus monitor. Bounds from the
# documented rules, with the run's own configuration (read back from its runtime.ini):
# silent N = feedback_timeout_cycles, stuck S = load_stuck_cycles, change: the moving mean of W =
# load_window_cycles samples leaves the handover's estimate by more than tol x m after
# floor(W tol m / m_handover) + 1 doubled samples; safe state R + B after the trigger.
LOAD_START_DELAY = 1.0            # [s] one load window (50 scans at 10 ms) at rest before the start
LOAD_FAULT_AFTER = 1.5            # [s] into the transfer: the trolley and the pendulum are moving
LOAD_NOISE = 200.0                # [N] rms, as bench/scenarios/bridge_real_cycle.toml


def load_row(tmp_path, build, name, monkeypatch, *, rule=None, mass=None, after=None):
    """One offline run of the bridge with the load cell required and the measured mass; rule(t, F):
    the RopeLoad force to send instead of F at plant time t (None: no frame). Returns the run's
    telemetry, the configuration, the scans the rule changed and the bus monitor's result."""
    import craneconfig
    from cranebench import offline_loop, scenario as runner
    from sim_plant.can_io import CanAdapter
    plant = {"sensors": {"load_cell": {"noise_std": LOAD_NOISE, "quantum": 10.0, "latency": 0.05}}}
    if mass is not None:
        plant["payload"] = {"mass": mass}
    doc = {"machine": "bridge", "name": name, "period": PERIOD, "substeps": 1,
           "cycles": {"count": 1, "start_delay": LOAD_START_DELAY},
           "runtime_ini": {"cycle": {"mass_source": "measured", "empty_grab_mass": 5000.0},
                           "can": {"load_cell": "required"}, "control": {"feedback": "on", "hold_time": 2.0}},
           "plant": plant}
    spec = runner.prepare(runner.validate(doc, name, name), tmp_path, candump=True)
    rt = craneconfig.load_runtime(Path(spec["ini"]))
    start = int(round(LOAD_START_DELAY / PERIOD))
    spec["cycles"] = start + int(round((after or 3.0) / PERIOD))
    hit = []
    if rule is not None:
        orig = CanAdapter.feedback_frames

        def frames(self, fb):
            out = []
            for n, v in orig(self, fb):
                if n == "RopeLoad":
                    f = rule(fb.t, v["Force"])
                    if f is not v["Force"]:
                        hit.append(int(round(fb.t / PERIOD)))   # read by the runtime in this scan
                    if f is None:
                        continue
                    v = {**v, "Force": f}
                out.append((n, v))
            return out
        monkeypatch.setattr(CanAdapter, "feedback_frames", frames)
    tel = offline_loop.run_offline(spec, Path(build))
    lim = dict(LIMITS, hoist_accel=float(rt.safety.hoist_accel))
    mon = busmon.check(busmon.parse_candump(spec["candump"]), **lim)
    return dict(tel=tel, rt=rt, start=start, hit=hit, mon=mon, spec=spec)


def load_stop(r):
    from cranebench.closed_loop import CAUSES, PHASES
    ph = r["tel"]["phase"].astype(int)
    k = next((i for i in range(len(ph)) if PHASES[ph[i]] == "SAFE_STOP"), None)
    return None if k is None else (int(r["tel"]["cycle"][k]), CAUSES[int(r["tel"]["cause"][k])])


def assert_load_stop(row, r, cause, detect_bound):
    """SAFE_STOP with the cause within detect_bound scans of the first faulty reading, then the holding
    sequence within R + B; the bus clean."""
    rt = r["rt"]
    R, B = int(rt.safety.ramp_cycles), int(rt.safety.brake_delay_cycles)
    first = r["hit"][0] if r["hit"] else None
    row.update(detect_bound=detect_bound, safe_bound=detect_bound + R + B, violations=len(r["mon"]["violations"]))
    stop = load_stop(r)
    assert first is not None and first > r["start"], (first, r["start"])    # injected in the transfer
    assert stop is not None, "no SAFE_STOP"
    row["detect"] = stop[0] - first + 1
    row["cause"] = stop[1]
    hold = holding_cycle(r["mon"], stop[0])
    row["safe"] = None if hold is None else hold - first + 1
    assert stop[1] == cause, stop
    assert 1 <= row["detect"] <= detect_bound, row
    assert row["safe"] is not None and row["safe"] <= row["safe_bound"], row
    assert_monitor_clean(r)


def fault_from(t0, value):
    """A rule: from plant time t0 on, value(F) in place of the reading F."""
    return lambda t, f: value(f) if t >= t0 - 1e-9 else f


T_FAULT = LOAD_START_DELAY + LOAD_FAULT_AFTER


def rated_mass():
    """crane.ini m of the bridge: the full grab, the load supervision's reference."""
    return float(_crane["bridge"]["m"])


@pytest.mark.host
def test_load_cell_reference(tmp_path, build, matrix_row, monkeypatch):
    """No fault: the transfer runs with the measured mass and no load trip (every other load row is
    measured against this one)."""
    matrix_row.update(id="load_reference", fault="none (load cell required, measured mass)",
                      injection="host, offline path (crane-offline-loop + sim_plant, memory port), load cell 200 N rms",
                      reaction="the transfer starts with the load cell's estimate and runs: no load trip")
    r = load_row(tmp_path, build, "loadref", monkeypatch, after=LOAD_FAULT_AFTER + 3.0)
    matrix_row["violations"] = len(r["mon"]["violations"])
    ph = r["tel"]["phase"].astype(int)
    assert ph[-1] == 1 and load_stop(r) is None                      # still in TRANSFER_TO_HOPPER
    m = float(rated_mass())
    est = float(r["tel"]["load_mass"][r["start"]])
    matrix_row["note"] = f"estimate {est:.0f} kg at the start, true {m:.0f} kg"
    assert abs(est - m) <= 0.02 * m
    assert_monitor_clean(r)



@pytest.mark.host
def test_load_cell_silent(tmp_path, build, matrix_row, monkeypatch):
    matrix_row.update(id="load_silent", fault="load cell silent mid-transfer",
                      injection=f"host, offline path: no RopeLoad frame from {LOAD_FAULT_AFTER} s into the transfer on",
                      reaction="SAFE_STOP (load_cell) after feedback_timeout_cycles scans without a valid frame")
    r = load_row(tmp_path, build, "loadsilent", monkeypatch, rule=fault_from(T_FAULT, lambda f: None))
    assert_load_stop(matrix_row, r, "load_cell", int(r["rt"].safety.feedback_timeout_cycles))


@pytest.mark.host
def test_load_cell_stuck(tmp_path, build, matrix_row, monkeypatch):
    frozen = []

    def stuck(f):
        if not frozen:
            frozen.append(f)
        return frozen[0]
    matrix_row.update(id="load_stuck", fault="load cell stuck mid-transfer",
                      injection=f"host, offline path: RopeLoad frozen at its reading {LOAD_FAULT_AFTER} s into the transfer "
                                "(frames still E2E-valid)",
                      reaction="SAFE_STOP (load_cell) after load_stuck_cycles scans of one reading in motion")
    r = load_row(tmp_path, build, "loadstuck", monkeypatch, rule=fault_from(T_FAULT, stuck), after=4.0)
    # the first frozen frame is the onset's own reading: S repeats follow it
    assert_load_stop(matrix_row, r, "load_cell", int(r["rt"].safety.load_stuck_cycles) + 1)


@pytest.mark.host
def test_load_cell_reading_double(tmp_path, build, matrix_row, monkeypatch):
    matrix_row.update(id="load_double", fault="load cell reading 2x mid-transfer (gain fault)",
                      injection=f"host, offline path: RopeLoad force x 2 from {LOAD_FAULT_AFTER} s into the transfer on",
                      reaction="SAFE_STOP (load_change): the moving mean leaves the handover's estimate by "
                               "more than load_change_tolerance x m")
    r = load_row(tmp_path, build, "loaddouble", monkeypatch, rule=fault_from(T_FAULT, lambda f: 2.0 * f))
    c = r["rt"].cycle
    est = float(r["tel"]["load_mass"][r["start"]])
    # the smallest count k of doubled samples whose excess k / W x estimate clears tol x m by four
    # standard deviations of the window's mean (the load cell's 200 N rms over W samples): at the
    # threshold itself the noise decides
    W = int(c.load_window_cycles)
    sigma = LOAD_NOISE / float(_crane["bridge"]["g"]) / math.sqrt(W)
    bound = math.floor(W * (c.load_change_tolerance * rated_mass() + 4.0 * sigma) / est) + 1
    assert_load_stop(matrix_row, r, "load_change", bound)


def _overload_row(tmp_path, build, matrix_row, monkeypatch, name, mass):
    """A start with the true mass above overload_factor x m is refused at the start command; the
    same run at the rated mass starts (so the refusal is the mass's)."""
    r = load_row(tmp_path, build, name, monkeypatch, mass=mass, after=1.0)
    ok = load_row(tmp_path, build, name + "ok", monkeypatch, after=1.0)
    factor = float(r["rt"].cycle.overload_factor)
    est = float(r["tel"]["load_mass"][r["start"]])
    ph, ph_ok = r["tel"]["phase"].astype(int), ok["tel"]["phase"].astype(int)
    matrix_row.update(detect_bound=0, violations=len(r["mon"]["violations"]),
                      note=f"estimate {est / 1000:.1f} t against the limit {factor:g} x {rated_mass() / 1000:.1f} t; "
                           f"at the rated mass the same start is taken")
    assert mass > factor * rated_mass() and est > factor * rated_mass()
    assert ph_ok[r["start"]] == 1                                    # the reference starts at the command
    assert set(ph.tolist()) == {0}, sorted(set(ph.tolist()))         # never leaves WAIT_HANDOVER
    matrix_row["detect"] = 0
    assert all(int(c["Command"]["Mode"]) != busmon.MODE_AUTOMATIC and int(c["Command"]["Enable"]) == 0
               for c in r["mon"]["cycles"] if "Command" in c)
    assert_monitor_clean(r)


@pytest.mark.host
def test_overload_at_the_start(tmp_path, build, matrix_row, monkeypatch):
    m = 1.2 * rated_mass()
    matrix_row.update(id="load_overload", fault=f"overload at the start ({m / 1000:.1f} t, rated "
                                                 f"{rated_mass() / 1000:.1f} t)",
                      injection="host, offline path: the plant's true payload mass, load cell required",
                      reaction="start refused (the event names cycle.overload_factor x crane.ini m): stays "
                               "WAIT_HANDOVER, MANUAL, nothing automatic sent")
    _overload_row(tmp_path, build, matrix_row, monkeypatch, "overload", m)


@pytest.mark.host
def test_heavier_grab_with_the_load_cell(tmp_path, build, matrix_row, monkeypatch):
    m = 3.0 * rated_mass()
    matrix_row.update(id="heavy_grab", fault=f"a grab far heavier than configured ({m / 1000:.1f} t vs "
                                             f"{rated_mass() / 1000:.1f} t), load cell required",
                      injection="host, offline path: the plant's true payload mass",
                      reaction="start refused by the load supervision (overload): no transfer")
    _overload_row(tmp_path, build, matrix_row, monkeypatch, "heavy", m)
