"""The EDS files of can/eds/ (can/gen/gen_eds.py from can/crane.dbc).

- the committed files are what the generator makes from today's DBC;
- each loads in python canopen (canopen.import_od), and its PDO maps, read from the
  object dictionary by python canopen's own PDO classes, are the DBC's frames: COB-ID,
  direction, transmission type, signal positions and lengths, and the raw values
  python canopen extracts from a frame equal those cantools decodes from it;
- sanity: mandatory objects, heartbeat time, section and count consistency, every
  mapping entry points at an existing, PDO-mappable object, and an export by python
  canopen re-imports to the same object dictionary.
"""
import configparser
import importlib.util
import io
import os
import random
import sys

import cantools
import canopen
import pytest
from canopen.objectdictionary import ODArray, ODRecord, ODVariable

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DBC = os.path.join(ROOT, "can", "crane.dbc")
EDS_DIR = os.path.join(ROOT, "can", "eds")
spec = importlib.util.spec_from_file_location("gen_eds", os.path.join(ROOT, "can", "gen", "gen_eds.py"))
gen_eds = importlib.util.module_from_spec(spec)
sys.modules["gen_eds"] = gen_eds
spec.loader.exec_module(gen_eds)

DB = cantools.database.load_file(DBC, strict=True)
NODE_IDS = {n.name: int(n.dbc.attributes["NodeId"].value) for n in DB.nodes}
FILES = {name: f"node{nid}_{name.lower()}.eds" for name, nid in NODE_IDS.items()}
PDO_FRAMES = [m for m in DB.messages if 0x181 <= m.frame_id <= 0x57F]
SYNC_MS = DB.get_message_by_frame_id(0x080).dbc.attributes["GenMsgCycleTime"].value
EVENT = DB.dbc.attribute_definitions["GenMsgSendType"].choices.index("Event")


def load(name):
    return canopen.import_od(os.path.join(EDS_DIR, FILES[name]), NODE_IDS[name])


def test_one_eds_per_node_and_committed_copies_are_current():
    assert sorted(NODE_IDS.values()) == list(range(1, len(NODE_IDS) + 1)) and len(NODE_IDS) >= 7
    fresh = gen_eds.generate(DBC)
    assert sorted(fresh) == sorted(FILES.values())
    assert sorted(f for f in os.listdir(EDS_DIR) if f.endswith(".eds")) == sorted(fresh)
    for fname, text in fresh.items():
        with open(os.path.join(EDS_DIR, fname), encoding="ascii") as f:
            assert f.read() == text, f"can/eds/{fname} is stale: run .venv/bin/python can/gen/gen_eds.py"


def test_generator_is_deterministic_and_names_bad_input(tmp_path):
    assert gen_eds.generate(DBC) == gen_eds.generate(DBC)
    text = open(DBC, encoding="utf-8").read()
    bad = tmp_path / "bad.dbc"
    bad.write_text(text.replace('BA_ "NodeId" BU_ TROLLEY 2;', 'BA_ "NodeId" BU_ TROLLEY 3;'))
    with pytest.raises(gen_eds.DbcError, match="node TROLLEY: no heartbeat frame 0x703 sent by it"):
        gen_eds.generate(str(bad))
    bad.write_text(text.replace('BA_ "GenMsgCycleTime" BO_ 642 50;', 'BA_ "GenMsgCycleTime" BO_ 642 55;'))
    with pytest.raises(gen_eds.DbcError, match="TrolleyStatus: GenMsgCycleTime 55 ms"):
        gen_eds.generate(str(bad))
    with pytest.raises(gen_eds.DbcError, match="profile 'ds401'"):
        gen_eds.generate(DBC, profile="ds401")


def expected_pdos(name):
    """(transmit, frame) pairs the node must have, from the DBC alone."""
    out = set()
    for m in PDO_FRAMES:
        if name in m.senders:
            out.add((True, m.frame_id))
        elif any(name in s.receivers for s in m.signals):
            out.add((False, m.frame_id))
    return out


def pdo_maps(name):
    node = canopen.RemoteNode(NODE_IDS[name], load(name))
    canopen.Network().add_node(node)           # never connected: the maps are read from the OD only
    node.tpdo.read(from_od=True)
    node.rpdo.read(from_od=True)
    return [(True, m) for m in node.tpdo.map.values()] + [(False, m) for m in node.rpdo.map.values()]


