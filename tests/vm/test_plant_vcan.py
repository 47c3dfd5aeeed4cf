"""sim_plant over a real vcan0 (issue 5): the plant process in lock-step against a scripted python-can
controller. Checks that setpoints go in and feedback comes out through the DBC with E2E, that the
paper's feedforward through the non-linear plant ends at rest (residual sway < 0.01 deg), that two
lock-step runs give bit-identical traces, and that the drive-side watchdog brakes when the setpoints
stop while SYNC goes on.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
import plant_peer  # noqa: E402  (this directory: pytest's import path)

G = 9.81
ERR_RPDO_TIMEOUT = 0x8250  # CiA 301: RPDO timeout, what the plant's drive reports on its watchdog


@pytest.fixture
def cat():
    """A fresh receiver per plant process: a restarted plant starts its E2E alive counters again."""
    from cranecan.catalogue import Catalogue
    return Catalogue()


@pytest.fixture
def bus():
    import can
    b = can.Bus(interface="socketcan", channel="vcan0", receive_own_messages=False)
    yield b
    b.shutdown()


_PLANTS: list = []


@pytest.fixture(autouse=True)
def _no_stray_plant():
    """No plant process outlives its test: a stray one would answer the next test's SYNCs."""
    yield
    while _PLANTS:
        proc = _PLANTS.pop()
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)


def start_plant(tmp_path, name, scenario: dict):
    scn = tmp_path / f"{name}.json"
    scn.write_text(json.dumps(scenario))
    trace = tmp_path / f"{name}.npz"
    log = open(tmp_path / f"{name}.log", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "sim_plant", "--machine", "bridge", "--channel", "vcan0",
                             "--mode", "lockstep", "--scenario", str(scn), "--trace", str(trace)],
                            cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, text=True)
    proc.log = log
    _PLANTS.append(proc)
    # lock-step: the first SYNC must find the plant listening (Python starts slowly under TCG: ~10 s
    # on an idle 2-core host, far longer when other guests share the cores)
    deadline = time.monotonic() + 600.0
    while "sim_plant: ready" not in (tmp_path / f"{name}.log").read_text():
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"sim_plant did not start (rc {proc.poll()}): {(tmp_path / f'{name}.log').read_text()}")
        time.sleep(0.1)
    return proc, trace


def drive(proc, bus, cat, setpoints):
    """plant_peer.run with the plant's log in the error when it does not answer."""
    try:
        return plant_peer.run(bus, cat, setpoints)
    except TimeoutError as e:
        proc.log.seek(0)
        raise AssertionError(f"{e}; plant rc {proc.poll()}, log: {proc.log.read()[-3000:]}") from None


def stop_plant(proc, trace):
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=120)
    proc.log.seek(0)
    out = proc.log.read()
    assert proc.returncode == 0, out
    return dict(np.load(trace))


IDEAL = {"friction": {"coulomb_coeff": 0.0, "viscous": 0.0},
         "sensors": {"rope_angle": {"noise_std": 0.0, "quantum": 0.0, "latency": 0.0}}}


def test_feedforward_through_the_plant_ends_at_rest(tmp_path, bus, cat):
    crane_plan = os.path.join(os.environ.get("CRANE_BUILD", os.path.join(ROOT, "build")), "bin", "crane-plan")
    prof = plant_peer.planned_profile(crane_plan)
    sp = plant_peer.setpoints_per_cycle(prof, hold_cycles=300)
    proc, trace = start_plant(tmp_path, "ff", IDEAL)
    fb = drive(proc, bus, cat, sp)
    tr = stop_plant(proc, trace)
    assert len(fb) == len(sp)
    # feedback through the DBC matches the true state it was sampled from (1 um position steps)
    assert abs(fb[-1]["TrolleyFeedback"]["Position"] - tr["xi"][-1]) < 1e-5
    sway = plant_peer.residual_sway_deg(list(tr["psi"]), list(tr["psi_rate"]), float(tr["rope_length"][-1]), G)
    print(f"feedforward over vcan: residual sway {sway:.2e} deg, payload at x = {tr['payload_x'][-1]:.6f} m,"
          f" z = {tr['payload_z'][-1]:.6f} m, peak |psi| {math.degrees(np.max(np.abs(tr['psi']))):.3f} deg")
    assert sway < 0.01
    assert abs(tr["payload_x"][-1] - 9.0) < 0.01 and abs(tr["payload_z"][-1] - 8.0) < 0.01
    assert math.degrees(np.max(np.abs(tr["psi"]))) > 0.5  # it did swing on the way: the test is not idle


def test_lockstep_runs_are_bit_identical(tmp_path, bus, cat):
    # noisy sensors and a seed: the same seed and the same setpoints must give the same trace bit for bit
    crane_plan = os.path.join(os.environ.get("CRANE_BUILD", os.path.join(ROOT, "build")), "bin", "crane-plan")
    sp = plant_peer.setpoints_per_cycle(plant_peer.planned_profile(crane_plan), 0)[:300]
    traces = []
    from cranecan.catalogue import Catalogue
    for run in range(2):
        proc, trace = start_plant(tmp_path, f"det{run}", {"seed": 7})
        # a restarted plant starts its E2E alive counters again: a fresh receiver state per run
        drive(proc, bus, Catalogue(), sp)
        traces.append(stop_plant(proc, trace))
    a, b = traces
    assert a.keys() == b.keys() and len(a["t"]) == len(sp) + 1
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert np.max(np.abs(a["xi"])) > 0.0


def test_watchdog_brakes_when_setpoints_stop(tmp_path, bus, cat):
    import can
    proc, trace = start_plant(tmp_path, "wd", IDEAL)
    push = [(20000.0, 17.0, 0.0)] * 100
    drive(proc, bus, cat, push)  # 1 s of push: the trolley moves
    # setpoints stop, SYNC goes on: the drive's 50 ms setpoint watchdog must trip and brake. The SYNC
    # counter goes on from drive()'s (a master's does not restart): the feedback's alive counter
    # echoes it (freshness), and a restart at 1 is a jump the E2E check rejects as out of sequence
    statuses = []
    for k in range(len(push), len(push) + 100):
        bus.send(can.Message(arbitration_id=0x080, data=[k % 240 + 1], is_extended_id=False))
        got = {}
        deadline = time.monotonic() + 30.0   # heartbeats keep recv() busy: bound the wait itself
        while "TrolleyFeedback" not in got:
            m = bus.recv(timeout=5.0)
            assert m is not None and time.monotonic() < deadline, f"SYNC {k % 240 + 1}: no valid feedback"
            d = cat.decode(m.arbitration_id, bytes(m.data))
            if d.name is not None and d.ok:
                got[d.name] = d.values
        statuses.append(got.get("TrolleyStatus"))
    tr = stop_plant(proc, trace)
    errors = [s["ErrorCode"] for s in statuses if s is not None]
    assert ERR_RPDO_TIMEOUT in errors, errors
    v = np.abs(tr["xi_rate"])
    assert v[100] > 0.1                    # moving when the setpoints stopped
    assert v[-1] < 1e-6                    # braked to rest within the following second
    first_fault = int(np.argmax(tr["trolley_status"][100:] != tr["trolley_status"][100])) + 100
    assert first_fault - 100 <= 7          # 50 ms watchdog at 10 ms cycles, plus the one-cycle hold
