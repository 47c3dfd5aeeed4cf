#!/usr/bin/env python3
"""Generate one CANopen EDS file (CiA 306) per node of can/crane.dbc.

The DBC is the single source: node IDs (attribute NodeId), which PDOs a node sends
and receives (the frames in the PDO range 0x181..0x57F it transmits, or of which it
receives at least one signal), their COB-IDs, the mapped signals with their bit
positions and lengths, the transmission type (SYNC-cyclic: the frame's cycle time
over the SYNC cycle time; GenMsgSendType Event: 254, event-driven), the heartbeat producer time (the cycle time of the node's
heartbeat frame), the SYNC and EMCY COB-IDs. Nothing in an EDS is typed in here.

Objects of every node:
  0x1000 device type, 0x1001 error register, 0x1005 COB-ID SYNC, 0x1006 communication
  cycle period, 0x1008 device name, 0x1014 COB-ID EMCY, 0x1017 producer heartbeat
  time, 0x1018 identity;
  0x1400+k / 0x1600+k  RPDO communication / mapping parameters,
  0x1800+k / 0x1A00+k  TPDO communication / mapping parameters;
  0x2000+i  one RECORD per PDO frame of the DBC (i = its position among the DBC's
            PDO frames, so a frame has the same index in its producer's and its
            consumers' EDS), sub-index k = the frame's k-th signal in DBC order.
Unused bits of a PDO (between signals, after the last one, and the signals of a
received frame that the DBC does not route to this node) are mapped to the CiA 301
dummy objects 0x0001 (BOOLEAN, 1 bit) and 0x0005..0x0007 (UNSIGNED8..32), so every
PDO map covers the frame's DLC exactly.

PDO numbering: a frame on the node's predefined COB-ID of PDO k (CiA 301: TPDO k =
0x080 + k*0x100 + node, RPDO k = 0x100 + k*0x100 + node) is PDO k; the others take
the lowest free numbers in COB-ID order.

The controller's EDS has 0x1016 consumer heartbeat time: one sub-index per SYNC consumer
(the nodes the runtime supervises), time = the runtime's shipped heartbeat_timeout_cycles
(config/schema.toml) x the SYNC cycle.

--c-out DIR writes DIR/cranecan/sdo_config_gen.h and DIR/sdo_config_gen.c: the same PDO
communication and mapping parameters and producer heartbeat times as C tables, which the
runtime (NMT master, runtime/src/sdo_client.c) writes by SDO into each SYNC consumer at boot.
So the EDS files and the runtime's boot configuration are one computation over the DBC.
One set of tables per bus profile: crane_sdo_cfg_* (native, can/eds/) and crane_sdo_cfg402_*
(cia402, can/eds/cia402/); runtime.ini [can] profile picks one.

Usage: gen_eds.py [--dbc can/crane.dbc] [--out can/eds] [--profile native|cia402] [--c-out DIR]
  (cia402: the drive PDOs of can/crane_cia402.dbc mapped onto CiA 402 objects, into can/eds/cia402/)
"""
from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field

import cantools

HERE = os.path.dirname(os.path.abspath(__file__))
DBC = os.path.normpath(os.path.join(HERE, "..", "crane.dbc"))
SCHEMA = os.path.normpath(os.path.join(HERE, "..", "..", "config", "schema.toml"))
OUT = os.path.normpath(os.path.join(HERE, "..", "eds"))

# CiA 301 data types (the index of their dummy objects).
BOOLEAN, INTEGER8, INTEGER16, INTEGER32 = 0x0001, 0x0002, 0x0003, 0x0004
UNSIGNED8, UNSIGNED16, UNSIGNED32 = 0x0005, 0x0006, 0x0007
VISIBLE_STRING, INTEGER24, UNSIGNED24 = 0x0009, 0x0010, 0x0016
SIGNED_TYPES = ((8, INTEGER8), (16, INTEGER16), (24, INTEGER24), (32, INTEGER32))
UNSIGNED_TYPES = ((8, UNSIGNED8), (16, UNSIGNED16), (24, UNSIGNED24), (32, UNSIGNED32))
DUMMIES = ((32, UNSIGNED32), (16, UNSIGNED16), (8, UNSIGNED8))

PDO_COB_RANGE = range(0x181, 0x580)
TPDO_COM, TPDO_MAP, RPDO_COM, RPDO_MAP = 0x1800, 0x1A00, 0x1400, 0x1600
MANUFACTURER_BASE = 0x2000
COB_ID_TPDO_NO_RTR = 0x40000000     # bit 30: no remote request of this PDO (none on this bus)
COB_ID_SYNC_PRODUCER = 0x40000000   # 0x1005 bit 30: this node generates SYNC
TRANS_EVENT = 254                   # CiA 301 transmission type: event-driven (manufacturer specific)
COB_ID_PDO_INVALID = 0x80000000     # 0x1400/0x1800 sub 1 bit 31: PDO not valid (disabled)
CONSUMER_HEARTBEAT = 0x1016


