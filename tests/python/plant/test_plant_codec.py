"""The plant's fast CAN codec (cranecan.layout.Codec) against the cantools reference
(cranecan.catalogue.Catalogue), byte for byte, for every message of can/crane.dbc."""
from __future__ import annotations

import json
import math
import random
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]

from cranecan import e2e, layout  # noqa: E402
from cranecan.catalogue import Catalogue  # noqa: E402
from cranecan.layout import Codec  # noqa: E402

REF = Catalogue()
NAMES = [m.name for m in REF.db.messages]


def random_values(r: random.Random, name: str) -> dict:
    """Random in-range physical values; whole steps for integer signals, edges now and then."""
    out = {}
    for s in REF.message(name).signals:
        if s.name in layout.E2E_SIGNALS:
            continue
        lo, hi = s.minimum, s.maximum
        pick = r.random()
        if pick < 0.1:
            v = lo
        elif pick < 0.2:
            v = hi
        elif s.scale == 1 and float(lo).is_integer() and float(hi).is_integer():
            v = r.randint(int(lo), int(hi))
        else:
            v = r.uniform(lo, hi)
        out[s.name] = v
    return out


def test_every_message_is_covered():
    assert set(NAMES) == set(Codec()._by_name) and len(NAMES) >= 20


@pytest.mark.parametrize("name", NAMES)
def test_encode_matches_cantools_byte_for_byte(name):
    r = random.Random("enc" + name)
    ref, fast = Catalogue(), Codec()
    for _ in range(200):     # > 16 frames per message: the alive counter wraps
        values = random_values(r, name)
        assert fast.encode(name, values) == ref.encode(name, values), values


@pytest.mark.parametrize("name", NAMES)
def test_decode_matches_cantools(name):
    """Valid frames, frames with random payloads (mostly CRC errors, some out of range once the
    CRC is repaired), repeats, skipped counters and wrong lengths: same values, status, reason."""
    r = random.Random("dec" + name)
    enc = Catalogue()
    ref, fast = Catalogue(), Codec()
    m = REF.message(name)
    did = REF.data_id(name)
    frames = []
    for k in range(300):
        arb, data = enc.encode(name, random_values(r, name))
        kind = r.random()
        if kind < 0.15:
            data = bytes(r.randrange(256) for _ in range(m.length))
            if did is not None and r.random() < 0.5:        # valid CRC over random content
                b = bytearray(data)
                b[0] = e2e.e2e_crc(did, bytes(b))
                data = bytes(b)
        elif kind < 0.2:
            data = data[:-1] if len(data) > 1 else data + b"\0"
        elif kind < 0.25 and frames:
            arb, data = frames[-1]                           # repeated
        frames.append((arb, data))
    frames.append((0x7FF, bytes(8)))                         # unknown id
    seen = set()
    for arb, data in frames:
        a, b = ref.decode(arb, data), fast.decode(arb, bytearray(data))   # python-can hands bytearrays
        assert (a.name, a.reason, a.status, a.values) == (b.name, b.reason, b.status, b.values), data.hex()
        assert all(type(a.values[k]) is type(b.values[k]) for k in a.values)
        seen.add(a.reason)
    assert "ok" in seen and "wrong_dlc" in seen and "unknown_id" in seen
    if did is not None:
        assert {"wrong_crc", "repeated"} <= seen


def test_encode_rejects_like_cantools_path():
    for values in ({"Mode": 2, "Length": 1.0, "Speed": 5.1}, {"Mode": 2, "Length": float("nan"), "Speed": 0.0},
                   {"Mode": 2, "Length": 1.0}):
        with pytest.raises(ValueError) as a:
            Catalogue().encode("HoistSetpoint", values)
        with pytest.raises(ValueError) as b:
            Codec().encode("HoistSetpoint", values)
        assert str(a.value) == str(b.value)
    c = Codec()
    with pytest.raises(ValueError):
        c.encode("TrolleySetpoint", {"Force": 3e5})
    assert c.encode("TrolleySetpoint", {"Force": 1.0})[1][1] & 0x0F == 0   # no counter consumed
    assert c.no_new_data("TrolleyFeedback") == e2e.Status.NO_NEW_DATA
    with pytest.raises(ValueError, match="Sync is not E2E protected"):
        c.no_new_data("Sync")


def test_table_crc_equals_the_bitwise_definition():
    r = random.Random(5)
    for _ in range(2000):
        did = r.randrange(0x10000)
        frame = bytes(r.randrange(256) for _ in range(r.randint(2, 8)))
        want = e2e.crc8_sae_j1850(bytes([did & 0xFF, did >> 8]) + frame[1:],
                                  init=e2e.E2E_CRC_START, xorout=e2e.E2E_CRC_XOROUT)
        assert e2e.e2e_crc(did, frame) == want


def test_generated_layout_is_current_and_a_stale_one_is_ignored(tmp_path, monkeypatch):
    """The build's layout files (nothing committed) equal a fresh parse; one of another DBC is skipped."""
    fresh = layout.layout_from_dbc(layout.DBC_PATH)
    for path in layout.generated_candidates():
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        if doc["dbc_sha256"] == fresh["dbc_sha256"]:
            assert doc == fresh, path
    stale = dict(fresh, dbc_sha256="0" * 64, messages=[])
    (tmp_path / "stale.json").write_text(json.dumps(stale), encoding="utf-8")
    monkeypatch.setenv("CRANECAN_LAYOUT", str(tmp_path / "stale.json"))
    monkeypatch.setattr(layout, "CACHE_DIR", str(tmp_path / "cache"))
    assert layout.load_layout(layout.DBC_PATH) == fresh


