"""Thin CAN adapter over the deterministic plant core (python-can + the project's DBC/E2E).

Frames (can/crane.dbc, through cranecan.catalogue, E2E checked/applied there):
  in : Sync 0x080, Command 0x181, TrolleySetpoint 0x202 (bridge), SlewSetpoint 0x203 (jib M_A),
       LuffSetpoint 0x204 (lever M_B), HoistSetpoint 0x205
  out: TrolleyFeedback / SlewFeedback / LuffFeedback, HoistFeedback, RopeAngle, *Status (TPDO2),
       RopeLoad 0x286 (with the load cell, on unless ``[sensors.load_cell] enabled = false``: its noisy, quantised, late
       reading of the rope force, at the DBC's 10 N resolution),
       Heartbeat* per drive node (+ rope sensor) every ``heartbeat_period`` s.
Timing (CANopen synchronous PDOs): setpoints received between two SYNCs are applied at the next
SYNC; on each SYNC the plant advances exactly one cycle (lock-step) and answers with its feedback.
In free-running mode the plant's own clock replaces SYNC (one cycle per ``cycle`` s of wall time).
Freshness: the feedback's E2E alive counter (E2EFreshness messages) is the counter of the latest
SYNC seen modulo 15 (cranecan ``answer_sync``), so the runtime can tell a replayed old frame.
A setpoint frame that fails its E2E / range check is passed to the drive as *invalid*; no frame
since the last cycle is *missing*; both feed the drive watchdog.  Command.Enable with Mode 1/2
enables the drives, a rising FaultReset edge acknowledges faults, BrakeRelease = 0 holds the hoist.
Scenario CAN faults: feedback frames dropped / corrupted (one bit flipped after E2E, so the
receiver's check fails) / delayed by N cycles; from stop_responding_at on nothing is sent.
CiA 301 (canopen_node.py; ``canopen=CanopenConfig()``, the plant CLI's default): every node the machine has boots
(boot-up 0x700+n first), follows NMT on 0x000, sends PDOs and accepts setpoints only when
operational, answers SDO from its EDS object dictionary, sends an EMCY on each drive error-code
change, and its heartbeat on the plant's clock (0x1017), in lock-step also while SYNC is absent.
"""
from __future__ import annotations

import dataclasses
import math
import select
import socket
import struct
import threading
import time
from collections import deque
from pathlib import Path

import numpy as np

from .disturbances import CanFaults
from .drives import (ST_ENABLED, ST_FAULT, ST_INJECTED, ST_LIMIT, ST_SP_INVALID, ST_WATCHDOG,
                     Setpoint)
from .canopen_node import EDS_DIR, HEARTBEAT_BASE, CanopenConfig, NodeLayer
from .cia402 import Cia402Drive, torque_scales
from .plant import Feedback, Plant


def load_catalogue():
    """The DBC codec without cantools at run time (cranecan.layout; tested against cantools)."""
    from cranecan.layout import Codec     # installed with sim_plant (pyproject.toml)
    return Codec()


SETPOINT_MSGS = {"TrolleySetpoint": ("trolley", "Force"), "SlewSetpoint": ("jib", "Torque"),
                 "LuffSetpoint": ("lever", "Torque"), "HoistSetpoint": ("hoist", "Length")}
NODE = {"trolley": "Trolley", "jib": "Slew", "lever": "Luff", "hoist": "Hoist"}
NMT_OPERATIONAL = 5
SYNC_COUNTER_MAX = 240               # CiA 301 SYNC counter 1..240
MODE_CST, MODE_CSV = 10, 9           # CiA 402 modes of operation display
ERR_RPDO_TIMEOUT = 0x8250            # CiA 301: RPDO timeout
ERR_DEVICE = 0x5000                  # CiA 301: device hardware (injected drive fault)
STATUS_EVERY_SYNC = 5                # cia402: the status TPDO2's transmission type (crane_cia402.dbc: 50 ms)