class DbcError(ValueError):
    pass


def attr(obj, name, default=None):
    a = obj.dbc.attributes.get(name) if obj.dbc is not None else None
    return default if a is None else a.value


def send_type(db, m) -> str:
    """GenMsgSendType by name ("Cyclic", "Event", "Sync"); the DBC's default when unset."""
    d = db.dbc.attribute_definitions["GenMsgSendType"]
    v = attr(m, "GenMsgSendType", d.default_value)
    return d.choices[v] if isinstance(v, int) else v


@dataclass
class Entry:
    """One mapping entry: an object (index, sub-index) over `length` bits at `start`."""
    start: int
    length: int
    index: int
    subindex: int = 0


@dataclass
class Pdo:
    number: int                 # 1-based PDO number of this node
    message: object             # cantools Message
    transmit: bool
    trans_type: int
    entries: list[Entry] = field(default_factory=list)


@dataclass
class Node:
    name: str
    node_id: int
    comment: str
    heartbeat_ms: int
    emcy_id: int
    tpdos: list[Pdo] = field(default_factory=list)
    rpdos: list[Pdo] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# Device profile (runtime.ini [can] profile; the frame set of each is cranecan.profile's).
# native: no standardised device profile, every PDO signal is a 0x2000+ record entry.
# cia402: the drive nodes are CiA 402 drives (device type 0x00020192: CiA 402, servo drive); the
# signals of can/crane_cia402.dbc carry the attribute CiAObject and map onto those objects, which
# are listed here with the type and name the standard gives them (the DBC's signal must agree).
PROFILES = ("native", "cia402")
DEVICE_TYPE_CIA402_SERVO = 0x00020192
CIA402_OBJECTS = {
    0x603F: ("Error code", UNSIGNED16),
    0x6040: ("Controlword", UNSIGNED16),
    0x6041: ("Statusword", UNSIGNED16),
    0x6060: ("Modes of operation", INTEGER8),
    0x6061: ("Modes of operation display", INTEGER8),
    0x6064: ("Position actual value", INTEGER32),
    0x606C: ("Velocity actual value", INTEGER32),
    0x6071: ("Target torque", INTEGER16),
    0x6072: ("Max torque", UNSIGNED16),
    0x6076: ("Motor rated torque", UNSIGNED32),
    0x6077: ("Torque actual value", INTEGER16),
    0x607A: ("Target position", INTEGER32),
    0x60B1: ("Velocity offset", INTEGER32),
    0x6502: ("Supported drive modes", UNSIGNED32),
}
# 0x6502 bits (CiA 402): the one mode a drive supports follows from its mapped target object
SUPPORTED_MODE_BITS = {0x6071: 1 << 9, 0x607A: 1 << 7}   # cyclic synchronous torque, position
# objects a CiA 402 torque drive has besides its mapped ones: the torque scale (set from
# crane.ini at commissioning: sim_plant writes [*.<drive>_drive] rated_torque and max_torque)
CIA402_TORQUE_EXTRA = (0x6072, 0x6076)


def cia_object(sig):
    """The CiA 402 object a signal maps onto (attribute CiAObject), or None."""
    a = sig.dbc.attributes.get("CiAObject") if sig.dbc is not None else None
    return int(a.value, 16) if a is not None and a.value else None


def is_cia402_drive(node: Node) -> bool:
    return any(e.index in CIA402_OBJECTS for p in node.tpdos + node.rpdos for e in p.entries)


def device_type(profile: str, node: Node) -> int:
    """0x1000: 0 (no standardised device profile, CiA 301) but for the cia402 profile's drives."""
    if profile == "cia402" and is_cia402_drive(node):
        return DEVICE_TYPE_CIA402_SERVO
    return 0x00000000


def cia402_indices_mapped(node: Node) -> set[int]:
    return {e.index for p in node.tpdos + node.rpdos for e in p.entries}


def cia402_indices(node: Node) -> list[int]:
    mapped = {e.index for p in node.tpdos + node.rpdos for e in p.entries if e.index in CIA402_OBJECTS}
    if 0x6071 in mapped:
        mapped.update(CIA402_TORQUE_EXTRA)
    if mapped:
        mapped.add(0x6502)
    return sorted(mapped)


