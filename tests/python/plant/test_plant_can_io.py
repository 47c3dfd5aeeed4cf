"""The CAN adapter on python-can's virtual bus (no kernel CAN needed)."""
from __future__ import annotations

import threading

import can
import pytest

from sim_plant import Plant
from sim_plant.can_io import CanAdapter, load_catalogue, ERR_RPDO_TIMEOUT
from sim_plant.disturbances import CanFaults


def _buses(name):
    return (can.Bus(interface="virtual", channel=name, receive_own_messages=False),
            can.Bus(interface="virtual", channel=name, receive_own_messages=False))


def _send(bus, cat, name, values):
    arb, data = cat.encode(name, values)
    bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))


def _drain(bus, cat):
    out = []
    while (m := bus.recv(timeout=0.05)) is not None:
        out.append(cat.decode(m.arbitration_id, bytes(m.data)))
    return out


def test_lockstep_one_cycle_per_sync_and_feedback_decodes(bridge):
    ctrl, plant_bus = _buses("ls1")
    ctl = load_catalogue()
    plant = Plant(bridge)
    ad = CanAdapter(plant, plant_bus)
    N = 30
    for k in range(N):
        _send(ctrl, ctl, "Command", {"Mode": 2, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1,
                                     "Phase": 1, "Tick": k})
        _send(ctrl, ctl, "TrolleySetpoint", {"Force": 2.0e4})
        _send(ctrl, ctl, "HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": 0.0})
        ctrl.send(can.Message(arbitration_id=0x080, data=[k % 240 + 1], is_extended_id=False))
    n = ad.run_lockstep(threading.Event(), max_cycles=N)
    assert n == N and plant.cycle == N
    assert plant.t == pytest.approx(N * bridge.cycle, abs=1e-12)
    frames = _drain(ctrl, ctl)
    assert all(d.ok for d in frames), [d.reason for d in frames if not d.ok]
    fbs = [d for d in frames if d.name == "TrolleyFeedback"]
    assert len(fbs) == N
    assert fbs[-1].values["Position"] == pytest.approx(plant.y[0], abs=1e-6)   # DBC step 1e-6 m
    assert fbs[-1].values["Velocity"] > 0
    st = [d for d in frames if d.name == "TrolleyStatus"][-1].values
    assert st["StatusWord"] & 0x0004 and not st["StatusWord"] & 0x0008   # operation enabled
    assert {d.name for d in frames} >= {"HeartbeatTrolley", "HeartbeatHoist", "HeartbeatRopeSens",
                                        "HoistFeedback", "RopeAngle", "HoistStatus"}
    ctrl.shutdown(); plant_bus.shutdown()


def test_corrupted_setpoints_trip_watchdog(bridge):
    ctrl, plant_bus = _buses("ls2")
    ctl = load_catalogue()
    plant = Plant(bridge)
    ad = CanAdapter(plant, plant_bus)
    for k in range(12):
        arb, data = ctl.encode("TrolleySetpoint", {"Force": 1.0e4})
        if k >= 2:
            data = bytes([data[0] ^ 0x01]) + data[1:]          # CRC broken
        ctrl.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
        _send(ctrl, ctl, "HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": 0.0})
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    ad.run_lockstep(threading.Event(), max_cycles=12)
    assert ad.rx_rejected.get("wrong_crc") == 10
    frames = _drain(ctrl, ctl)
    st = [d for d in frames if d.name == "TrolleyStatus"]
    # watchdog 50 ms = 5 cycles of invalid frames: cycles 3..6 warn, cycle 7 (index 6) trips
    assert not st[5].values["StatusWord"] & 0x0008
    assert st[6].values["StatusWord"] & 0x0008 and st[6].values["ErrorCode"] == ERR_RPDO_TIMEOUT
    ctrl.shutdown(); plant_bus.shutdown()


def test_frame_faults_drop_delay_stop(bridge):
    ctrl, plant_bus = _buses("ls3")
    ctl = load_catalogue()
    plant = Plant(bridge)
    ad = CanAdapter(plant, plant_bus, CanFaults(delay_cycles=2, stop_responding_at=0.05),
                    heartbeat_period=1e9)
    for k in range(8):
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    ad.run_lockstep(threading.Event(), max_cycles=8)
    fbs = [d for d in _drain(ctrl, ctl) if d.name == "TrolleyFeedback"]
    # cycles 1..4 (t < 0.05 s) answer, each answer sent 2 cycles late (cycle 1's at cycle 3, 2's at
    # 4); from t = 0.05 s (cycle 5) nothing at all is sent: only 2 answers reach the bus.
    assert len(fbs) == 2
    ad2 = CanAdapter(Plant(bridge), plant_bus, CanFaults(drop_probability=1.0), heartbeat_period=1e9)
    for k in range(3):
        ad2.cycle()
    assert ad2.sent == 3      # all feedback dropped; only the first heartbeats (trolley, hoist, rope)
    ctrl.shutdown(); plant_bus.shutdown()