@pytest.mark.parametrize("name", sorted(NODE_IDS))
def test_pdo_maps_are_the_dbc_frames(name):
    nid = NODE_IDS[name]
    rng = random.Random(nid)
    maps = pdo_maps(name)
    assert {(tx, m.cob_id) for tx, m in maps} == expected_pdos(name)
    assert len(maps) == len(expected_pdos(name))
    for tx, pdo in maps:
        frame = DB.get_message_by_frame_id(pdo.cob_id)
        assert pdo.enabled
        cycle = frame.dbc.attributes["GenMsgCycleTime"].value
        if frame.dbc.attributes["GenMsgSendType"].value == EVENT:
            assert pdo.trans_type == 254 and cycle == 0                              # event-driven
        else:
            assert pdo.trans_type == cycle // SYNC_MS and 1 <= pdo.trans_type <= 240  # SYNC-cyclic
        if tx:
            assert not pdo.rtr_allowed
        # a frame's predefined COB-ID of this node is its PDO number
        k, rem = divmod(pdo.cob_id - nid - (0x080 if tx else 0x100), 0x100)
        if rem == 0 and 1 <= k <= 4:
            assert pdo.map_array.od.index & 0x1FF == k - 1
        assert pdo.length == 8 * frame.length                                       # every bit mapped
        mapped = [v for v in pdo.map if v.index >= 0x2000]
        routed = [s for s in frame.signals if tx or name in s.receivers]
        assert [(v.od.name, v.offset, v.length) for v in mapped] == \
            [(s.name, s.start, s.length) for s in sorted(routed, key=lambda s: s.start)]
        assert all(v.index < 0x20 for v in pdo.map if v not in mapped)             # the rest are dummies
        for _ in range(20):                     # python canopen reads what cantools wrote
            raw = {}
            for s in frame.signals:
                lo, hi = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed else (0, (1 << s.length) - 1)
                raw[s.name] = rng.randint(lo, hi)
            data = frame.encode(raw, scaling=False, strict=False)
            pdo.data[:] = data
            for v in mapped:
                assert v.raw == raw[v.od.name], (name, frame.name, v.od.name)
                sig = frame.get_signal_by_name(v.od.name)
                assert v.od.factor == pytest.approx(sig.scale)


@pytest.mark.parametrize("name", sorted(NODE_IDS))
def test_mandatory_objects_and_heartbeat(name):
    od = load(name)
    nid = NODE_IDS[name]
    for index in (0x1000, 0x1001, 0x1017, 0x1018):
        assert index in od
    assert od[0x1000].default == 0                  # native profile: no standardised device profile
    hb = DB.get_message_by_frame_id(0x700 + nid)
    assert hb.senders == [name]
    assert od[0x1017].default == hb.dbc.attributes["GenMsgCycleTime"].value
    assert od[0x1014].default == DB.get_message_by_frame_id(0x080 + nid).frame_id
    assert od[0x1005].default & 0x7FF == 0x080
    assert bool(od[0x1005].default & 0x40000000) == (name in DB.get_message_by_frame_id(0x080).senders)
    assert od[0x1006].default == SYNC_MS * 1000
    assert [od[0x1018][i].default for i in (2,)] == [nid]
    assert od.device_information.nr_of_TXPDO == sum(1 for tx, _ in expected_pdos(name) if tx)
    assert od.device_information.nr_of_RXPDO == sum(1 for tx, _ in expected_pdos(name) if not tx)