def profile_objects(profile: str, node: Node) -> dict[int, str]:
    """Profile-specific objects (0x6000..) by index: the CiA 402 objects of a cia402 drive."""
    out = {}
    if profile != "cia402":
        return out
    sent = {e.index for p in node.tpdos for e in p.entries}
    for index in cia402_indices(node):
        name, dtype = CIA402_OBJECTS[index]
        access = "ro" if index in sent else "rw" if index in (0x6072, 0x6076) else "rww"
        default = 0
        if index == 0x6502:
            access = "const"
            default = sum(b for obj, b in SUPPORTED_MODE_BITS.items() if obj in cia402_indices_mapped(node))
        out[index] = var(index, None, name, dtype, access, default,
                         pdo=index not in CIA402_TORQUE_EXTRA and index != 0x6502)
    return out
# ---------------------------------------------------------------------------------------------


def sync_consumers(db) -> list[str]:
    """The nodes that receive SYNC: the controller's slaves (configured and supervised by it)."""
    sync = [m for m in db.messages if m.frame_id == 0x080][0]
    return sorted({r for s in sync.signals for r in s.receivers})


def consumer_heartbeat_ms(db, schema: str = SCHEMA) -> int:
    """The runtime's heartbeat consumer time as shipped: [safety] heartbeat_timeout_cycles (its
    schema default) SYNC cycles."""
    import tomllib
    with open(schema, "rb") as f:
        keys = tomllib.load(f)["key"]
    k = [k for k in keys if k.get("file") == "runtime" and k.get("section") == "safety"
         and k.get("name") == "heartbeat_timeout_cycles"]
    if len(k) != 1:
        raise DbcError(f"{schema}: [safety] heartbeat_timeout_cycles: {len(k)} keys, need 1")
    sync_ms = int(attr([m for m in db.messages if m.frame_id == 0x080][0], "GenMsgCycleTime"))
    ms = int(k[0]["default"]) * sync_ms
    if not 1 <= ms <= 0xFFFF:
        raise DbcError(f"consumer heartbeat time {ms} ms outside 1..65535")
    return ms


def signal_type(sig, msg_name: str) -> int:
    if sig.byte_order != "little_endian":
        raise DbcError(f"{msg_name}.{sig.name}: byte order {sig.byte_order}, CANopen PDOs are little endian")
    if sig.offset != 0:
        raise DbcError(f"{msg_name}.{sig.name}: offset {sig.offset}, an EDS Factor has no offset (limit 0)")
    if sig.length == 1 and not sig.is_signed:
        return BOOLEAN
    for bits, dtype in (SIGNED_TYPES if sig.is_signed else UNSIGNED_TYPES):
        if sig.length <= bits:
            return dtype
    raise DbcError(f"{msg_name}.{sig.name}: {sig.length} bits, limit 32")


def dummy_entries(start: int, end: int) -> list[Entry]:
    """Dummy objects over the unused bits [start, end): byte-aligned whole types where they fit."""
    out = []
    while start < end:
        for bits, dtype in DUMMIES:
            if start % 8 == 0 and end - start >= bits:
                out.append(Entry(start, bits, dtype))
                start += bits
                break
        else:
            out.append(Entry(start, 1, BOOLEAN))
            start += 1
    return out


def pdo_messages(db) -> list:
    return [m for m in db.messages if m.frame_id in PDO_COB_RANGE]


