"""The fault matrix's bus monitor (busmon.py) on synthetic captures: a clean stream passes, and each
kind of bad frame the monitor exists for is reported. Needs no bus."""
from __future__ import annotations

import os

import pytest

from conftest import ROOT

import busmon  # noqa: E402  (this directory: pytest's import path)
from cranecan.catalogue import Catalogue  # noqa: E402

pytestmark = pytest.mark.host
LIMITS = dict(max_force=60000.0, max_hoist_speed=2.0, force_rate=2e6, hoist_accel=20.0, period=0.01)


def stream(n, force=lambda k: 100.0 * k, speed=lambda k: 0.01 * k, skip=(), mode=2):
    """candump -L lines of n runtime cycles; cycles in `skip` are encoded (counters advance) but not
    put on the wire, as while bus-off."""
    cat = Catalogue()
    lines = []
    for k in range(n):
        frames = [cat.encode("Command", {"Mode": mode, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1,
                                         "Phase": 1, "Tick": k}),
                  cat.encode("TrolleySetpoint", {"Force": force(k)}),
                  cat.encode("HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": speed(k)}),
                  (0x080, bytes([k % 240 + 1]))]
        if k not in skip:
            lines += [f"({k * 0.01:.6f}) vcan1 {i:03X}#{d.hex().upper()}" for i, d in frames]
    return lines


def check(tmp_path, lines):
    p = tmp_path / "cap.log"
    p.write_text("\n".join(lines) + "\n")
    return busmon.check(busmon.parse_candump(str(p)), **LIMITS)


def test_clean_stream_and_a_silent_gap_pass(tmp_path):
    assert check(tmp_path, stream(30))["violations"] == []
    r = check(tmp_path, stream(30, skip=range(10, 15)))      # bus-off: counters jump by the gap
    assert r["violations"] == [] and len(r["cycles"]) == 25


@pytest.mark.parametrize("what", ["crc", "counter", "force_limit", "force_rate", "hoist_rate", "no_setpoint",
                                  "sync_counter"])
def test_each_violation_is_reported(tmp_path, what):
    lines = stream(30, force=(lambda k: 61000.0 if k == 20 else 100.0 * k) if what == "force_limit" else
                   (lambda k: 100.0 * k + (30000.0 if k == 20 else 0.0)) if what == "force_rate" else
                   (lambda k: 100.0 * k),
                   speed=(lambda k: 0.5 if k == 20 else 0.0) if what == "hoist_rate" else (lambda k: 0.0))
    i = 4 * 20 + 1                        # cycle 20's TrolleySetpoint
    ts, rest = lines[i].split(" vcan1 ")
    ident, data = rest.split("#")
    b = bytearray.fromhex(data)
    if what == "crc":
        b[3] ^= 0x01
    elif what == "counter":
        b[1] = (b[1] & 0xF0) | (((b[1] & 0x0F) + 1) % 15)
        from cranecan.e2e import e2e_crc
        b[0] = e2e_crc(Catalogue().data_id("TrolleySetpoint"), bytes(b))
    if what == "no_setpoint":
        del lines[i]
    elif what == "sync_counter":
        lines[4 * 20 + 3] = lines[4 * 20 + 3].rsplit("#", 1)[0] + "#01"
    else:
        lines[i] = f"{ts} vcan1 {ident}#{b.hex().upper()}"
    r = check(tmp_path, lines)
    expect = {"crc": "wrong_crc", "counter": "alive counter", "force_limit": "beyond the drive limit",
              "force_rate": "force step", "hoist_rate": "hoist speed step", "no_setpoint": "not sent",
              "sync_counter": "SYNC counter"}[what]
    assert any(expect in v for v in r["violations"]), r["violations"]