@pytest.mark.parametrize("name", sorted(NODE_IDS))
def test_eds_sections_are_consistent(name):
    eds = configparser.RawConfigParser(inline_comment_prefixes=(";",))
    eds.optionxform = str
    eds.read(os.path.join(EDS_DIR, FILES[name]), encoding="ascii")
    listed = []
    for sec in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        n = int(eds.get(sec, "SupportedObjects"))
        items = [int(eds.get(sec, str(i)), 0) for i in range(1, n + 1)]
        assert not eds.has_option(sec, str(n + 1))
        listed += items
    objects = [int(s, 16) for s in eds.sections() if len(s) == 4 and all(c in "0123456789ABCDEF" for c in s)]
    assert sorted(listed) == sorted(objects) and len(set(listed)) == len(listed)
    for index in objects:
        sec = f"{index:04X}"
        assert eds.get(sec, "ParameterName")
        if int(eds.get(sec, "ObjectType"), 0) == 0x9:
            subs = [s for s in eds.sections() if s.startswith(f"{sec}sub")]
            assert int(eds.get(sec, "SubNumber"), 0) == len(subs)
            highest = int(eds.get(f"{sec}sub0", "DefaultValue"), 0)
            assert highest == max(int(s[7:], 16) for s in subs)
            for s in subs:
                for key in ("ParameterName", "DataType", "AccessType", "DefaultValue", "PDOMapping"):
                    assert eds.has_option(s, key), (s, key)
        else:
            for key in ("DataType", "AccessType", "DefaultValue"):
                assert eds.has_option(sec, key), (sec, key)
    od = load(name)
    used_dummies = set()
    for index in objects:
        if 0x1600 <= index <= 0x17FF or 0x1A00 <= index <= 0x1BFF:
            rec = od[index]
            n = rec[0].default
            assert n == len(rec) - 1
            for k in range(1, n + 1):
                value = rec[k].default
                target, sub, length = value >> 16, (value >> 8) & 0xFF, value & 0xFF
                if target < 0x20:
                    used_dummies.add(target)
                    assert eds.getint("DummyUsage", f"Dummy{target:04d}") == 1
                    continue
                obj = od[target][sub]
                assert obj.pdo_mappable and 1 <= length <= len(obj)
                assert obj.access_type == ("ro" if index >= 0x1A00 else "rww")
    for i in range(1, 8):
        assert eds.getint("DummyUsage", f"Dummy{i:04d}") == int(i in used_dummies)


def od_facts(od):
    out = {}
    for index in od:
        obj = od[index]
        members = [obj] if isinstance(obj, ODVariable) else [obj[s] for s in obj.subindices]
        kind = type(obj).__name__
        for v in members:
            out[(index, v.subindex)] = (kind, v.name, v.data_type, v.access_type, v.default, v.min, v.max,
                                        v.pdo_mappable, v.factor, v.unit, v.description)
    return out


@pytest.mark.parametrize("name", sorted(NODE_IDS))
def test_export_reimport_is_equal(name):
    od = load(name)
    buf = io.StringIO()
    canopen.export_od(od, buf, doc_type="eds")
    text = io.StringIO(buf.getvalue())
    text.name = "reexport.eds"                 # import_od picks the format by the file name
    again = canopen.import_od(text, NODE_IDS[name])
    assert od_facts(again) == od_facts(od)
    assert isinstance(od[0x1018], ODRecord) and not isinstance(od[0x1018], ODArray)
    for attr in ("nr_of_RXPDO", "nr_of_TXPDO", "product_number", "revision_number", "granularity"):
        assert getattr(again.device_information, attr) == getattr(od.device_information, attr)


def test_consumer_heartbeat_time_of_the_controller():
    """0x1016 of the SYNC producer (the runtime): one entry per node it supervises (the SYNC
    consumers), each node ID << 16 | the runtime's shipped consumer time, which is
    [safety] heartbeat_timeout_cycles (config/schema.toml) SYNC cycles; no other node has 0x1016."""
    import tomllib
    keys = tomllib.load(open(os.path.join(ROOT, "config", "schema.toml"), "rb"))["key"]
    cycles = next(k["default"] for k in keys if k["file"] == "runtime" and k["section"] == "safety"
                  and k["name"] == "heartbeat_timeout_cycles")
    consumers = sorted({r for s in DB.get_message_by_frame_id(0x080).signals for r in s.receivers})
    for name in NODE_IDS:
        od = load(name)
        if name not in DB.get_message_by_frame_id(0x080).senders:
            assert 0x1016 not in od, name
            continue
        entries = [od[0x1016][k].default for k in range(1, od[0x1016][0].default + 1)]
        assert sorted(e >> 16 for e in entries) == sorted(NODE_IDS[n] for n in consumers)
        assert {e & 0xFFFF for e in entries} == {cycles * SYNC_MS}
        # a consumer time longer than the producer's heartbeat time (CiA 301), per node
        for e in entries:
            assert e & 0xFFFF > load(next(n for n in NODE_IDS if NODE_IDS[n] == e >> 16))[0x1017].default


# ---- profile cia402 (can/eds/cia402/, the drive PDOs of can/crane_cia402.dbc) ---------------------
CIA_DIR = os.path.join(EDS_DIR, "cia402")
sys.path.insert(0, os.path.join(ROOT, "can", "python"))
from cranecan import profile as bus_profile  # noqa: E402