def build_nodes(db) -> list[Node]:
    by_name = {n.name: n for n in db.nodes}
    msgs = pdo_messages(db)
    sync = [m for m in db.messages if m.frame_id == 0x080]
    if len(sync) != 1:
        raise DbcError(f"SYNC frame 0x080: {len(sync)} in the DBC, need exactly 1")
    sync_ms = int(attr(sync[0], "GenMsgCycleTime", 0))
    if sync_ms <= 0:
        raise DbcError(f"{sync[0].name}: GenMsgCycleTime {sync_ms} ms, need > 0")
    nodes = []
    for bu in db.nodes:
        nid = int(attr(bu, "NodeId", 0))
        if not 1 <= nid <= 127:
            raise DbcError(f"node {bu.name}: NodeId {nid} outside 1..127")
        hb = [m for m in db.messages if m.frame_id == 0x700 + nid]
        emcy = [m for m in db.messages if m.frame_id == 0x080 + nid]
        if len(hb) != 1 or hb[0].senders != [bu.name]:
            raise DbcError(f"node {bu.name}: no heartbeat frame 0x{0x700 + nid:03X} sent by it")
        if len(emcy) != 1 or emcy[0].senders != [bu.name]:
            raise DbcError(f"node {bu.name}: no EMCY frame 0x{0x080 + nid:03X} sent by it")
        nodes.append(Node(bu.name, nid, (bu.comment or "").strip(), int(attr(hb[0], "GenMsgCycleTime", 0)),
                          emcy[0].frame_id))
    ids = [n.node_id for n in nodes]
    if len(set(ids)) != len(ids):
        raise DbcError(f"duplicate NodeId in {ids}")
    for node in nodes:
        for transmit in (True, False):
            mine = []
            for m in msgs:
                sends = node.name in m.senders
                receives = any(node.name in s.receivers for s in m.signals)
                if (transmit and sends) or (not transmit and receives and not sends):
                    mine.append(m)
            pdos = assign_numbers(node, mine, transmit)
            for number, m in pdos:
                cycle = int(attr(m, "GenMsgCycleTime", 0))
                if send_type(db, m) == "Event":
                    if cycle != 0:
                        raise DbcError(f"{m.name}: event-triggered with GenMsgCycleTime {cycle} ms, need 0")
                    trans_type = TRANS_EVENT
                elif cycle <= 0 or cycle % sync_ms != 0 or not 1 <= cycle // sync_ms <= 240:
                    raise DbcError(f"{m.name}: GenMsgCycleTime {cycle} ms is not 1..240 SYNC cycles of {sync_ms} ms")
                else:
                    trans_type = cycle // sync_ms
                pdo = Pdo(number, m, transmit, trans_type)
                pdo.entries = map_entries(m, msgs.index(m), node.name, transmit, node.name not in sync[0].senders)
                (node.tpdos if transmit else node.rpdos).append(pdo)
        if by_name[node.name] is None:
            raise DbcError(node.name)
    return nodes


def assign_numbers(node: Node, mine: list, transmit: bool) -> list[tuple[int, object]]:
    base = 0x080 if transmit else 0x100
    taken, out, rest = set(), [], []
    for m in sorted(mine, key=lambda x: x.frame_id):
        k, rem = divmod(m.frame_id - node.node_id - base, 0x100)
        if rem == 0 and 1 <= k <= 4 and k not in taken:
            taken.add(k)
            out.append((k, m))
        else:
            rest.append(m)
    k = 1
    for m in rest:
        while k in taken:
            k += 1
        taken.add(k)
        out.append((k, m))
    return sorted(out, key=lambda p: p[0])


def map_entries(m, position: int, node_name: str, transmit: bool, device: bool = True) -> list[Entry]:
    """device: the node is a device (not the SYNC producer, the master): signals with a CiAObject map onto
    that object; the master maps every signal onto its 0x2000+ record, as in the native profile."""
    index = MANUFACTURER_BASE + position
    used = []
    for sub, s in enumerate(m.signals, start=1):
        signal_type(s, m.name)
        if transmit or node_name in s.receivers:
            obj = cia_object(s) if device else None
            if obj is not None:
                if obj not in CIA402_OBJECTS:
                    raise DbcError(f"{m.name}.{s.name}: CiAObject 0x{obj:04X} is not a CiA 402 object this generator knows")
                bits = {INTEGER8: 8, INTEGER16: 16, INTEGER32: 32, UNSIGNED16: 16, UNSIGNED32: 32}[CIA402_OBJECTS[obj][1]]
                if signal_type(s, m.name) != CIA402_OBJECTS[obj][1] or s.length != bits:
                    raise DbcError(f"{m.name}.{s.name}: {s.length} bits signed={s.is_signed}, CiA 402 0x{obj:04X} "
                                   f"({CIA402_OBJECTS[obj][0]}) is type 0x{CIA402_OBJECTS[obj][1]:04X}")
                used.append(Entry(s.start, s.length, obj, 0))
            else:
                used.append(Entry(s.start, s.length, index, sub))
    used.sort(key=lambda e: e.start)
    out, bit = [], 0
    for e in used:
        if e.start < bit:
            raise DbcError(f"{m.name}: signals overlap at bit {e.start}")
        out += dummy_entries(bit, e.start)
        out.append(e)
        bit = e.start + e.length
    out += dummy_entries(bit, 8 * m.length)
    if bit > 8 * m.length or len(out) > 64:
        raise DbcError(f"{m.name}: {len(out)} mapping entries over {bit} bits, limits 64 entries / {8 * m.length} bits")
    return out


# ---------------------------------------------------------------------------------------------
# EDS text
def section(name: str, **keys) -> str:
    return f"[{name}]\n" + "".join(f"{k}={v}\n" for k, v in keys.items()) + "\n"