def test_changed_dbc_is_parsed_once_then_cached(tmp_path, monkeypatch):
    dbc = tmp_path / "crane.dbc"
    dbc.write_bytes(Path(layout.DBC_PATH).read_bytes() + b'\nCM_ "a changed DBC";\n')
    monkeypatch.setattr(layout, "CACHE_DIR", str(tmp_path / "cache"))
    generated = tmp_path / "build" / "crane_dbc_layout.json"
    generated.parent.mkdir()
    generated.write_text(json.dumps(layout.layout_from_dbc(layout.DBC_PATH)), encoding="utf-8")
    monkeypatch.setattr(layout, "GENERATED_GLOBS", [str(generated)])
    monkeypatch.delenv("CRANECAN_LAYOUT", raising=False)
    parses = []
    real = layout.layout_from_dbc
    monkeypatch.setattr(layout, "layout_from_dbc", lambda p: parses.append(p) or real(p))
    first = layout.load_layout(str(dbc))
    assert parses == [str(dbc)] and first["dbc_sha256"] != layout.dbc_sha256(layout.DBC_PATH)
    assert len(list((tmp_path / "cache").glob("crane_dbc_layout-*.json"))) == 1
    assert layout.load_layout(str(dbc)) == first and len(parses) == 1     # second start: the cache
    assert layout.load_layout(layout.DBC_PATH)["dbc_sha256"] == layout.dbc_sha256(layout.DBC_PATH)
    assert len(parses) == 1                                                 # the generated file


def test_plant_start_imports_no_cantools():
    code = ("import sys\n"
            "from sim_plant.can_io import load_catalogue\n"
            "import sim_plant.cli\n"
            "c = load_catalogue(); c.encode('TrolleyFeedback', {'Position': 1.0, 'Velocity': 0.0})\n"
            "print(type(c).__name__, 'cantools' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["Codec", "False"]


def test_decode_of_encode_is_within_half_a_step():
    c, dec = Codec(), Codec()       # one receiver: the counters are in sequence (E2E Profile 11)
    r = random.Random(9)
    for name in ("TrolleyFeedback", "HoistFeedback", "RopeAngle", "SlewFeedback", "LuffFeedback", "RopeLoad"):
        for _ in range(50):
            v = random_values(r, name)
            d = dec.decode(*c.encode(name, v))
            assert d.ok
            for s in c.message(name).signals:
                if s.name in v:
                    assert math.isclose(d.values[s.name], v[s.name], abs_tol=0.5 * s.scale * (1 + 1e-9))


class _Bus:
    """python-can's send() only: collects what the adapter sends."""

    def __init__(self):
        self.out = []

    def send(self, msg):
        self.out.append((msg.arbitration_id, bytes(msg.data)))


def _plant_frames(load_cell):
    from sim_plant import Plant
    from sim_plant.can_io import CanAdapter
    from sim_plant.disturbances import Disturbances
    from sim_plant.params import default_params
    plant = Plant(default_params("bridge"), Disturbances(load_cell=load_cell))
    bus = _Bus()
    ad = CanAdapter(plant, bus, heartbeat_period=1e9)
    fbs = []
    for _ in range(20):
        fbs.append(ad.cycle())
    return plant, fbs, bus.out


def test_rope_load_frame_carries_the_load_cell_reading():
    """RopeLoad 0x286 (rope sensor TPDO2, E2E data ID 0x1306): the sensor's reading at the DBC's
    10 N step, sent first in each cycle's set; the decoder (E2E included) accepts it."""
    from sim_plant.params import SensorParams
    msg = REF.db.get_message_by_name("RopeLoad")
    assert msg.frame_id == 0x286 and msg.senders == ["ROPESENS"]
    assert msg.dbc.attributes["E2EDataID"].value == 0x1306 and msg.cycle_time == 10
    force = msg.get_signal_by_name("Force")
    assert (force.scale, force.minimum, force.maximum, force.unit) == (10, 0, 600000, "N")
    plant, fbs, out = _plant_frames(SensorParams(noise_std=200.0, quantum=10.0, latency=0.05))
    dec = Catalogue()
    loads = []
    for arb, data in out:
        d = dec.decode(arb, data)
        assert d.ok, d.reason
        if d.name == "RopeLoad":
            loads.append(d.values)
    assert len(loads) == len(fbs)
    assert out[0][0] == 0x286          # before the axis feedback of the same cycle
    for fb, v in zip(fbs, loads):
        assert v["Valid"] == 1
        assert abs(v["Force"] - fb.sensors["load_cell"]) <= 5.0 + 1e-6
    # the reading is the rope force (within its noise): m g of the hanging grab at rest
    mean = sum(v["Force"] for v in loads) / len(loads)
    assert abs(mean - plant.rope_force()) < 0.01 * plant.rope_force()


def test_no_load_cell_no_rope_load_frame():
    """Without [sensors.load_cell] the frame set is the one before the load cell existed."""
    _, _, out = _plant_frames(None)
    assert out and all(arb != 0x286 for arb, _ in out)