def cia402_statusword(w: int) -> int:
    """Map the plant's status bits onto a CiA 402 statusword (0x6041)."""
    sw = 0x0200                                   # remote
    if w & ST_FAULT:
        sw |= 0x0008                              # Fault
    elif w & ST_ENABLED:
        sw |= 0x0037                              # Operation enabled (+ voltage, quick stop off)
    else:
        sw |= 0x0040                              # Switch on disabled (brake applied)
    if w & ST_SP_INVALID:
        sw |= 0x0080                              # warning
    if w & ST_LIMIT:
        sw |= 0x0800                              # internal limit active
    return sw


def error_code(w: int) -> int:
    if w & ST_WATCHDOG:
        return ERR_RPDO_TIMEOUT
    if w & ST_INJECTED:
        return ERR_DEVICE
    return 0


# struct can_frame of <linux/can.h>, packed the way python-can's socketcan build_can_frame does
# for a classical frame: can_id (+ flags), len, flags 0, pad, len8_dlc = len, 8 data bytes.
_CAN_FRAME = struct.Struct("=IBB1xB8s")
_CAN_EFF_FLAG = 0x80000000
_CANFD_MTU = 72


class FrameIO:
    """Frames as (arbitration id, data) on a python-can bus.

    On python-can's socketcan bus the frames go through that bus's own CAN_RAW socket: inside the
    TCG VM python-can's send and recv cost ~0.8 and ~1.2 ms per frame (select per call, logging,
    timestamps, Message objects) against ~20 us for the bare syscalls, and the plant moves ~13 frames
    per scan.  The socket was opened and configured by python-can (channel, loopback, error frames),
    and frames are packed and read exactly as its socketcan module does (tested against it).
    Any other interface (virtual in the tests, ...) goes through bus.send / bus.recv."""

    def __init__(self, bus, sock: socket.socket | None = None):
        self.bus = bus
        if sock is None:           # tests hand in a datagram socket pair instead (no AF_CAN on hosts)
            s = getattr(bus, "socket", None)
            if isinstance(s, socket.socket) and s.family == socket.AF_CAN and s.type == socket.SOCK_RAW:
                sock = s
        self.sock = sock

    def send(self, arb: int, data: bytes) -> None:
        if self.sock is None:
            import can
            self.bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
            return
        try:
            self.sock.send(pack_frame(arb, data), socket.MSG_DONTWAIT)   # python-can: no wait either
        except BlockingIOError:
            import can
            raise can.CanOperationError("Transmit buffer full") from None
        except OSError as e:
            import can
            raise can.CanOperationError(f"Failed to transmit: {e.strerror}", e.errno) from e

    def recv(self, timeout: float):
        """(arbitration id, data) or None after ``timeout`` s without a frame."""
        if self.sock is None:
            msg = self.bus.recv(timeout=timeout)
            return None if msg is None else (msg.arbitration_id, bytes(msg.data))
        try:
            try:
                cf = self.sock.recv(_CANFD_MTU, socket.MSG_DONTWAIT)   # a burst: already queued
            except BlockingIOError:
                if not select.select([self.sock], [], [], max(timeout, 0.0))[0]:
                    return None
                cf = self.sock.recv(_CANFD_MTU)
        except OSError as e:
            import can
            raise can.CanOperationError(f"Error receiving: {e.strerror}", e.errno) from e
        return unpack_frame(cf)


def pack_frame(arb: int, data: bytes) -> bytes:
    """A classical standard-id frame, byte for byte what python-can's build_can_frame sends."""
    return _CAN_FRAME.pack(arb, len(data), 0, len(data), bytes(data))


def unpack_frame(cf: bytes) -> tuple[int, bytes]:
    """(arbitration id, data) with python-can's capture_message rules (EFF: 29-bit id, else 11)."""
    can_id, n = struct.unpack_from("=IB", cf)
    return can_id & (0x1FFFFFFF if can_id & _CAN_EFF_FLAG else 0x7FF), bytes(cf[8:8 + n])


