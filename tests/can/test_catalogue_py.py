"""The DBC as a design artefact: CANopen identifiers, E2E layout, resolution
against control accuracy, raw ranges that fit their bits, and the C codec
byte-for-byte against the independent Python/cantools path."""
import json
import math
import os
import random
import subprocess

import cantools
import pytest

from conftest import BUILD, DBC, ROOT, TOOL
from cranecan.catalogue import Catalogue
from cranecan.e2e import Status

db = cantools.database.load_file(DBC, strict=True)
NODE = {n.name: n.dbc.attributes["NodeId"].value for n in db.nodes}


def receivers(m):
    return set().union(*(s.receivers for s in m.signals))


def test_node_ids():
    assert NODE == {"CTRL": 1, "TROLLEY": 2, "SLEW": 3, "LUFF": 4, "HOIST": 5, "ROPESENS": 6, "OPPANEL": 7}


@pytest.mark.parametrize("m", db.messages, ids=lambda m: m.name)
def test_canopen_predefined_connection_set(m):
    sender = NODE[m.senders[0]]
    if m.name == "Sync":
        assert m.frame_id == 0x080
    elif m.name.startswith("Emcy"):
        assert m.frame_id == 0x080 + sender
    elif m.name.startswith("Heartbeat"):
        assert m.frame_id == 0x700 + sender and m.length == 1
    elif m.name.endswith("Setpoint"):
        (rx,) = receivers(m)                       # RPDO1 of the one receiving drive
        assert m.frame_id == 0x200 + NODE[rx]
    elif m.name.endswith("Status") or m.name == "RopeLoad":
        assert m.frame_id == 0x280 + sender        # TPDO2 (the rope sensor's: its load cell)
    else:
        assert m.frame_id == 0x180 + sender        # TPDO1: command, feedback, rope angle
    assert not m.is_extended_frame


E2E_MSGS = [m for m in db.messages if m.dbc.attributes.get("E2EProtected") is not None
            and m.dbc.attributes["E2EProtected"].value == 1]


def test_every_setpoint_feedback_status_and_command_is_protected():
    names = {m.name for m in E2E_MSGS}
    for m in db.messages:
        if m.name.endswith(("Setpoint", "Feedback", "Status")) or m.name in ("Command", "RopeAngle"):
            assert m.name in names
    ids = [m.dbc.attributes["E2EDataID"].value for m in E2E_MSGS]
    assert len(set(ids)) == len(ids) and all(0 < i <= 0xFFFF for i in ids)
    # both data-ID bytes non-zero: each enters the CRC with content
    assert all((i & 0xFF) and (i >> 8) for i in ids)


@pytest.mark.parametrize("m", E2E_MSGS, ids=lambda m: m.name)
def test_e2e_header_layout(m):
    crc = m.get_signal_by_name("E2eCrc")
    ctr = m.get_signal_by_name("E2eCounter")
    assert (crc.start, crc.length, ctr.start, ctr.length) == (0, 8, 8, 4)
    assert crc.byte_order == ctr.byte_order == "little_endian"
    assert m.length == 8


@pytest.mark.parametrize("s", [(m, s) for m in db.messages for s in m.signals],
                         ids=lambda ms: f"{ms[0].name}.{ms[1].name}")
def test_dbc_range_fits_the_raw_field(s):
    m, sig = s
    lo = (sig.minimum - sig.offset) / sig.scale
    hi = (sig.maximum - sig.offset) / sig.scale
    if sig.is_signed:
        assert -(2 ** (sig.length - 1)) <= lo and hi <= 2 ** (sig.length - 1) - 1
    else:
        assert 0 <= lo and hi <= 2 ** sig.length - 1
    # min/max are whole steps, so a value in range never rounds outside it
    assert abs(lo - round(lo)) < 1e-6 and abs(hi - round(hi)) < 1e-6


def sig(m, s):
    return db.get_message_by_name(m).get_signal_by_name(s)


