"""CiA 301 behaviour of the simulated nodes: boot-up, NMT, heartbeat producer, SDO server, EMCY.

One ``PlantNode`` per node the machine has (the drives, trolley 2 / slew 3 / luff 4 / hoist 5, and
the rope sensor 6), each a python ``canopen`` LocalNode over its EDS (can/eds/, generated from
can/crane.dbc by can/gen/gen_eds.py), so the object dictionary, the SDO server (expedited and
segmented) and the EMCY frame layout are python canopen's, not hand-written.  What python canopen's
NmtSlave would do on its own is not used: its heartbeat is a wall-clock python-can periodic task,
and a lock-step run must stay deterministic.  So the NMT state machine and the heartbeat producer
are here, on the clock the CAN adapter hands in (the plant's virtual time in lock-step).

The adapter (can_io.py) asks the node layer four things: is this received frame an NMT / SDO
request (and handles it), may this node send / accept PDOs now (operational only), which heartbeats
are due at time t, and which EMCYs a drive's error code change produces.  Frames the layer sends
go to ``send(arb, data)``, the adapter's transmit function.
"""
from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

EDS_DIR = Path(__file__).resolve().parents[1] / "can" / "eds"

NMT_COB = 0x000
BOOTUP, STOPPED, OPERATIONAL, PRE_OPERATIONAL = 0x00, 0x04, 0x05, 0x7F
NMT_START, NMT_STOP, NMT_PRE_OP, NMT_RESET_NODE, NMT_RESET_COMM = 0x01, 0x02, 0x80, 0x81, 0x82
STATE_NAMES = {BOOTUP: "boot-up", STOPPED: "stopped", OPERATIONAL: "operational",
               PRE_OPERATIONAL: "pre-operational"}
SDO_RX_BASE, SDO_TX_BASE, HEARTBEAT_BASE = 0x600, 0x580, 0x700
RPDO_COM, TPDO_COM, MAP_OFFSET = 0x1400, 0x1800, 0x200   # 0x1400/0x1800+k, their maps 0x1600/0x1A00+k
COB_ID_INVALID = 0x80000000                              # PDO COB-ID bit 31: the PDO is not valid
# CiA 301 SDO abort codes the node layer itself raises
ABORT_READ_ONLY, ABORT_INVALID_VALUE = 0x06010002, 0x06090030
ABORT_MAP_TOO_LONG, ABORT_PARAMETER_INCOMPATIBLE, ABORT_DEVICE_STATE = 0x06040042, 0x06040043, 0x08000022
ERR_REG_GENERIC, ERR_REG_COMMUNICATION = 0x01, 0x10     # CiA 301 0x1001 bits 0 and 4


@dataclasses.dataclass(frozen=True)
class CanopenConfig:
    """The scenario's [canopen] section.  enabled = False: the bare frame layer of before (no
    boot-up, no NMT, no SDO, no EMCY; heartbeats every adapter heartbeat period, always 0x05).
    autostart = True: after boot-up (and after every reset) a node enters operational on its own,
    as the runtime expects today (it sends no NMT); False: it stays pre-operational until an NMT
    start, as CiA 301 has it."""
    enabled: bool = True
    autostart: bool = True
    eds_dir: Path = EDS_DIR
    # fault injection (the CLI's --sdo-read-only NODE:INDEX:SUB): objects that abort every SDO
    # write with 0x06010002, as a node whose object is read-only (an SDO configuration failing)
    read_only: tuple = ()


class _Outbox:
    """The part of canopen.Network that LocalNode's SDO server and EMCY producer use."""

    def __init__(self, send):
        self.send = send

    def send_message(self, can_id: int, data, remote: bool = False) -> None:
        self.send(can_id, bytes(data))


def eds_path(eds_dir: Path, node_id: int) -> Path:
    found = sorted(Path(eds_dir).glob(f"node{node_id}_*.eds"))
    if len(found) != 1:
        raise FileNotFoundError(f"EDS of node {node_id}: expected one {eds_dir}/node{node_id}_*.eds, "
                                f"found {len(found)} (regenerate with can/gen/gen_eds.py)")
    return found[0]


