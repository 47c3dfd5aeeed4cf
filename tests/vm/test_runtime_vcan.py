"""crane-runtime on real vcan against a scripted python-can peer (tests/vm/peer.py), lock-step.

Asserted: a full automatic cycle with every phase change at its exact cycle; the SYNC and
setpoint stream (SYNC counter 1..240, Command.Tick = cycle, every runtime frame passes the
peer's E2E and range checks); the E2E counters (a corrupted frame counted, no stop below N; the counter jump after a gap);
feedback timeout -> SAFE_STOP at its cycle bound, the ramp to the holding action, restart by an
explicit reset; telemetry without sequence gaps, every message captured by lcm-logger.
Timing never decides a verdict: lock-step makes the cycle numbers exact.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from conftest import LCM_URL, ROOT

HERE = os.path.dirname(os.path.abspath(__file__))
PY = sys.executable
N_FB, R, B = 3, 50, 20
HANDBACK = 10                  # handback = 0.1 s at 10 ms
# HANDBACK lasts handback, at least the brake-in (brake delay, then ramp: docs/CONTROL.md)
HB_CYCLES = max(HANDBACK, R + B)

RUNTIME_INI = """
[machine]
kind = bridge
crane = {root}/config/crane.ini
[runtime]
period = 0.010
timebase = lockstep
lockstep_timeout = 2.0
[cycle]
hopper_x = 1.5
hopper_z = 1.0
end_x0 = 0.0
end_z0 = 0.0
transfer_tc = 8.0
return_tc = 8.0
dwell = 0.2
handback = 0.1
empty_grab_mass = 5000.0
[safety]
feedback_timeout_cycles = {n_fb}
ramp_cycles = {r}
brake_delay_cycles = {b}
[can]
interface = vcan0
"""


class Subscriber:
    """In-process LCM subscriber of telemetry and events."""

    def __init__(self):
        import lcm
        from craneruntime import event_t, telemetry_t
        self.lc = lcm.LCM(LCM_URL)
        self.tel, self.ev = [], []
        self.lc.subscribe("CRANE_TELEMETRY", lambda c, d: self.tel.append(telemetry_t.decode(d)))
        self.lc.subscribe("CRANE_EVENTS", lambda c, d: self.ev.append(event_t.decode(d)))
        self.stop = False
        self.th = threading.Thread(target=self._run, daemon=True)
        self.th.start()

    def _run(self):
        while not self.stop:
            self.lc.handle_timeout(50)

    def close(self):
        time.sleep(0.5)
        self.stop = True
        self.th.join(5)


def run(tmp_path, build, env, name, script, cycles, peer_args=()):
    import lcm
    ini = tmp_path / f"{name}.ini"
    ini.write_text(RUNTIME_INI.format(root=ROOT, n_fb=N_FB, r=R, b=B))
    cmds = tmp_path / f"{name}.cmd"
    cmds.write_text(script)
    stats, peer_log, lcm_log = (tmp_path / f"{name}.{s}" for s in ("json", "peer.json", "lcmlog"))
    site = os.path.dirname(os.path.dirname(lcm.__file__))
    logger = subprocess.Popen([os.path.join(site, "bin", "lcm-logger"), f"--lcm-url={LCM_URL}", "-f",
                               str(lcm_log)], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    sub = Subscriber()
    peer = subprocess.Popen([PY, os.path.join(HERE, "peer.py"), "--log", str(peer_log), "--idle", "5",
                             *peer_args], env=env, stdout=subprocess.PIPE, text=True)
    assert peer.stdout.readline().strip() == "ready"
    time.sleep(0.3)  # the logger subscribes
    rt = subprocess.run([os.path.join(build, "bin", "crane-runtime"), "--config", str(ini), "--commands",
                         str(cmds), "--cycles", str(cycles), "--stats-json", str(stats)],
                        env=env, capture_output=True, text=True, timeout=150)
    peer.wait(timeout=30)
    sub.close()
    logger.send_signal(signal.SIGINT)
    logger.wait(timeout=10)
    assert rt.returncode == 0, rt.stderr
    log = lcm.EventLog(str(lcm_log), "r")
    logged = [craneruntime_seq(e) for e in log if e.channel == "CRANE_TELEMETRY"]
    return (json.loads(stats.read_text()), json.loads(peer_log.read_text()), sub, logged, rt.stderr)


def craneruntime_seq(e):
    from craneruntime import telemetry_t
    return telemetry_t.decode(e.data).seq


def check_stream(recs, cycles):
    assert len(recs) == cycles
    for i, r in enumerate(recs):
        assert r["i"] == i
        assert r["sync"] == (i % 240) + 1, f"SYNC counter at cycle {i}"
        assert r["tick"] == i, f"Command.Tick at cycle {i}"
        assert r["bad"] == 0, f"runtime frame failed the peer's E2E/range check at cycle {i}"
        assert r["frames"] == (5 if i % 10 == 0 else 4), f"frames before SYNC {i}"  # cmd, trolley, hoist, [hb], sync


def check_telemetry(sub, logged, cycles):
    seqs = [m.seq for m in sub.tel]
    assert seqs == list(range(cycles)), "telemetry sequence gaps"
    assert [m.cycle for m in sub.tel] == list(range(cycles))
    assert logged == list(range(cycles)), "lcm-logger missed telemetry"


def test_full_automatic_cycle(tmp_path, build, lcm_env):
    cycles = 1660 + HB_CYCLES
    st, recs, sub, logged, err = run(tmp_path, build, lcm_env, "full", "20 start 0 0 0\n", cycles)
    assert st["cycles"] == cycles and st["lockstep_timeouts"] == 0 and st["e2e_errors"] == 0
    assert st["final_phase"] == "WAIT_HANDOVER"
    check_stream(recs, cycles)
    changes = [(e.cycle, e.phase_name) for e in sub.ev if not e.rejected]
    # tc = 8 s at 10 ms: 800 cycles per transfer; dwell 20, handback 10
    assert changes == [(20, "TRANSFER_TO_HOPPER"), (820, "DISCHARGE"), (840, "RETURN_TO_VESSEL"),
                       (1640, "HANDBACK"), (1640 + HB_CYCLES, "WAIT_HANDOVER")], err
    assert all(r["mode"] == 2 for r in recs[20:1640]) and recs[10]["mode"] == 1
    assert max(abs(r["force"]) for r in recs) < 60000.0
    tel = sub.tel
    assert abs(tel[819].ref_x - 1.5) < 1e-3 and abs(tel[819].ref_z - 1.0) < 1e-3
    assert abs(tel[1639].meas_x) < 0.1 and abs(tel[1639].meas_z) < 1e-3   # back at end point 0
    check_telemetry(sub, logged, cycles)


def test_e2e_timeout_safe_stop_restart(tmp_path, build, lcm_env):
    cycles = 260 + HB_CYCLES
    st, recs, sub, logged, err = run(
        tmp_path, build, lcm_env, "faults", "20 start 0 0 0\n240 reset\n", cycles,
        ["--corrupt", "HoistFeedback:100:101", "--drop", "TrolleyFeedback:150:154"])
    check_stream(recs, cycles)
    # one corrupted frame: counted (CRC), below N, no reaction (the next counter jump of 2 is within
    # max_delta); 4 dropped: 4 lock-step timeouts, missing (not E2E errors: each missing cycle is
    # reported to the E2E state as NO_NEW_DATA, so the counter jump after the gap is accepted)
    assert st["lockstep_timeouts"] == 4
    assert st["e2e_errors"] == 1
    tel = {m.cycle: m for m in sub.tel}
    assert tel[102].e2e_errors == 1 and tel[102].phase == 1
    changes = [(e.cycle, e.phase_name, e.cause_name) for e in sub.ev if not e.rejected]
    # the answer to SYNC 150 is read in cycle 151: missing at 151, 152, 153 -> SAFE_STOP at 153
    stop = 150 + N_FB
    assert changes[0] == (20, "TRANSFER_TO_HOPPER", "none")
    assert changes[1] == (stop, "SAFE_STOP", "feedback_missing"), err
    # the ramp to the holding action from the last value sent before the trigger
    f0 = recs[stop - 1]["force"]
    for k in range(R):
        assert abs(recs[stop + k]["force"]) <= abs(f0) + 0.1
        assert recs[stop + k]["hmode"] == 2 and recs[stop + k]["brake"]
    assert recs[stop + R - 1]["force"] == 0.0
    assert recs[stop + R]["hmode"] == 0 and not recs[stop + R]["brake"]
    assert recs[stop + R + B - 1]["enable"] and not recs[stop + R + B]["enable"]
    # stays stopped without a command; reset at 240 pulses FaultReset, HANDBACK at 241, WAIT after it
    assert all(r["phase"] == 5 for r in recs[stop:240])
    assert recs[240]["reset"]
    assert changes[2:] == [(241, "HANDBACK", "none"), (241 + HB_CYCLES, "WAIT_HANDOVER", "none")]
    check_telemetry(sub, logged, cycles)
