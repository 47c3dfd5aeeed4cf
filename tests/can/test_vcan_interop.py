"""Interop and bad-frame tests on a real vcan0: the C codec and port, python-can,
cantools and can-utils talking over the kernel's SocketCAN.

Run through tools/run_can_tests.sh (host vcan, or the QEMU VM when the host kernel
has no CAN). Wall-clock timing never decides a verdict here: under TCG emulation
everything is slow, so every wait is generous and ends on a count, not a clock.
"""
import json
import os
import random
import select
import signal
import subprocess
import sys
import time

import can
import cantools
import pytest

from conftest import DBC, TOOL
from cranecan.catalogue import Catalogue
from cranecan.e2e import Checker, Status

pytestmark = pytest.mark.vcan
db = cantools.database.load_file(DBC, strict=True)
WAIT = 60.0  # seconds; generous for TCG, tests end as soon as the frames are in

CAN_ERR_CRTL, CAN_ERR_PROT, CAN_ERR_BUSOFF, CAN_ERR_RESTARTED = 0x004, 0x008, 0x040, 0x100
CAN_ERR_CRTL_RX_PASSIVE = 0x10


@pytest.fixture(scope="module")
def bus(vcan_iface):
    b = can.Bus(interface="socketcan", channel=vcan_iface)
    yield b
    b.shutdown()