def var(index: int, sub: int | None, name: str, dtype: int, access: str, default, pdo: bool = False,
        **extra) -> str:
    sec = f"{index:04X}" if sub is None else f"{index:04X}sub{sub:X}"
    keys = {"ParameterName": name, "ObjectType": "0x7", "DataType": f"0x{dtype:04X}", "AccessType": access,
            "DefaultValue": default if isinstance(default, str) else f"0x{default:X}" if default >= 0 else str(default),
            "PDOMapping": "1" if pdo else "0"}
    keys.update(extra)
    return section(sec, **keys)


def record(index: int, name: str, subs: list[str], highest: int) -> str:
    head = section(f"{index:04X}", ParameterName=name, ObjectType="0x9", SubNumber=f"0x{len(subs) + 1:X}")
    sub0 = var(index, 0, "Highest sub-index supported", UNSIGNED8, "const", highest)
    return head + sub0 + "".join(subs)


def comm_record(pdo: Pdo, node: Node) -> str:
    base = TPDO_COM if pdo.transmit else RPDO_COM
    kind = "TPDO" if pdo.transmit else "RPDO"
    index = base + pdo.number - 1
    cob = pdo.message.frame_id | (COB_ID_TPDO_NO_RTR if pdo.transmit else 0)
    subs = [var(index, 1, "COB-ID used by PDO", UNSIGNED32, "rw", cob),
            var(index, 2, "Transmission type", UNSIGNED8, "rw", pdo.trans_type)]
    if pdo.transmit:
        subs += [var(index, 3, "Inhibit time", UNSIGNED16, "rw", 0),
                 var(index, 5, "Event timer", UNSIGNED16, "rw", 0)]
    return record(index, f"{kind} {pdo.number} communication parameter ({pdo.message.name})", subs,
                  5 if pdo.transmit else 2)


def map_record(pdo: Pdo) -> str:
    base = TPDO_MAP if pdo.transmit else RPDO_MAP
    kind = "TPDO" if pdo.transmit else "RPDO"
    index = base + pdo.number - 1
    head = section(f"{index:04X}", ParameterName=f"{kind} {pdo.number} mapping parameter ({pdo.message.name})",
                   ObjectType="0x9", SubNumber=f"0x{len(pdo.entries) + 1:X}")
    sub0 = var(index, 0, "Number of mapped objects", UNSIGNED8, "rw", len(pdo.entries))
    subs = [var(index, k, f"Mapped object {k}", UNSIGNED32, "rw", (e.index << 16) | (e.subindex << 8) | e.length)
            for k, e in enumerate(pdo.entries, start=1)]
    return head + sub0 + "".join(subs)


def signal_record(m, position: int, access: str) -> str:
    index = MANUFACTURER_BASE + position
    subs = []
    for sub, s in enumerate(m.signals, start=1):
        lo = round(s.minimum / s.scale) if s.minimum is not None else None
        hi = round(s.maximum / s.scale) if s.maximum is not None else None
        extra = {}
        if lo is not None:
            extra["LowLimit"] = f"0x{lo:X}" if lo >= 0 else str(lo)
        if hi is not None:
            extra["HighLimit"] = f"0x{hi:X}" if hi >= 0 else str(hi)
        if s.scale != 1:
            extra["Factor"] = repr(float(s.scale))
        if s.unit:
            extra["Unit"] = s.unit
        desc = (s.comment or "").strip()
        extra["Description"] = (f"{desc}; " if desc else "") + f"DBC bits {s.start}..{s.start + s.length - 1}"
        default = 0 if (lo is None or lo <= 0 <= (hi if hi is not None else 0)) else lo
        subs.append(var(index, sub, s.name, signal_type(s, m.name), access, default, pdo=True, **extra))
    return record(index, m.name, subs, len(m.signals))


