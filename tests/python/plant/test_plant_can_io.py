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


# ---- the raw CAN_RAW path of FrameIO, against python-can's own socketcan packing --------------
def _unix_pair():
    import socket
    from can.interfaces.socketcan import constants
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)   # datagrams like CAN_RAW
    b.setsockopt(socket.SOL_SOCKET, constants.SO_TIMESTAMPNS, 1)  # python-can's capture_message needs it
    return a, b


def test_raw_frames_match_python_can_socketcan_byte_for_byte():
    import random
    from can.interfaces.socketcan import socketcan as sc
    from sim_plant.can_io import pack_frame, unpack_frame
    r = random.Random(4)
    a, b = _unix_pair()
    for _ in range(300):
        arb, data = r.randrange(0x800), bytes(r.randrange(256) for _ in range(r.randint(0, 8)))
        want = sc.build_can_frame(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
        assert pack_frame(arb, data) == want
        # what python-can makes of frames as the kernel delivers them, extended / error flags included
        can_id = r.choice([arb, r.randrange(1 << 29) | 0x80000000, arb | 0x20000000])
        raw = struct_frame(can_id, data)
        a.send(raw)
        m = sc.capture_message(b)
        assert unpack_frame(raw) == (m.arbitration_id, bytes(m.data))
    a.close(); b.close()


def struct_frame(can_id, data):
    import struct
    return struct.pack("=IBB1xB8s", can_id, len(data), 0, len(data), data)


def test_frame_io_raw_path_sends_receives_and_times_out():
    import time
    from sim_plant.can_io import FrameIO, pack_frame
    a, b = _unix_pair()
    io = FrameIO(bus=None, sock=b)
    t0 = time.monotonic()
    assert io.recv(0.05) is None and time.monotonic() - t0 >= 0.04      # nothing queued: waits, then None
    for k in range(5):                                                    # a burst, read without waiting
        a.send(pack_frame(0x180 + k, bytes([k] * k)))
    assert [io.recv(1.0) for _ in range(5)] == [(0x180 + k, bytes([k] * k)) for k in range(5)]
    io.send(0x202, b"\x01\x02\x03")
    assert a.recv(72) == pack_frame(0x202, b"\x01\x02\x03")
    a.close(); b.close()


def test_adapter_over_the_raw_path_matches_the_python_can_path(bridge):
    """The same scripted lock-step once through python-can's virtual bus and once through the raw
    datagram path: same frames out, same plant state."""
    import socket
    from sim_plant.can_io import FrameIO, pack_frame
    ctl = load_catalogue()
    script = []
    for k in range(20):
        script += [ctl.encode("Command", {"Mode": 2, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1,
                                          "Phase": 1, "Tick": k}),
                   ctl.encode("TrolleySetpoint", {"Force": 5.0e3 * (k % 7)}),
                   ctl.encode("HoistSetpoint", {"Mode": 1, "Length": 17.0 - 0.01 * k, "Speed": -0.5}),
                   (0x080, bytes([k + 1]))]
    # python-can virtual bus
    ctrl, plant_bus = _buses("raw1")
    p1 = Plant(bridge)
    ad1 = CanAdapter(p1, plant_bus)
    assert ad1.io.sock is None
    for arb, data in script:
        ctrl.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
    ad1.run_lockstep(threading.Event(), max_cycles=20)
    out1 = []
    while (m := ctrl.recv(timeout=0.05)) is not None:
        out1.append((m.arbitration_id, bytes(m.data)))
    ctrl.shutdown(); plant_bus.shutdown()
    # raw datagram path
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    p2 = Plant(bridge)
    ad2 = CanAdapter(p2, bus=None)
    ad2.io = FrameIO(None, sock=b)
    for arb, data in script:
        a.send(pack_frame(arb, data))
    ad2.run_lockstep(threading.Event(), max_cycles=20)
    a.setblocking(False)
    out2 = []
    try:
        while True:
            cf = a.recv(72)
            out2.append((int.from_bytes(cf[:4], "little"), cf[8:8 + cf[4]]))
    except BlockingIOError:
        pass
    a.close(); b.close()
    assert len(out1) > 20 * 4 and out1 == out2
    assert (p1.y == p2.y).all() and p1.cycle == p2.cycle == 20


def test_socketcan_bus_uses_its_raw_socket_on_real_vcan(bridge):
    """On a real vcan0 (the project's VM: tools/vcan-vm/run-in-vm.sh) the adapter takes python-can's
    CAN_RAW socket, and a python-can peer sees well-formed, decodable frames."""
    import os
    if not os.path.isdir("/sys/class/net/vcan0"):
        if os.environ.get("CRANE_REQUIRE_VCAN") == "1":
            pytest.fail("vcan0 missing")
        pytest.skip("vcan0 missing (run inside tools/vcan-vm/run-in-vm.sh)")
    ctrl = can.Bus(interface="socketcan", channel="vcan0")
    plant_bus = can.Bus(interface="socketcan", channel="vcan0")
    ctl = load_catalogue()
    ad = CanAdapter(Plant(bridge), plant_bus)
    assert ad.io.sock is plant_bus.socket
    for k in range(10):
        for name, v in (("Command", {"Mode": 2, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1, "Phase": 1,
                                     "Tick": k}), ("TrolleySetpoint", {"Force": 1.0e4}),
                        ("HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": 0.0})):
            _send(ctrl, ctl, name, v)
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    assert ad.run_lockstep(threading.Event(), max_cycles=10) == 10
    frames = _drain(ctrl, ctl)
    assert all(d.ok for d in frames) and sum(d.name == "TrolleyFeedback" for d in frames) == 10
    ctrl.shutdown(); plant_bus.shutdown()