def test_resolution_against_control_accuracy():
    # Rope angle: anti-sway target is residual sway < 0.01 deg; the sensor step must
    # be far below it (here 1e-7 rad = 5.7e-6 deg, 1/1750 of the target).
    assert sig("RopeAngle", "AngleX").scale <= math.radians(0.001) / 10
    # Positions: well below 1 mm (1 um).
    for m, s in [("TrolleyFeedback", "Position"), ("HoistFeedback", "Length")]:
        assert sig(m, s).scale <= 1e-5
    # Jib/luffing angle: 1e-7 rad is 4 um at a 40 m outreach.
    assert sig("SlewFeedback", "Angle").scale * 40.0 <= 1e-5
    assert sig("LuffFeedback", "Angle").scale * 40.0 <= 1e-5
    # Velocities: 1 um/s, vs ~2.4 mm/s sway-induced load speed at 0.01 deg, 20 m rope.
    assert sig("TrolleyFeedback", "Velocity").scale <= 1e-5
    # Effort setpoints: step below 1e-6 of full scale (drive torque accuracy ~1e-2).
    assert sig("TrolleySetpoint", "Force").scale / 200e3 <= 1e-6
    assert sig("SlewSetpoint", "Torque").scale / 10e6 <= 1e-6
    # Required ranges are covered.
    assert sig("TrolleySetpoint", "Force").maximum >= 200e3
    assert sig("SlewSetpoint", "Torque").maximum >= 10e6 and sig("LuffSetpoint", "Torque").maximum >= 10e6
    assert sig("HoistSetpoint", "Length").minimum <= 0 and sig("HoistSetpoint", "Length").maximum >= 60
    assert sig("RopeAngle", "AngleX").maximum >= 0.5 and sig("RopeAngle", "AngleY").minimum <= -0.5
    assert sig("TrolleyFeedback", "Position").maximum >= 100


@pytest.mark.parametrize("prefix", ["Heartbeat", "Emcy", "Status"])
def test_shared_layouts_are_identical(prefix):
    """The C decoders use one generated layout for these families."""
    fam = [m for m in db.messages if (m.name.startswith(prefix) or m.name.endswith(prefix))]
    assert len(fam) >= 4
    def layout(m):
        return [(s.name, s.start, s.length, s.is_signed, s.scale, s.offset, s.minimum, s.maximum)
                for s in m.signals]
    assert all(layout(m) == layout(fam[0]) for m in fam)


def test_bus_load_budget():
    import importlib.util
    spec = importlib.util.spec_from_file_location("busload", os.path.join(ROOT, "bench", "busload.py"))
    busload = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(busload)
    for nodes in busload.MACHINES.values():
        assert busload.load(db, nodes, 100, 500_000)["load"] <= 0.30
    assert busload.frame_bits(8) == 135 and busload.frame_bits(1) == 65
    assert busload.frame_bits(8, stuffing=False) == 111


# ---- C codec against the Python/cantools codec, no bus needed ---------------------

RANDOM_VALUES = {
    "TrolleySetpoint": lambda r: {"Force": r.uniform(-2e5, 2e5)},
    "SlewSetpoint": lambda r: {"Torque": r.uniform(-2e7, 2e7)},
    "LuffSetpoint": lambda r: {"Torque": r.uniform(-2e7, 2e7)},
    "HoistSetpoint": lambda r: {"Mode": r.randrange(3), "Length": r.uniform(0, 60), "Speed": r.uniform(-5, 5)},
    "Command": lambda r: {"Mode": r.randrange(4), "Enable": r.randrange(2), "FaultReset": r.randrange(2),
                          "BrakeRelease": r.randrange(2), "Phase": r.randrange(256), "Tick": r.randrange(65536)},
    "TrolleyFeedback": lambda r: {"Position": r.uniform(-100, 100), "Velocity": r.uniform(-8, 8)},
    "SlewFeedback": lambda r: {"Angle": r.uniform(-7, 7), "Rate": r.uniform(-2, 2)},
    "LuffFeedback": lambda r: {"Angle": r.uniform(-0.5, 2), "Rate": r.uniform(-2, 2)},
    "HoistFeedback": lambda r: {"Length": r.uniform(0, 60), "Speed": r.uniform(-8, 8)},
    "RopeAngle": lambda r: {"Valid": r.randrange(2), "AngleX": r.uniform(-0.5, 0.5), "AngleY": r.uniform(-0.5, 0.5)},
    "HoistStatus": lambda r: {"StatusWord": r.randrange(65536), "ModeDisplay": r.randrange(-128, 128),
                              "ErrorCode": r.randrange(65536)},
}
EDGES = {"TrolleySetpoint": [{"Force": 0.05}, {"Force": -0.05}, {"Force": 2e5}, {"Force": -2e5}],
         "HoistSetpoint": [{"Mode": 2, "Length": 60.0, "Speed": -5.0}, {"Mode": 0, "Length": 0.0, "Speed": 5.0}],
         "RopeAngle": [{"Valid": 1, "AngleX": 0.5, "AngleY": -0.5}]}