CIA_DB = bus_profile.load("cia402")
DRIVES = ("TROLLEY", "SLEW", "LUFF", "HOIST")


def test_cia402_committed_copies_are_current():
    fresh = gen_eds.generate(DBC, profile="cia402")
    assert sorted(f for f in os.listdir(CIA_DIR) if f.endswith(".eds")) == sorted(fresh)
    for fname, text in fresh.items():
        with open(os.path.join(CIA_DIR, fname), encoding="ascii") as f:
            assert f.read() == text, f"can/eds/cia402/{fname} is stale: run can/gen/gen_eds.py --profile cia402"


def test_cia402_profile_replaces_the_drive_frames_only():
    native = {m.name for m in DB.messages}
    cia = {m.name for m in CIA_DB.messages}
    gone = native - cia
    # the command frame and every drive's native setpoint / feedback / status frame, nothing else
    assert "Command" in gone and "RopeAngle" in cia and "Sync" in cia and "HeartbeatTrolley" in cia
    for m in (DB.get_message_by_name(n) for n in gone):
        assert m.name == "Command" or CIA_DB.get_message_by_frame_id(m.frame_id) is not None
    for m in CIA_DB.messages:
        if m.name not in native:
            assert not m.dbc.attributes.get("E2EProtected"), f"{m.name}: CiA 402 PDOs carry no E2E"


@pytest.mark.parametrize("name", DRIVES)
def test_cia402_drive_maps_onto_cia402_objects(name):
    nid = NODE_IDS[name]
    od = canopen.import_od(os.path.join(CIA_DIR, FILES[name]), nid)
    assert od[0x1000].default == gen_eds.DEVICE_TYPE_CIA402_SERVO
    assert od[0x6502].default == (0x80 if name == "HOIST" else 0x200)   # CSP / CST only
    node = canopen.LocalNode(nid, od)
    canopen.Network().add_node(node)          # not connected: the maps are read from the OD
    node.tpdo.read(from_od=True)
    node.rpdo.read(from_od=True)
    maps = {}
    for pdo in list(node.tpdo.map.values()) + list(node.rpdo.map.values()):
        if pdo.enabled:
            maps[pdo.cob_id] = [(v.index, v.subindex) for v in pdo.map]
    # controlword + mode in an RPDO and statusword + mode display in a TPDO (python canopen's BaseNode402)
    assert [(0x6040, 0), (0x6060, 0)] == maps[0x200 + nid][:2]
    assert [(0x6041, 0), (0x6061, 0)] == maps[0x280 + nid][:2]
    assert maps[0x180 + nid] == [(0x6064, 0), (0x606C, 0)]
    target = 0x607A if name == "HOIST" else 0x6071
    assert maps[0x200 + nid][2] == (target, 0)
    for cob, entries in maps.items():
        frame = CIA_DB.get_message_by_frame_id(cob)
        assert [int(s.dbc.attributes["CiAObject"].value, 16) for s in frame.signals] == [i for i, _ in entries]
        assert od[0x6041].data_type == 0x0006 and od[0x6060].data_type == 0x0002


def test_cia402_master_keeps_its_records():
    od = canopen.import_od(os.path.join(CIA_DIR, FILES["CTRL"]), NODE_IDS["CTRL"])
    assert od[0x1000].default == 0
    assert not [i for i in od.indices if 0x6000 <= i < 0x7000]


def test_cia402_drives_share_their_pdo_layouts():
    """can/src/cia402.c packs the three torque drives' RPDO1 and unpacks the four motion and status
    TPDOs with one message's generated code: their bit layouts must be the same (scaling may differ)."""
    cia = cantools.database.load_file(os.path.join(ROOT, "can", "crane_cia402.dbc"), strict=True)

    def layout(name):
        m = cia.get_message_by_name(name)
        return m.length, [(s.name, s.start, s.length, s.is_signed, s.byte_order) for s in m.signals]
    for kind, names in (("Control", ("Trolley", "Slew", "Luff")), ("Motion", ("Trolley", "Slew", "Luff", "Hoist")),
                        ("Status", ("Trolley", "Slew", "Luff", "Hoist"))):
        assert len({repr(layout(f"{n}402{kind}")) for n in names}) == 1, kind