def start_recv(iface, *args):
    """Starts the C receiver and waits until its socket is bound."""
    p = subprocess.Popen([TOOL, "recv", iface, "--timeout-ms", str(int(WAIT * 1000)), *args],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    r, _, _ = select.select([p.stderr], [], [], WAIT)
    assert r and p.stderr.readline().strip() == "READY", "C receiver did not start"
    return p


def finish(p):
    out, err = p.communicate(timeout=WAIT + 10)
    assert p.returncode == 0, err
    lines = [json.loads(x) for x in out.splitlines()]
    summary = lines.pop()
    return lines, summary["summary"], summary["port"]


def within_half_step(msg_name, values, decoded):
    m = db.get_message_by_name(msg_name)
    for k, v in values.items():
        step = m.get_signal_by_name(k).scale
        got = decoded[k]
        got = float(got.value) if hasattr(got, "value") else float(got)  # NamedSignalValue
        assert abs(got - v) <= step / 2 + 1e-9 * max(1.0, abs(v)), (msg_name, k, v, got)


SENDS = {
    "TrolleySetpoint": lambda r: {"Force": round(r.uniform(-2e5, 2e5), 3)},
    "SlewSetpoint": lambda r: {"Torque": round(r.uniform(-2e7, 2e7), 2)},
    "LuffSetpoint": lambda r: {"Torque": round(r.uniform(-2e7, 2e7), 2)},
    "HoistSetpoint": lambda r: {"Mode": 1, "Length": round(r.uniform(0, 60), 7), "Speed": round(r.uniform(-5, 5), 7)},
    "Command": lambda r: {"Mode": 2, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1, "Phase": 7, "Tick": 4242},
}


@pytest.mark.parametrize("name", sorted(SENDS))
def test_c_sends_python_can_receives_cantools_decodes(vcan_iface, name):
    r = random.Random(name)
    values = SENDS[name](r)
    m = db.get_message_by_name(name)
    did = Catalogue().data_id(name)
    rx = can.Bus(interface="socketcan", channel=vcan_iface,
                 can_filters=[{"can_id": m.frame_id, "can_mask": 0x7FF, "extended": False}])
    try:
        args = [f"{k}={v!r}" for k, v in values.items()]
        subprocess.run([TOOL, "send", vcan_iface, name, *args, "--count", "3", "--period-ms", "1"],
                       check=True, timeout=WAIT)
        chk = Checker(max_delta=1)
        for counter in range(3):
            f = rx.recv(timeout=WAIT)
            assert f is not None, "no frame from the C sender"
            assert (f.arbitration_id, f.dlc, f.is_extended_id) == (m.frame_id, 8, False)
            decoded = db.decode_message(f.arbitration_id, f.data)
            within_half_step(name, values, decoded)
            assert decoded["E2eCounter"] == counter
            assert chk.check(did, bytes(f.data)) == Status.OK
    finally:
        rx.shutdown()


FEEDBACK = {
    "TrolleyFeedback": lambda r: {"Position": r.uniform(-100, 100), "Velocity": r.uniform(-8, 8)},
    "SlewFeedback": lambda r: {"Angle": r.uniform(-7, 7), "Rate": r.uniform(-2, 2)},
    "LuffFeedback": lambda r: {"Angle": r.uniform(-0.5, 2), "Rate": r.uniform(-2, 2)},
    "HoistFeedback": lambda r: {"Length": r.uniform(0, 60), "Speed": r.uniform(-8, 8)},
    "RopeAngle": lambda r: {"Valid": 1, "AngleX": r.uniform(-0.5, 0.5), "AngleY": r.uniform(-0.5, 0.5)},
    "TrolleyStatus": lambda r: {"StatusWord": 0x1237, "ModeDisplay": 10, "ErrorCode": 0},
    "HoistStatus": lambda r: {"StatusWord": 0x0008, "ModeDisplay": 10, "ErrorCode": 0x7500},
    "HeartbeatHoist": lambda r: {"NmtState": 5},
    "EmcyLuff": lambda r: {"ErrorCode": 0x8130, "ErrorRegister": 0x11, "CraneFault": 42, "Detail": 0xABCDEF},
}


def test_python_can_sends_c_decodes(vcan_iface, bus):
    r = random.Random(7)
    cat = Catalogue()
    sent = []
    for _ in range(3):
        for name, gen in FEEDBACK.items():
            values = gen(r)
            sent.append((name, values, cat.encode(name, values)))
    p = start_recv(vcan_iface, "--count", str(len(sent)))
    for _, _, (i, d) in sent:
        bus.send(can.Message(arbitration_id=i, data=d, is_extended_id=False))
    lines, summary, port = finish(p)
    assert len(lines) == len(sent)
    last_t = 0
    for (name, values, (i, d)), c in zip(sent, lines):
        assert (c["id"], c["msg"], c["rc"]) == (i, name, "CRANE_CAN_OK")
        if Catalogue().data_id(name) is not None:
            assert c["e2e"] == "OK"
        within_half_step(name, values, c["values"])
        assert c["t_ns"] >= last_t                        # kernel timestamps, in order
        assert c["t_ns"] > 1_000_000_000 * 1_000_000_000  # a real CLOCK_REALTIME stamp (after 2001)
        last_t = c["t_ns"]
    assert summary["accepted"] == len(sent) and summary["lost"] == 0
    assert port["state"] == "ERROR_ACTIVE" and port["error_frames"] == 0


def test_candump_log_decodes_with_cantools(vcan_iface, tmp_path):
    log = tmp_path / "crane.log"
    with open(log, "w") as f:
        dump = subprocess.Popen(["candump", "-L", vcan_iface], stdout=f)
        try:
            time.sleep(1.0)  # candump binds its socket
            subprocess.run([TOOL, "send", vcan_iface, "TrolleySetpoint", "Force=1234.5", "--count", "2"],
                           check=True, timeout=WAIT)
            subprocess.run([TOOL, "send", vcan_iface, "HoistSetpoint", "Mode=2", "Length=12.5", "Speed=-0.25"],
                           check=True, timeout=WAIT)
            deadline = time.monotonic() + WAIT
            while log.read_text().count("\n") < 3 and time.monotonic() < deadline:
                time.sleep(0.1)
        finally:
            dump.send_signal(signal.SIGINT)
            dump.wait(timeout=WAIT)
    text = log.read_text()
    assert text.count(f" {vcan_iface} 202#") == 2 and text.count(f" {vcan_iface} 205#") == 1
    # The documented command (docs/CAN.md): python -m cantools decode can/crane.dbc < crane.log
    out = subprocess.run([sys.executable, "-m", "cantools", "decode", "--single-line",
                          DBC], stdin=open(log), capture_output=True, text=True, check=True, timeout=WAIT).stdout
    assert out.count("TrolleySetpoint(E2eCrc:") == 2
    assert "Force: 1234.5 N" in out
    assert "E2eCounter: 1, Force: 1234.5 N" in out
    assert "HoistSetpoint(" in out and "Mode: Speed" in out and "Speed: -0.25 m/s" in out


def test_bad_frames_are_rejected_with_a_reason_and_counted(vcan_iface, bus):
    cat = Catalogue()
    good = [cat.encode("TrolleyFeedback", {"Position": 2.0 + k, "Velocity": 0.5}) for k in range(8)]
    fid = good[0][0]
    bad_crc = bytes([good[1][1][0] ^ 0x5A]) + good[1][1][1:]
    # Raw position beyond the DBC's +-100 m, with a correct CRC and counter: only the
    # range check can catch it.
    from cranecan.e2e import Sender
    s = Sender()
    s.counter = 2
    raw = 100_000_001  # 100.000001 m in 1 um steps, fits the 28-bit field
    payload = bytearray(8)
    v = raw << 12
    for k in range(1, 8):
        payload[k] = (v >> (8 * k)) & 0xFF
    payload[1] = (raw & 0x0F) << 4
    out_of_range = s.protect(Catalogue().data_id("TrolleyFeedback"), bytes(payload))
    plan = [
        (good[0][1], False, False, fid, "CRANE_CAN_OK"),
        (good[1][1][:7], False, False, fid, "CRANE_CAN_ERR_DLC"),
        (bad_crc, False, False, fid, "CRANE_CAN_ERR_E2E_CRC"),
        (good[0][1], False, False, fid, "CRANE_CAN_ERR_E2E_REPEATED"),
        (good[1][1], False, False, 0x183, "CRANE_CAN_ERR_E2E_CRC"),       # masquerade
        (good[1][1], False, False, 0x123, "CRANE_CAN_ERR_UNKNOWN_ID"),
        (good[1][1], True, False, fid, "CRANE_CAN_ERR_FORMAT"),          # extended ID
        (b"", False, True, fid, "CRANE_CAN_ERR_FORMAT"),                 # remote frame
        (good[1][1], False, False, fid, "CRANE_CAN_OK"),
        (out_of_range, False, False, fid, "CRANE_CAN_ERR_RANGE"),
        (good[7][1], False, False, fid, "CRANE_CAN_ERR_E2E_SEQUENCE"),   # stale: 4 counts ahead
        (good[0][1], False, False, fid, "CRANE_CAN_ERR_E2E_SEQUENCE"),   # old frame replayed
        (good[1][1], False, False, fid, "CRANE_CAN_OK"),
    ]
    p = start_recv(vcan_iface, "--count", str(len(plan)))
    for data, ext, rtr, arb, _ in plan:
        bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=ext, is_remote_frame=rtr,
                             dlc=8 if rtr else len(data)))
    lines, summary, port = finish(p)
    assert [c["rc"] for c in lines] == [x[4] for x in plan]
    assert [("values" in c) for c in lines] == [x[4] == "CRANE_CAN_OK" for x in plan]
    assert lines[9]["bad_signal"] == "TrolleyFeedback.Position"
    assert summary == {"received": 13, "accepted": 3, "unknown_id": 1, "wrong_format": 2, "wrong_dlc": 1,
                       "wrong_crc": 2, "repeated": 1, "wrong_sequence": 2, "out_of_range": 1, "lost": 0}