def c_encode(name, values, count):
    args = [TOOL, "encode", name, *[f"{k}={v!r}" for k, v in values.items()], "--count", str(count)]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout.split()
    return [(int(x.split("#")[0], 16), bytes.fromhex(x.split("#")[1])) for x in out]


@pytest.mark.parametrize("name", sorted(RANDOM_VALUES))
def test_c_and_python_encoders_agree_byte_for_byte(tool, name):
    r = random.Random(name)
    for values in EDGES.get(name, []) + [RANDOM_VALUES[name](r) for _ in range(25)]:
        cat = Catalogue()
        want = [cat.encode(name, values) for _ in range(3)]     # counters 0, 1, 2
        assert c_encode(name, values, 3) == want, values


@pytest.mark.parametrize("name", sorted(RANDOM_VALUES))
def test_c_decodes_python_frames_to_the_same_values(tool, name):
    r = random.Random("dec" + name)
    cat, check = Catalogue(), Catalogue()
    frames = [cat.encode(name, RANDOM_VALUES[name](r)) for _ in range(20)]
    out = subprocess.run([TOOL, "decode", *[f"{i:03X}#{d.hex()}" for i, d in frames]],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert len(out) == len(frames)
    for (i, d), line in zip(frames, out):
        c = json.loads(line)
        p = check.decode(i, d)
        assert c["rc"] == "CRANE_CAN_OK" and p.ok
        assert c["e2e"] == "OK" and p.status == Status.OK
        for k, v in p.values.items():
            assert c["values"][k] == pytest.approx(v, rel=0, abs=1e-12), k


def test_python_rejects_out_of_range_naming_the_signal():
    cat = Catalogue()
    with pytest.raises(ValueError, match="HoistSetpoint.Speed"):
        cat.encode("HoistSetpoint", {"Mode": 2, "Length": 1.0, "Speed": 5.1})
    with pytest.raises(ValueError, match="TrolleySetpoint.Force"):
        cat.encode("TrolleySetpoint", {"Force": float("nan")})
    with pytest.raises(ValueError, match="RopeAngle.AngleY: missing"):
        cat.encode("RopeAngle", {"Valid": 1, "AngleX": 0.0})
    # the failed encodes consumed no counter
    assert cat.encode("TrolleySetpoint", {"Force": 1.0})[1][1] & 0x0F == 0


def test_python_decode_reasons():
    cat = Catalogue()
    i, d = Catalogue().encode("TrolleyFeedback", {"Position": 1.0, "Velocity": 0.0})
    assert cat.decode(0x123, d).reason == "unknown_id"
    assert cat.decode(i, d[:7]).reason == "wrong_dlc"
    assert cat.decode(i, bytes([d[0] ^ 1]) + d[1:]).reason == "wrong_crc"
    assert cat.decode(i, d).ok
    assert cat.decode(i, d).reason == "repeated"
    assert cat.no_new_data("TrolleyFeedback") == Status.NO_NEW_DATA
    with pytest.raises(ValueError, match="Sync is not E2E protected"):
        cat.no_new_data("Sync")


def test_c_tool_reports_range_error_naming_the_signal(tool):
    p = subprocess.run([TOOL, "encode", "HoistSetpoint", "Mode=1", "Length=60.5"], capture_output=True, text=True)
    assert p.returncode == 1
    assert p.stdout.strip() == "ERROR CRANE_CAN_ERR_RANGE HoistSetpoint.Length"