class PlantNode:
    """One simulated CiA 301 slave: state, object dictionary (LocalNode), heartbeat schedule."""

    def __init__(self, node_id: int, name: str, send, cfg: CanopenConfig):
        import canopen                       # python canopen: only when the layer is enabled
        logging.getLogger("canopen").setLevel(logging.WARNING)   # its SDO server logs every request
        self.id, self.name, self.cfg = node_id, name, cfg
        self.outbox = _Outbox(send)
        self.local = canopen.LocalNode(node_id, str(eds_path(cfg.eds_dir, node_id)))
        # python canopen's NmtSlave restarts a wall-clock heartbeat task on a 0x1017 write: this
        # node produces its heartbeat itself (heartbeat_due), so that callback goes
        self.local._write_callbacks[:] = []
        self.local.add_read_callback(self._read)
        self.local.add_write_callback(self._written)
        self.local.network = self.local.sdo.network = self.local.emcy.network = self.outbox
        self.state = BOOTUP
        self.error_code = 0
        self.error_register = 0
        self.next_heartbeat: float | None = None
        self.next_idle: float | None = None
        self.heartbeat_period = self._heartbeat_time()
        self.disabled: set[int] = set()     # COB-IDs of PDOs made not valid (bit 31) by SDO
        self.sdo_writes = 0

    # -- object dictionary ------------------------------------------------------------------------
    def _read(self, index, subindex, od):
        if index == 0x1001:
            return self.error_register
        return None

    def _written(self, index, subindex, od, data):
        """An SDO download, before it is stored: raising SdoAbortedError aborts it (CiA 301)."""
        from canopen.sdo.exceptions import SdoAbortedError
        self.sdo_writes += 1
        if (self.id, index, subindex) in self.cfg.read_only:
            raise SdoAbortedError(ABORT_READ_ONLY)
        if index == 0x1017:            # an SDO download of the producer heartbeat time
            self.heartbeat_period = od.decode_raw(data) / 1000.0
        elif self._is_comm(index) and subindex == 1:
            self._cob_written(index, od.decode_raw(data), SdoAbortedError)
        elif self._is_comm(index - MAP_OFFSET):
            self._map_written(index, subindex, od.decode_raw(data), SdoAbortedError)

    def _is_comm(self, index: int) -> bool:
        return (RPDO_COM <= index < RPDO_COM + 0x200 or TPDO_COM <= index < TPDO_COM + 0x200) and \
            index in self.local.object_dictionary

    def _cob_written(self, index: int, value: int, abort) -> None:
        """PDO COB-ID: bit 31 disables / enables the PDO's frame. The frames are the DBC's (the
        plant encodes them with cantools), so the node takes its own COB-ID only, and a PDO is made
        valid only over the mapping its frame has (the EDS default)."""
        own = self.local.object_dictionary[index][1].default
        current = self.raw(index, 1)
        if (value & 0x7FF) != (own & 0x7FF):
            raise abort(ABORT_INVALID_VALUE)
        if value & COB_ID_INVALID:
            self.disabled.add(own & 0x7FF)
            return
        if not current & COB_ID_INVALID and value != current:
            raise abort(ABORT_INVALID_VALUE)      # a valid PDO's COB-ID changes only while disabled
        m = index + MAP_OFFSET
        odm = self.local.object_dictionary[m]
        n = self.raw(m, 0)
        if n != odm[0].default or any(self.raw(m, k) != odm[k].default for k in range(1, n + 1)):
            raise abort(ABORT_PARAMETER_INCOMPATIBLE)
        self.disabled.discard(own & 0x7FF)

    def _map_written(self, index: int, subindex: int, value: int, abort) -> None:
        """PDO mapping: written only while the PDO is not valid, entries only while the count is 0."""
        if not self.raw(index - MAP_OFFSET, 1) & COB_ID_INVALID:
            raise abort(ABORT_DEVICE_STATE)
        if subindex != 0 and self.raw(index, 0) != 0:
            raise abort(ABORT_DEVICE_STATE)
        if subindex == 0 and value > len(self.local.object_dictionary[index]) - 1:
            raise abort(ABORT_MAP_TOO_LONG)

    def pdo_valid(self, cob: int) -> bool:
        """False for a PDO of this node made not valid by SDO (COB-ID bit 31)."""
        return cob not in self.disabled

    def raw(self, index: int, subindex: int = 0) -> int:
        obj = self.local._find_object(index, subindex)
        return obj.decode_raw(self.local.get_data(index, subindex))

    def _heartbeat_time(self) -> float:
        """0x1017 producer heartbeat time [s] (0: no heartbeat)."""
        return self.raw(0x1017) / 1000.0

    @property
    def emcy_cob(self) -> int:
        return self.raw(0x1014) & 0x7FF

    # -- NMT ----------------------------------------------------------------------------------------
    def boot(self, reset_application: bool = True) -> list:
        """Reset (power-on / reset node: the whole dictionary; reset communication: 0x1000..0x1FFF
        only) and the boot-up message; then pre-operational, or operational with autostart."""
        if reset_application:
            self.local.data_store.clear()
        else:
            for index in [i for i in self.local.data_store if 0x1000 <= i <= 0x1FFF]:
                del self.local.data_store[index]
        self.disabled.clear()          # the communication parameters are the EDS's again
        self.heartbeat_period = self._heartbeat_time()
        self.state = OPERATIONAL if self.cfg.autostart else PRE_OPERATIONAL
        return [(HEARTBEAT_BASE + self.id, bytes([BOOTUP]))]

    def nmt(self, command: int) -> list:
        if command == NMT_START:
            self.state = OPERATIONAL
        elif command == NMT_STOP:
            self.state = STOPPED
        elif command == NMT_PRE_OP:
            self.state = PRE_OPERATIONAL
        elif command in (NMT_RESET_NODE, NMT_RESET_COMM):
            return self.boot(reset_application=command == NMT_RESET_NODE)
        return []

    @property
    def operational(self) -> bool:
        return self.state == OPERATIONAL

    def heartbeat_due(self, t: float) -> list:
        """The heartbeat at time t when due: every 0x1017 ms from the first call, whatever SYNC does."""
        period = self.heartbeat_period
        if period <= 0.0 or self.state == BOOTUP:
            return []
        if self.next_heartbeat is None or t >= self.next_heartbeat - 1e-9:
            self.next_heartbeat = t + period
            return [(HEARTBEAT_BASE + self.id, bytes([self.state]))]
        return []

    # -- SDO ------------------------------------------------------------------------------------------
    def sdo_request(self, data: bytes) -> None:
        """A request on 0x600+n: python canopen's SDO server answers on 0x580+n (not when stopped)."""
        if self.state in (PRE_OPERATIONAL, OPERATIONAL):
            self.local.sdo.on_request(SDO_RX_BASE + self.id, bytearray(data), 0.0)

    # -- EMCY ---------------------------------------------------------------------------------------
    def error(self, code: int) -> list:
        """The drive's error code (CiA 301 / 402) this cycle: an EMCY on each change, code 0 on the
        reset.  A stopped node sends no EMCY (CiA 301); its error register still follows."""
        if code == self.error_code:
            return []
        self.error_code = code
        reg = 0
        if code:
            reg = ERR_REG_GENERIC | (ERR_REG_COMMUNICATION if (code & 0xFF00) == 0x8200 else 0)
        self.error_register = reg
        if self.state == STOPPED:
            return []
        import canopen.emcy
        return [(self.emcy_cob, canopen.emcy.EMCY_STRUCT.pack(code, reg, b""))]