def render(db, node: Node, profile: str = "native") -> str:
    msgs = pdo_messages(db)
    version = re.match(r"^\D*(\d+)\.(\d+)", db.version or "")
    revision = (int(version.group(1)) << 16) | int(version.group(2)) if version else 0
    sync_ms = int(attr([m for m in db.messages if m.frame_id == 0x080][0], "GenMsgCycleTime"))
    is_sync_producer = any(m.frame_id == 0x080 and node.name in m.senders for m in db.messages)
    dummies = {e.index for p in node.tpdos + node.rpdos for e in p.entries if e.index < 0x20}
    name = node.comment.split(":", 1)[-1].strip() or node.name
    out = [f"; Generated by can/gen/gen_eds.py from can/crane.dbc ({db.version}); do not edit.\n"
           f"; Node {node.node_id} ({node.name}), profile {profile}. See docs/CAN.md, section EDS files.\n\n"]
    out.append(section("FileInfo", FileName=f"node{node.node_id}_{node.name.lower()}.eds", FileVersion=1,
                       FileRevision=revision & 0xFF, EDSVersion="4.0",
                       Description=f"craneopt node {node.node_id} {node.name}, {profile} profile",
                       CreatedBy="can/gen/gen_eds.py"))
    out.append(section("DeviceInfo", VendorName="craneopt", VendorNumber="0x0", ProductName=name[:60],
                       ProductNumber=f"0x{node.node_id:X}", RevisionNumber=f"0x{revision:X}", OrderCode=node.name,
                       # the bit rate is the interface's (docs/CAN.md, deployment), not the node's
                       **{f"BaudRate_{r}": 1 for r in (10, 20, 50, 125, 250, 500, 800, 1000)},
                       SimpleBootUpMaster=int(is_sync_producer), SimpleBootUpSlave=int(not is_sync_producer),
                       Granularity=1, DynamicChannelsSupported=0, GroupMessaging=0,
                       NrOfRXPDO=len(node.rpdos), NrOfTXPDO=len(node.tpdos), LSS_Supported=0))
    out.append(section("DummyUsage", **{f"Dummy{i:04d}": int(i in dummies) for i in range(1, 8)}))
    lines = [f"Node {node.node_id} {node.name}: {node.comment}",
             "PDO maps, COB-IDs and cycle times are those of can/crane.dbc; objects 0x2000+ hold the",
             "frames' signals as raw DBC values (physical = raw * Factor)."]
    if profile == "cia402":
        lines.append("Profile cia402: the drive PDOs of can/crane_cia402.dbc, mapped onto the CiA 402 objects 0x6000+.")
    out.append(section("Comments", Lines=len(lines), **{f"Line{i}": t for i, t in enumerate(lines, start=1)}))
    mandatory = [0x1000, 0x1001, 0x1018]
    optional = [0x1005, 0x1006, 0x1008, 0x1014, 0x1017]
    consumed = []
    if is_sync_producer:
        by_name = {n.name: int(attr(n, "NodeId", 0)) for n in db.nodes}
        consumed = sorted(by_name[n] for n in sync_consumers(db))
        optional.append(CONSUMER_HEARTBEAT)
    optional += sorted(RPDO_COM + p.number - 1 for p in node.rpdos) + sorted(RPDO_MAP + p.number - 1 for p in node.rpdos)
    optional += sorted(TPDO_COM + p.number - 1 for p in node.tpdos) + sorted(TPDO_MAP + p.number - 1 for p in node.tpdos)
    optional.sort()
    positions = sorted({msgs.index(p.message) for p in node.tpdos + node.rpdos
                        if any(MANUFACTURER_BASE <= e.index < 0x6000 for e in p.entries)})
    prof = profile_objects(profile, node)
    optional = sorted(optional + list(prof))
    manufacturer = [MANUFACTURER_BASE + i for i in positions]
    for title, idx in (("MandatoryObjects", mandatory), ("OptionalObjects", optional),
                       ("ManufacturerObjects", manufacturer)):
        out.append(section(title, SupportedObjects=len(idx), **{str(i): f"0x{x:04X}" for i, x in enumerate(idx, 1)}))
    objs = {
        0x1000: var(0x1000, None, "Device type", UNSIGNED32, "ro", device_type(profile, node)),
        0x1001: var(0x1001, None, "Error register", UNSIGNED8, "ro", 0),
        0x1005: var(0x1005, None, "COB-ID SYNC", UNSIGNED32, "rw",
                    0x080 | (COB_ID_SYNC_PRODUCER if is_sync_producer else 0)),
        0x1006: var(0x1006, None, "Communication cycle period", UNSIGNED32, "rw", sync_ms * 1000),
        0x1008: var(0x1008, None, "Manufacturer device name", VISIBLE_STRING, "const", name),
        0x1014: var(0x1014, None, "COB-ID EMCY", UNSIGNED32, "rw", node.emcy_id),
        0x1017: var(0x1017, None, "Producer heartbeat time", UNSIGNED16, "rw", node.heartbeat_ms),
        CONSUMER_HEARTBEAT: record(CONSUMER_HEARTBEAT, "Consumer heartbeat time", [
            var(CONSUMER_HEARTBEAT, k, f"Consumer heartbeat time node {nid}", UNSIGNED32, "rw",
                (nid << 16) | consumer_heartbeat_ms(db)) for k, nid in enumerate(consumed, start=1)],
            len(consumed)) if consumed else "",
        0x1018: record(0x1018, "Identity object", [
            var(0x1018, 1, "Vendor-ID", UNSIGNED32, "ro", 0),
            var(0x1018, 2, "Product code", UNSIGNED32, "ro", node.node_id),
            var(0x1018, 3, "Revision number", UNSIGNED32, "ro", revision),
            var(0x1018, 4, "Serial number", UNSIGNED32, "ro", 0)], 4),
    }
    for p in node.tpdos + node.rpdos:
        base_c, base_m = (TPDO_COM, TPDO_MAP) if p.transmit else (RPDO_COM, RPDO_MAP)
        objs[base_c + p.number - 1] = comm_record(p, node)
        objs[base_m + p.number - 1] = map_record(p)
    for i in positions:
        m = msgs[i]
        objs[MANUFACTURER_BASE + i] = signal_record(m, i, "ro" if node.name in m.senders else "rww")
    objs.update(prof)
    for idx in mandatory + optional + manufacturer:
        out.append(objs[idx])
    return "".join(out).rstrip("\n") + "\n"