def test_error_frame_flood_is_counted_and_surfaced_as_states(vcan_iface, bus):
    cat = Catalogue()
    n_data, burst = 10, 40
    p = start_recv(vcan_iface, "--count", str(n_data + 1))

    def err(cls, d1=0):
        bus.send(can.Message(arbitration_id=cls, is_error_frame=True, is_extended_id=False,
                             data=[0, d1, 0, 0, 0, 0, 0, 0]))

    for k in range(n_data):
        for _ in range(burst):
            err(CAN_ERR_CRTL | CAN_ERR_PROT, CAN_ERR_CRTL_RX_PASSIVE)
        i, d = cat.encode("TrolleyFeedback", {"Position": float(k), "Velocity": 0.0})
        bus.send(can.Message(arbitration_id=i, data=d, is_extended_id=False))
        time.sleep(0.05)
    err(CAN_ERR_BUSOFF)
    err(CAN_ERR_RESTARTED)
    i, d = cat.encode("TrolleyFeedback", {"Position": 99.0, "Velocity": 0.0})
    bus.send(can.Message(arbitration_id=i, data=d, is_extended_id=False))
    lines, summary, port = finish(p)
    # Only data frames came out, all of them valid; no error frame reached the codec.
    assert [c["rc"] for c in lines] == ["CRANE_CAN_OK"] * (n_data + 1)
    assert [c["values"]["Position"] for c in lines] == [float(k) for k in range(n_data)] + [99.0]
    assert summary["accepted"] == n_data + 1 and summary["unknown_id"] == 0
    # Every error frame is accounted for: consumed, or dropped by the bounded kernel queue.
    assert port["error_frames"] + port["rx_dropped"] == n_data * burst + 2
    assert port["error_frames"] > 0
    assert (port["error_passive"], port["bus_off"], port["restarts"]) == (1, 1, 1)
    assert port["state"] == "ERROR_ACTIVE"


def test_kernel_receive_filters(vcan_iface, bus):
    cat = Catalogue()
    p = start_recv(vcan_iface, "--filter", "0x182", "--count", "1")
    bus.send(can.Message(arbitration_id=0x182, data=b"\x01", is_extended_id=True))  # 29-bit 0x182: filtered
    for name in ("SlewFeedback", "HoistFeedback", "TrolleyFeedback"):
        i, d = cat.encode(name, {"Angle": 0.1, "Rate": 0.0} if name == "SlewFeedback" else
                          ({"Length": 1.0, "Speed": 0.0} if name == "HoistFeedback" else
                           {"Position": 1.0, "Velocity": 0.0}))
        bus.send(can.Message(arbitration_id=i, data=d, is_extended_id=False))
    lines, summary, port = finish(p)
    assert [c["id"] for c in lines] == [0x182]
    assert port["rx_frames"] == 1


def test_harness_gives_a_real_vcan(vcan_iface):
    with open(f"/sys/class/net/{vcan_iface}/type") as f:
        assert f.read().strip() == "280"  # ARPHRD_CAN
    assert os.environ.get("VCAN_MODE") in ("host", "vm")
    if os.environ.get("VCAN_MODE") == "vm":
        assert os.environ.get("VCAN_VM") == "1"
