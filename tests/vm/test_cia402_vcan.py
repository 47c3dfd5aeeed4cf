"""The cia402 bus profile on vcan0 (issue 16): python canopen's CiA 402 class (BaseNode402) as an
independent master enables one simulated drive (sim_plant --profile cia402, the trolley, node 2)
through the state machine and drives it in cyclic synchronous torque.

The master knows the drive only from its EDS (can/eds/cia402/node2_trolley.eds) and what it reads by
SDO: its PDO maps (BaseNode402.setup_402_state_machine reads them from the drive), the supported modes
0x6502 and the rated torque 0x6076. SYNC is python canopen's own producer; the plant runs one cycle per
SYNC. What is checked is the drive's behaviour a CiA 402 master relies on: the states on the way to
operation enabled, the mode display, the torque actual following the target torque in per-mille of the
rated torque, the position and velocity actual of a trolley accelerating under that torque, and quick
stop (torque off, brake).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
EDS = os.path.join(ROOT, "can", "eds", "cia402", "node2_trolley.eds")
TROLLEY = 2
PERIOD = 0.05


@pytest.fixture
def plant(tmp_path):
    log = open(tmp_path / "plant.log", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "sim_plant", "--machine", "bridge", "--channel", "vcan0",
                             "--mode", "lockstep", "--profile", "cia402"],
                            cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 600.0
    while "sim_plant: ready" not in (tmp_path / "plant.log").read_text():
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"sim_plant did not start: {(tmp_path / 'plant.log').read_text()}")
        time.sleep(0.1)
    yield proc
    if proc.poll() is None:
        proc.kill()
        proc.wait(timeout=30)
    log.close()


def test_base_node_402_enables_the_trolley_and_drives_it_in_cst(plant):
    import canopen
    from canopen.profiles.p402 import BaseNode402

    net = canopen.Network()
    net.connect(interface="socketcan", channel="vcan0")
    try:
        node = BaseNode402(TROLLEY, EDS)
        # the guest is an emulated CPU shared with the plant's Python: python canopen's 0.2..0.8 s
        # defaults are for a drive on its own silicon, the plant answers within a few SYNCs
        for name in ("TIMEOUT_SWITCH_STATE_SINGLE", "TIMEOUT_SWITCH_STATE_FINAL", "TIMEOUT_SWITCH_OP_MODE",
                     "TIMEOUT_CHECK_TPDO"):
            setattr(node, name, 5.0)
        node.sdo.RESPONSE_TIMEOUT = 5.0
        net.add_node(node)
        node.nmt.wait_for_heartbeat(timeout=60)       # lock-step without SYNC: the idle heartbeat
        node.setup_402_state_machine()                # the PDO maps, read from the drive by SDO
        assert 0x6040 in node.rpdo_pointers and 0x6060 in node.rpdo_pointers and 0x6071 in node.rpdo_pointers
        assert 0x6041 in node.tpdo_values and 0x6061 in node.tpdo_values and 0x6064 in node.tpdo_values
        rated_mnm = node.sdo[0x6076].raw
        assert rated_mnm > 0
        rpdo = node.rpdo_pointers[0x6040].pdo_parent
        node.rpdo_pointers[0x6071].raw = 0
        node.rpdo_pointers[0x6040].raw = 0x06
        node.rpdo_pointers[0x6060].raw = 10
        # the plant's cycle clock (lock-step: one 10 ms plant cycle per SYNC): slower than real time,
        # so that the emulated guest keeps up and SDO answers do not queue behind SYNCs; the RPDO as
        # often (the drive's watchdog counts plant cycles without one)
        net.sync.start(PERIOD)
        rpdo.start(PERIOD)
        node.op_mode = "CYCLIC SYNCHRONOUS TORQUE"
        assert node.op_mode == "CYCLIC SYNCHRONOUS TORQUE"
        seen = []
        for target in ("READY TO SWITCH ON", "SWITCHED ON", "OPERATION ENABLED"):
            node.state = target
            seen.append(node.state)
        assert seen == ["READY TO SWITCH ON", "SWITCHED ON", "OPERATION ENABLED"]

        p0 = node.tpdo_values[0x6064]
        node.rpdo_pointers[0x6071].raw = 300          # 30 % of the rated torque
        t_end = time.monotonic() + 60.0
        while time.monotonic() < t_end and node.tpdo_values[0x6077] != 300:
            node.check_statusword()
        assert node.tpdo_values[0x6077] == 300        # torque actual follows (the drive's first-order lag)
        while time.monotonic() < t_end and node.tpdo_values[0x6064] - p0 < 1000:   # 1 mm
            node.check_statusword()
        assert node.tpdo_values[0x6064] - p0 >= 1000  # the trolley accelerates (position units: um)
        assert node.tpdo_values[0x606C] > 0
        assert node.state == "OPERATION ENABLED"

        node.state = "QUICK STOP ACTIVE"
        assert node.state == "QUICK STOP ACTIVE"
        t_end = time.monotonic() + 60.0
        while time.monotonic() < t_end and node.tpdo_values[0x6077] != 0:
            node.check_statusword()
        assert node.tpdo_values[0x6077] == 0          # quick stop: torque off, brake applied
        node.state = "SWITCH ON DISABLED"
        assert node.state == "SWITCH ON DISABLED"
        rpdo.stop()
        net.sync.stop()
    finally:
        net.disconnect()


@pytest.mark.xfail(strict=True, reason="measured (2026-12-24, one feedforward cycle over vcan): dx 1.41 mm at a "
                   "phase end against the 1 mm target (dz 0.0007 mm, dpsi 0.0021 deg within theirs): the cia402 "
                   "target torque's 1 per-mille step is 30 N of trolley force (native 0.1 N); docs/BENCHMARKS.md")
def test_closed_loop_cia402_equals_native(tmp_path, build):
    """The runtime and the plant over vcan0 in lock-step, one automatic cycle of the bench's
    feedforward run, once per profile: at every phase end of the schedule the plant's payload
    differs by at most 1 mm and its rope angle by 0.005 deg between cia402 and native."""
    import importlib.util
    from pathlib import Path

    from cranebench import closed_loop
    spec = importlib.util.spec_from_file_location("compare_profiles", os.path.join(ROOT, "bench", "compare_profiles.py"))
    cmp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cmp)
    closed_loop._net_setup()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    dirs = {}
    for profile in ("native", "cia402"):
        out = tmp_path / profile
        out.mkdir()
        run = closed_loop.make_run("ff", "bridge", out, cycles=1, period=0.02,
                                   ini={"can": {"profile": profile}})
        (out / "spec.json").write_text(__import__("json").dumps({"runs": [run]}))
        prog = closed_loop.Progress(run, time.monotonic())
        assert closed_loop.run_one(run, Path(build), prog, env) == 0, (out / "ff_runtime.log").read_text()[-2000:]
        dirs[profile] = out
    r = cmp.compare(dirs["native"], dirs["cia402"], "ff")
    print(f"cia402 vs native over vcan: {r}")
    assert not r["why"] and r["ends"] >= 2
    assert r["dx"] <= cmp.POS_TOL and r["dz"] <= cmp.POS_TOL and r["dpsi_deg"] <= cmp.ANGLE_TOL_DEG, r