class CanAdapter:
    def __init__(self, plant: Plant, bus, faults: CanFaults | None = None, catalogue=None,
                 heartbeat_period: float = 0.1, on_cycle=None, canopen: CanopenConfig | None = None,
                 profile: str = "native", crane=None):
        self.plant, self.bus = plant, bus
        self.io = FrameIO(bus)
        self.cat = catalogue or load_catalogue()
        self.faults = faults or CanFaults()
        self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([plant.p.seed, 0xCA])))
        self.heartbeat_period = heartbeat_period     # the bare layer's; CiA 301 nodes use their 0x1017
        self.on_cycle = on_cycle
        self.pending: dict[str, Setpoint] = {}
        self.enable = False
        self.fault_reset_edge = False
        self._last_reset = False
        self.brake_release = True
        self.delayed: deque = deque()
        self.rx_rejected: dict[str, int] = {}
        self.sent = 0
        self.received = 0
        self._last_hb = None
        self.last_sync: int | None = None   # the latest SYNC counter seen; None: none yet
        self.drives = tuple(plant.drive_logic)
        self._ranges: dict[str, tuple] = {}
        self.profile = profile
        self.c402: dict[str, Cia402Drive] = {}
        if profile == "cia402":
            self._setup_cia402(crane)
        elif profile != "native":
            raise ValueError(f"profile {profile!r}: allowed native, cia402")
        # None: the bare frame layer, as before (direct users: the offline loop, the plant-speed
        # bench); the plant process (cli.py) passes the scenario's [canopen], on by default
        self.nodes = None if canopen is None else self._node_layer(canopen)
        self._attach_cia402()
        self._last_cycle_wall = time.monotonic()

    # -- CiA 402 profile (cia402.py; frames of cranecan.profile "cia402") --------------------------------
    def _setup_cia402(self, crane) -> None:
        """The drives as CiA 402 drives; crane: the craneconfig.CraneConfig of the plant's machine
        (its [*_drive] sections: the torque scale), default config/crane.ini."""
        import craneconfig
        from cranecan import profile as bus_profile
        if crane is None:
            from .params import DEFAULT_CONFIG
            crane = craneconfig.load_crane(DEFAULT_CONFIG, machine="bridge" if "trolley" in self.drives else "harbour")
        scales = torque_scales(crane)
        db = bus_profile.load("cia402")
        for name in self.drives:
            if name != "hoist" and name not in scales:
                raise ValueError(f"profile cia402: no torque scale for the {name} drive in {crane.path}")
            self.c402[name] = Cia402Drive(name, None if name == "hoist" else scales[name])
        self._rx402, self._tx402 = {}, {}
        for m in db.messages:
            if "402" not in m.name:
                continue
            drive = {v: k for k, v in NODE.items()}[m.name.split("402")[0]]
            if drive not in self.drives:
                continue
            objs = [(s.name, int(s.dbc.attributes["CiAObject"].value, 16)) for s in m.signals]
            if m.senders[0] == "CTRL":
                self._rx402[m.frame_id] = (drive, m, objs)
            else:
                self._tx402[m.name] = (drive, m, objs)
        self._units = {"trolley": (1e-6, 1e-6), "jib": (1e-7, 1e-6), "lever": (1e-7, 1e-6), "hoist": (1e-6, 1e-6)}
        for name, (drive, m, objs) in self._tx402.items():
            if name.endswith("Motion"):
                sp, sv = (sg.scale for sg in m.signals)
                assert (sp, sv) == self._units[drive], f"{name}: position / velocity unit differs from the DBC's"

    def _attach_cia402(self) -> None:
        """python canopen's SDO server reads and writes the CiA 402 drives' objects."""
        if self.nodes is None:
            return
        for name, drive in self.c402.items():
            local = self.nodes.by_name[name].local

            def rd(index, subindex, od, _d=drive):
                return _d.objects.get(index) if 0x6000 <= index < 0x7000 and index != 0x6041 else \
                    (_d.statusword if index == 0x6041 else None)

            def wr(index, subindex, od, data, _d=drive):
                if 0x6000 <= index < 0x7000:
                    _d.write(index, od.decode_raw(data))
            local.add_read_callback(rd)
            local.add_write_callback(wr)

    def _receive_cia402(self, arb: int, data: bytes) -> bool:
        """A control RPDO of a CiA 402 drive (True: it was one)."""
        entry = self._rx402.get(arb)
        if entry is None:
            return False
        drive, m, objs = entry
        if len(data) != m.length:
            self.rx_rejected["wrong_dlc"] = self.rx_rejected.get("wrong_dlc", 0) + 1
            self.c402[drive].receive({}, valid=False)
            return True
        raw = m.decode(data, decode_choices=False, scaling=False)
        values = {idx: int(raw[sname]) for sname, idx in objs}
        if 0x6040 in values:
            self.c402[drive].receive(values)
        else:
            self.c402[drive].objects.update(values)       # the hoist's velocity offset RPDO
        return True

    def _collect_cia402(self) -> dict[str, Setpoint | None]:
        fb = getattr(self, "_last_fb", None)
        hoist_speed = fb.drives["hoist"].speed if fb is not None else 0.0
        return {name: d.step(self.plant.drive_logic[name].faulted, hoist_speed, self.plant.p.cycle)
                for name, d in self.c402.items()}

    def _frames_cia402(self, fb: Feedback) -> list:
        s, dr = fb.sensors, fb.drives
        pos = {"trolley": "trolley_position", "jib": "jib_angle", "lever": "lever_angle", "hoist": "rope_length"}
        frames = []
        for name, d in self.c402.items():
            f = dr[name]
            pu, vu = self._units[name]
            d.actual(s[pos[name]], f.speed, f.actual, bool(f.status & ST_LIMIT), error_code(f.status), pu, vu)
        status_due = fb.cycle % STATUS_EVERY_SYNC == 0
        for mname, (drive, m, objs) in self._tx402.items():
            if mname.endswith("Status") and not status_due:
                continue
            d = self.c402[drive]
            raw = {sname: (d.statusword if idx == 0x6041 else d.objects[idx]) for sname, idx in objs}
            for sg in m.signals:     # a value beyond the DBC range is sent at its edge (a sensor saturates)
                lo, hi = round(sg.minimum / sg.scale), round(sg.maximum / sg.scale)
                raw[sg.name] = min(max(raw[sg.name], lo), hi)
            frames.append((m.frame_id, m.encode(raw, scaling=False, strict=False)))
        return frames

    # -- CiA 301 node layer (canopen_node.py) ----------------------------------------------------------
    def _node_layer(self, cfg: CanopenConfig) -> NodeLayer | None:
        """The machine's nodes: its drives and the rope sensor, ids from the DBC's heartbeats."""
        if not cfg.enabled:
            return None
        if self.profile == "cia402" and Path(cfg.eds_dir) == EDS_DIR:
            cfg = dataclasses.replace(cfg, eds_dir=EDS_DIR / "cia402")   # the CiA 402 objects and maps
        names = [*self.drives, "ropesens"]
        ids = {self.cat.encode(f"Heartbeat{NODE.get(n, 'RopeSens')}", {"NmtState": 0})[0] - HEARTBEAT_BASE: n
               for n in names}
        return NodeLayer(ids, self._send_now, cfg)

    def _send_now(self, arb: int, data: bytes) -> None:
        """Acyclic frames (SDO replies, boot-ups after a reset): at once, outside the delay queue."""
        f = self.faults
        if f.stop_responding_at is not None and self.plant.t >= f.stop_responding_at:
            return
        self.io.send(arb, data)
        self.sent += 1

    def _boot(self) -> None:
        if self.nodes is not None:
            for arb, data in self.nodes.take_pending():
                self._send_now(arb, data)

    def _idle(self) -> None:
        if self.nodes is not None:
            now = time.monotonic()
            for arb, data in self.nodes.idle_heartbeats(now, now - self._last_cycle_wall):
                self._send_now(arb, data)

    # -- receive -----------------------------------------------------------------------------
    def handle(self, msg) -> bool:
        """Process one received python-can message; returns True for a SYNC."""
        return self._handle(msg.arbitration_id, bytes(msg.data))

    def _handle(self, arb: int, data: bytes) -> bool:
        self.received += 1
        if arb == 0x080:
            if len(data) >= 1 and 1 <= data[0] <= SYNC_COUNTER_MAX:
                self.last_sync = data[0]      # the SYNC the next feedback answers (freshness)
            return True
        if self.nodes is not None and (self.nodes.handle(arb, data) or not self.nodes.pdo_ok(arb)):
            return False       # NMT / SDO, or a PDO to a node that is not operational (CiA 301)
        if self.c402 and self._receive_cia402(arb, data):
            return False
        d = self.cat.decode(arb, data)
        if d.name is None:
            return False
        if d.name == "Command":
            if d.ok:
                v = d.values
                self.enable = bool(v["Enable"]) and int(v["Mode"]) in (1, 2)
                reset = bool(v["FaultReset"])
                self.fault_reset_edge |= reset and not self._last_reset
                self._last_reset = reset
                self.brake_release = bool(v["BrakeRelease"])
                # the grab opens in DISCHARGE and closes on the cargo in the vessel-side handover
                self.plant.set_runtime_phase(int(v["Phase"]))
            return False
        if d.name in SETPOINT_MSGS:
            drive, sig = SETPOINT_MSGS[d.name]
            if drive not in self.drives:
                return False
            if not d.ok:
                self.rx_rejected[d.reason] = self.rx_rejected.get(d.reason, 0) + 1
                self.pending[drive] = Setpoint(0.0, valid=False)
                return False
            v = d.values
            if drive == "hoist":
                self.pending[drive] = Setpoint(v["Length"], speed=v["Speed"], mode=int(v["Mode"]))
            else:
                self.pending[drive] = Setpoint(v[sig])
        return False

    def collect_setpoints(self) -> dict[str, Setpoint | None]:
        if self.c402:
            return self._collect_cia402()
        out = {}
        for name in self.drives:
            sp = self.pending.get(name)
            if sp is not None and sp.valid:
                mode = sp.mode if self.brake_release else 0
                sp = Setpoint(sp.value, sp.speed, mode, self.enable, self.fault_reset_edge, True)
            out[name] = sp
        self.pending.clear()
        self.fault_reset_edge = False
        return out

    # -- one cycle -----------------------------------------------------------------------------
    def cycle(self) -> Feedback:
        fb = self.plant.step(self.collect_setpoints())
        self._last_fb = fb
        self.send_feedback(fb)
        if self.on_cycle is not None:
            self.on_cycle(self.plant)
        return fb

    def feedback_frames(self, fb: Feedback):
        frames = []
        s, dr = fb.sensors, fb.drives
        if "load_cell" in s:
            # first, so a lock-step receiver has it before the last axis feedback completes the set;
            # with [sensors.load_cell] enabled = false there is no load cell, and no frame (the runtime's
            # [can] load_cell = off does not expect one; = required reports it silent)
            frames.append(("RopeLoad", {"Valid": 1, "Force": s["load_cell"]}))
        if "trolley" in dr:
            frames.append(("TrolleyFeedback", {"Position": s["trolley_position"], "Velocity": dr["trolley"].speed}))
        if "jib" in dr:
            frames.append(("SlewFeedback", {"Angle": s["jib_angle"], "Rate": dr["jib"].speed}))
            frames.append(("LuffFeedback", {"Angle": s["lever_angle"], "Rate": dr["lever"].speed}))
        if not self.c402:
            frames.append(("HoistFeedback", {"Length": s["rope_length"], "Speed": dr["hoist"].speed}))
        frames.append(("RopeAngle", {"Valid": 1, "AngleX": s["rope_angle"], "AngleY": 0.0}))
        if self.c402:
            return [f for f in frames if not f[0].endswith("Feedback")]   # the drives: _frames_cia402
        for name, f in dr.items():
            frames.append((f"{NODE[name]}Status", {"StatusWord": cia402_statusword(f.status),
                                                   "ModeDisplay": MODE_CSV if name == "hoist" else MODE_CST,
                                                   "ErrorCode": error_code(f.status)}))
        return frames

    def _encode(self, name, values):
        ranges = self._ranges.get(name)
        if ranges is None:
            ranges = self._ranges[name] = tuple(
                (s.name, -math.inf if s.minimum is None else s.minimum, math.inf if s.maximum is None else s.maximum)
                for s in self.cat.message(name).signals)
        clipped = {}
        for sname, lo, hi in ranges:  # a physical value outside the DBC range is sent at the range
            if sname in values:       # edge (a real sensor saturates); the true value is in the trace
                clipped[sname] = min(max(values[sname], lo), hi)
        return self.cat.encode(name, clipped)

    def send_feedback(self, fb: Feedback):
        t = fb.t
        f = self.faults
        if f.stop_responding_at is not None and t >= f.stop_responding_at:
            return
        out = self.nodes.take_pending() if self.nodes is not None else []
        # without drop/corrupt faults the draw decides nothing (and the generator serves nothing
        # else), so it is skipped: a numpy call per frame is expensive inside the TCG VM
        frame_faults = f.drop_probability > 0.0 or f.corrupt_probability > 0.0
        if self.last_sync is not None:
            # freshness (docs/CAN.md): the feedback's alive counter echoes the latest SYNC seen, the
            # one this cycle answers in lock-step; in free-run the plant's clock may have run a cycle
            # without a new SYNC (a repeat) or past one (a gap); before the first SYNC: the plain counter
            self.cat.answer_sync(self.last_sync)
        encoded = [self._encode(name, values) for name, values in self.feedback_frames(fb)]
        if self.c402:
            encoded += self._frames_cia402(fb)
        for arb, data in encoded:
            if self.nodes is not None and not self.nodes.pdo_ok(arb):
                continue       # CiA 301: no PDO outside operational, none while not valid (bit 31)
            r = self.rng.random() if frame_faults else 1.0
            if r < f.drop_probability:
                continue
            if r < f.drop_probability + f.corrupt_probability:
                b = bytearray(data)
                bit = int(self.rng.integers(8, 8 * len(b)))
                b[bit // 8] ^= 1 << (bit % 8)
                data = bytes(b)
            out.append((arb, data))
        if self.nodes is not None:
            for name, d in fb.drives.items():
                out += self.nodes.by_name[name].error(error_code(d.status))
            out += self.nodes.heartbeats(t)
        elif self._last_hb is None or t - self._last_hb >= self.heartbeat_period - 1e-9:
            self._last_hb = t
            for name in self.drives:
                out.append(self.cat.encode(f"Heartbeat{NODE[name]}", {"NmtState": NMT_OPERATIONAL}))
            out.append(self.cat.encode("HeartbeatRopeSens", {"NmtState": NMT_OPERATIONAL}))
        self.delayed.append(out)
        while len(self.delayed) > f.delay_cycles:
            for arb, data in self.delayed.popleft():
                self.io.send(arb, data)
                self.sent += 1

    # -- loops -----------------------------------------------------------------------------------
    def run_lockstep(self, stop: threading.Event, max_cycles: int | None = None, poll: float = 0.05):
        """Advance exactly one cycle per SYNC until ``stop`` is set (or max_cycles)."""
        n = 0
        self._boot()
        if self.nodes is not None:
            poll = min(poll, 0.01)         # the idle heartbeat's resolution
        self._last_cycle_wall = time.monotonic()
        while not stop.is_set() and (max_cycles is None or n < max_cycles):
            frame = self.io.recv(poll)
            if frame is None:
                self._idle()
                continue
            if self._handle(*frame):
                self.cycle()
                self._last_cycle_wall = time.monotonic()
                n += 1
            elif self.nodes is not None:
                self._idle()
        return n

    def run_freerun(self, stop: threading.Event, duration: float | None = None):
        """Real time on the plant's own clock: one cycle per ``cycle`` seconds."""
        period = self.plant.p.cycle
        self._boot()
        t_next = time.monotonic() + period
        n = 0
        while not stop.is_set() and (duration is None or self.plant.t < duration - 1e-12):
            while True:
                timeout = t_next - time.monotonic()
                if timeout <= 0:
                    break
                frame = self.io.recv(timeout)
                if frame is not None:
                    self._handle(*frame)
            self.cycle()
            n += 1
            t_next += period
        return n