class NodeLayer:
    """The machine's nodes, keyed by node id, and the frame routing the CAN adapter needs."""

    def __init__(self, nodes: dict[int, str], send, cfg: CanopenConfig):
        self.cfg = cfg
        self.send = send
        self.nodes = {n: PlantNode(n, name, send, cfg) for n, name in nodes.items()}
        self.by_name = {node.name: node for node in self.nodes.values()}
        # power-on: every node boots now (so a setpoint before the plant's first transmission is
        # accepted, as without the layer); its boot-up message is the first frame it transmits
        self.pending = [f for node in self.nodes.values() for f in node.boot()]

    def take_pending(self) -> list:
        """The power-on boot-ups not yet sent (once)."""
        out, self.pending = self.pending, []
        return out

    def handle(self, arb: int, data: bytes) -> bool:
        """NMT and SDO requests; True when the frame was one (the adapter then ignores it)."""
        if arb == NMT_COB:
            if len(data) >= 2:
                target = data[1]
                for node in self.nodes.values():
                    if target in (0, node.id):
                        for f in node.nmt(data[0]):
                            self.send(*f)
            return True
        node = self.nodes.get(arb - SDO_RX_BASE) if SDO_RX_BASE < arb < SDO_RX_BASE + 0x80 else None
        if node is not None:
            node.sdo_request(data)
            return True
        return False

    def operational(self, node_id: int) -> bool:
        node = self.nodes.get(node_id)
        return node is None or node.operational

    def pdo_ok(self, cob: int) -> bool:
        """May the PDO on cob pass (sent by or to node cob & 0x7F): that node operational and the
        PDO valid (bit 31 of its COB-ID clear). A COB of no node here (Command 0x181) passes."""
        node = self.nodes.get(cob & 0x7F)
        return node is None or (node.operational and node.pdo_valid(cob))

    def heartbeats(self, t: float) -> list:
        """Heartbeats due at plant time t (the virtual time in lock-step: deterministic)."""
        for node in self.nodes.values():
            node.next_idle = None
        return [f for node in self.nodes.values() for f in node.heartbeat_due(t)]

    def idle_heartbeats(self, now: float, since_cycle: float) -> list:
        """Lock-step without SYNC: the plant's time stands still, a real node's heartbeat does not.
        Once no cycle has run for a heartbeat period, heartbeats go out on the wall clock ``now``
        until the next cycle (which returns to the virtual-time schedule)."""
        out = []
        for node in self.nodes.values():
            period = node.heartbeat_period
            if period <= 0.0 or since_cycle < period - 1e-9:
                continue
            if node.next_idle is None or now >= node.next_idle - 1e-9:
                node.next_idle = now + period
                out.append((HEARTBEAT_BASE + node.id, bytes([node.state])))
        return out