def sdo_plan(db) -> list[tuple[Node, list[Pdo]]]:
    """The SYNC consumers in node-ID order, each with its RPDOs then TPDOs (the EDS's objects)."""
    slaves = set(sync_consumers(db))
    return [(n, n.rpdos + n.tpdos) for n in sorted(build_nodes(db), key=lambda n: n.node_id) if n.name in slaves]


def c_arrays(db, prefix: str) -> tuple[list, list, list, int]:
    """(nodes, pdos, entries, most requests of one node) of one profile's SDO boot configuration."""
    plan = sdo_plan(db)
    pdos, entries, nodes = [], [], []
    for node, its in plan:
        nodes.append((node, len(pdos), len(its)))
        for p in its:
            base_c, base_m = (TPDO_COM, TPDO_MAP) if p.transmit else (RPDO_COM, RPDO_MAP)
            cob = p.message.frame_id | (COB_ID_TPDO_NO_RTR if p.transmit else 0)
            pdos.append((base_c + p.number - 1, base_m + p.number - 1, cob, p.trans_type, len(entries),
                         len(p.entries), p.message.name))
            entries += [(e.index << 16) | (e.subindex << 8) | e.length for e in p.entries]
    # requests of one node: per PDO disable, map count 0, the entries, the count, transmission type,
    # enable; the heartbeat time; then the read-back of every final value (sdo_client.c)
    most = max(sum(5 + p[5] for p in pdos[f:f + n]) + 1 + sum(3 + p[5] for p in pdos[f:f + n]) + 1
               for _, f, n in nodes)
    return nodes, pdos, entries, most


# the C names of each profile's tables (runtime.ini [can] profile picks one, sdo_client.c)
C_PROFILES = (("native", "CRANE_SDO_CFG", "crane_sdo_cfg"), ("cia402", "CRANE_SDO_CFG402", "crane_sdo_cfg402"))


def c_tables(db, dbc_name: str, db402=None) -> tuple[str, str]:
    """(header, source) of the runtime's SDO boot configuration (cranecan/sdo_config_gen.h): the
    native profile's tables (crane_sdo_cfg_*) and the cia402 profile's (crane_sdo_cfg402_*, the
    maps of can/eds/cia402/; db402: that profile's frame set, default load_db(DBC, "cia402"))."""
    if db402 is None:
        db402 = load_db(DBC, "cia402")
    tables = [(name, macro, sym, c_arrays(d, sym)) for (name, macro, sym), d in zip(C_PROFILES, (db, db402))]
    most = max(t[3][3] for t in tables)
    counts = "".join(f"#define {macro}_NODES {len(a[0])}U\n#define {macro}_PDOS {len(a[1])}U\n"
                     f"#define {macro}_MAP_ENTRIES {len(a[2])}U\n" for _, macro, _, a in tables)
    externs = "".join(f"/* profile {name} */\n"
                      f"extern const crane_sdo_cfg_node_t {sym}_node[{macro}_NODES];\n"
                      f"extern const crane_sdo_cfg_pdo_t {sym}_pdo[{macro}_PDOS];\n"
                      f"extern const uint32_t {sym}_map[{macro}_MAP_ENTRIES];\n" for name, macro, sym, _ in tables)
    head = f"""/* Generated by can/gen/gen_eds.py from {dbc_name}; do not edit. */
/* The SDO boot configuration of the SYNC consumers: the PDO parameters of their EDS files,
 * per bus profile (crane_sdo_cfg_*: can/eds/, crane_sdo_cfg402_*: can/eds/cia402/). */
#ifndef CRANECAN_SDO_CONFIG_GEN_H
#define CRANECAN_SDO_CONFIG_GEN_H

#include <stdint.h>

{counts}#define CRANE_SDO_CFG_REQUESTS_MAX {most}U /**< SDO requests of the node with the most (any profile) */
#define CRANE_SDO_COB_ID_INVALID 0x{COB_ID_PDO_INVALID:08X}U /**< sub 1 bit 31: PDO not valid */

typedef struct {{
    uint16_t comm_index;  /**< 0x1400+k (RPDO) / 0x1800+k (TPDO) */
    uint16_t map_index;   /**< 0x1600+k / 0x1A00+k */
    uint32_t cob_id;      /**< sub 1, valid (bit 31 clear) */
    uint8_t trans_type;   /**< sub 2 */
    uint16_t first_entry; /**< into the profile's _map */
    uint8_t n_entries;    /**< map sub 0 */
}} crane_sdo_cfg_pdo_t;

typedef struct {{
    uint8_t node_id;
    uint16_t heartbeat_ms; /**< 0x1017 producer heartbeat time */
    uint16_t first_pdo;    /**< into the profile's _pdo */
    uint16_t n_pdos;
}} crane_sdo_cfg_node_t;

{externs}
#endif /* CRANECAN_SDO_CONFIG_GEN_H */
"""
    src = [f"/* Generated by can/gen/gen_eds.py from {dbc_name}; do not edit. */\n",
           '#include "cranecan/sdo_config_gen.h"\n']
    for name, macro, sym, (nodes, pdos, entries, _) in tables:
        src.append(f"\n/* profile {name} */\nconst crane_sdo_cfg_node_t {sym}_node[{macro}_NODES] = {{\n")
        src += [f"    {{{n.node_id}U, {n.heartbeat_ms}U, {f}U, {k}U}}, /* {n.name} */\n" for n, f, k in nodes]
        src.append(f"}};\n\nconst crane_sdo_cfg_pdo_t {sym}_pdo[{macro}_PDOS] = {{\n")
        src += [f"    {{0x{c:04X}U, 0x{m:04X}U, 0x{cob:08X}U, {t}U, {f}U, {n}U}}, /* {nm} */\n"
                for c, m, cob, t, f, n, nm in pdos]
        src.append(f"}};\n\nconst uint32_t {sym}_map[{macro}_MAP_ENTRIES] = {{\n")
        src += [f"    0x{e:08X}U,\n" for e in entries]
        src.append("};\n")
    return head, "".join(src)


def file_name(node: Node) -> str:
    return f"node{node.node_id}_{node.name.lower()}.eds"


def load_db(dbc: str, profile: str):
    """The profile's frame set (cranecan.profile: crane.dbc, with the cia402 PDOs of crane_cia402.dbc)."""
    if profile == "native":
        return cantools.database.load_file(dbc, strict=True)
    sys.path.insert(0, os.path.join(HERE, "..", "python"))
    from cranecan import profile as prof      # noqa: E402 (the one merge rule)
    return prof.load(profile, dbc_path=dbc)


def generate(dbc: str = DBC, profile: str = "native") -> dict[str, str]:
    """{file name: EDS text} for every node of the DBC."""
    if profile not in PROFILES:
        raise DbcError(f"profile {profile!r}: allowed {', '.join(PROFILES)}")
    db = load_db(dbc, profile)
    return {file_name(n): render(db, n, profile) for n in build_nodes(db)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dbc", default=DBC)
    ap.add_argument("--out", default=None, help="default can/eds (native), can/eds/cia402 (cia402)")
    ap.add_argument("--profile", default="native", choices=PROFILES)
    ap.add_argument("--c-out", default=None, help="write the runtime's SDO boot tables here (only these)")
    args = ap.parse_args(argv)
    try:
        if args.c_out is not None:
            db = cantools.database.load_file(args.dbc, strict=True)
            head, src = c_tables(db, os.path.basename(args.dbc), load_db(args.dbc, "cia402"))
            os.makedirs(os.path.join(args.c_out, "cranecan"), exist_ok=True)
            for path, text in ((os.path.join(args.c_out, "cranecan", "sdo_config_gen.h"), head),
                               (os.path.join(args.c_out, "sdo_config_gen.c"), src)):
                with open(path, "w", encoding="ascii", newline="\n") as f:
                    f.write(text)
            return 0
        files = generate(args.dbc, args.profile)
    except DbcError as e:
        print(f"gen_eds.py: {args.dbc}: {e}", file=sys.stderr)
        return 2
    if args.out is None:
        args.out = OUT if args.profile == "native" else os.path.join(OUT, args.profile)
    os.makedirs(args.out, exist_ok=True)
    for name, text in files.items():
        with open(os.path.join(args.out, name), "w", encoding="ascii", newline="\n") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
