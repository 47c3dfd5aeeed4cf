"""Fault-injecting CAN gateway between two real vcan interfaces (python-can), for the fault matrix.

    runtime --- A (vcan1) --- gateway --- B (vcan0) --- plant / peer

Everything the runtime sends on A goes to B unchanged; what the plant answers on B goes to A, unless a
rule says otherwise. Rules are keyed on the SYNC index: a frame from B that arrives after the
gateway has forwarded SYNC number i (0-based) answers SYNC i, the runtime reads it in cycle i + 1.

  --loss P:A              from SYNC A on, drop every frame from B with probability P (seeded: --seed)
  --corrupt MSG:A:B       flip one payload bit (byte 2, not the CRC or counter byte) of MSG
  --replay MSG:A:B:K      send MSG's frame from K cycles earlier instead of the current one
  --delay D:A             from SYNC A on, hold every frame from B until D more SYNCs have passed
  --error-frames A:B:N    after SYNCs A..B-1, N error-passive error frames on A (controller + protocol)
  --bus-off A:S           after SYNC A, a bus-off error frame on A; after S s of silence on A, a
                          'restarted' error frame (what the kernel reports after restart-ms)
  --cut-at A              after forwarding SYNC A, print 'cut A' and forward nothing more (the test
                          kills the runtime then: the plant's last frames from it are those of cycle A)

At exit (SIGTERM, or --idle seconds without traffic after the first SYNC) it writes a JSON log:
every rule action with its SYNC index, and the counts of forwarded frames.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import select
import signal
import sys
import time

import can

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
from cranecan.catalogue import Catalogue  # noqa: E402  (installed: pyproject.toml)

SYNC_ID = 0x080
CAN_ERR_CRTL, CAN_ERR_PROT, CAN_ERR_BUSOFF, CAN_ERR_RESTARTED = 0x004, 0x008, 0x040, 0x100
CAN_ERR_CRTL_RX_PASSIVE = 0x10


def rng_span(s: str) -> tuple[str, int, int]:
    name, a, b = s.rsplit(":", 2)
    return name, int(a), int(b)


def main(argv=None, cat=None) -> int:
    """argv: as on the command line; cat: an unused Catalogue to start from (a forked test
    process passes its own, so the DBC is not parsed again)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--a", default="vcan1", help="the runtime's interface")
    ap.add_argument("--b", default="vcan0", help="the plant's interface")
    ap.add_argument("--log", required=True)
    ap.add_argument("--idle", type=float, default=5.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--loss", default=(0.0, 0), type=lambda s: (float(s.split(":")[0]), int(s.split(":")[1])))
    ap.add_argument("--corrupt", action="append", default=[], type=rng_span)
    ap.add_argument("--replay", action="append", default=[],
                    type=lambda s: (lambda p: (p[0], int(p[1]), int(p[2]), int(p[3])))(s.split(":")))
    ap.add_argument("--delay", default=None, type=lambda s: tuple(int(v) for v in s.split(":")))
    ap.add_argument("--error-frames", default=None, type=lambda s: tuple(int(v) for v in s.split(":")))
    ap.add_argument("--bus-off", default=None, type=lambda s: (int(s.split(":")[0]), float(s.split(":")[1])))
    ap.add_argument("--cut-at", default=None, type=int)
    a = ap.parse_args(argv)

    cat = cat if cat is not None else Catalogue()
    names = {m.frame_id: m.name for m in cat.db.messages}
    bus_a = can.Bus(interface="socketcan", channel=a.a)
    bus_b = can.Bus(interface="socketcan", channel=a.b)
    rnd = random.Random(a.seed)
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__("now", True))
    print("ready", flush=True)

    syncs = 0                    # SYNCs forwarded A -> B; frames from B answer SYNC syncs - 1
    actions: list[list] = []     # [sync index, message, action]
    history: dict[int, dict[int, bytes]] = {}   # id -> {sync index: payload} for replays
    held: list[tuple[int, can.Message]] = []    # (release at this SYNC count, frame) for delays
    fwd = {"a_to_b": 0, "b_to_a": 0}
    last_rx = time.monotonic()
    bus_off_at = None
    cut = False

    def hit(rules, name, i):
        return any(n == name and lo <= i < hi for n, lo, hi in rules)

    def err_frame(cls, d1=0):
        bus_a.send(can.Message(arbitration_id=cls, is_error_frame=True, is_extended_id=False,
                               data=[0, d1, 0, 0, 0, 0, 0, 0]))

    def to_a(msg):
        bus_a.send(can.Message(arbitration_id=msg.arbitration_id, data=bytes(msg.data), is_extended_id=False))
        fwd["b_to_a"] += 1

    while not stop["now"]:
        r, _, _ = select.select([bus_a, bus_b], [], [], 0.05)
        now = time.monotonic()
        if not r:
            if bus_off_at is not None and now - last_rx > a.bus_off[1]:
                err_frame(CAN_ERR_RESTARTED)
                actions.append([syncs - 1, "-", "restarted"])
                bus_off_at = None
            if syncs > 0 and now - last_rx > a.idle:
                break
            continue
        if bus_a in r:
            msg = bus_a.recv(0)
            if msg is not None and not msg.is_error_frame and not cut:
                last_rx = now
                bus_b.send(can.Message(arbitration_id=msg.arbitration_id, data=bytes(msg.data),
                                       is_extended_id=False))
                fwd["a_to_b"] += 1
                if msg.arbitration_id == SYNC_ID:
                    i = syncs
                    syncs += 1
                    # delayed frames due at this SYNC go out before its answers can
                    due = [m for t, m in held if t <= syncs]
                    held = [(t, m) for t, m in held if t > syncs]
                    for m in due:
                        to_a(m)
                    if a.error_frames and a.error_frames[0] <= i < a.error_frames[1]:
                        for _ in range(a.error_frames[2]):
                            err_frame(CAN_ERR_CRTL | CAN_ERR_PROT, CAN_ERR_CRTL_RX_PASSIVE)
                        actions.append([i, "-", f"error_frames {a.error_frames[2]}"])
                    if a.bus_off and i == a.bus_off[0]:
                        err_frame(CAN_ERR_BUSOFF)
                        actions.append([i, "-", "bus_off"])
                        bus_off_at = now
                    if a.cut_at is not None and i == a.cut_at:
                        print(f"cut {i}", flush=True)
                        actions.append([i, "-", "cut"])
                        cut = True
        if bus_b in r:
            msg = bus_b.recv(0)
            if msg is None or msg.is_error_frame:
                continue
            last_rx = now
            if cut:
                continue
            i = syncs - 1
            name = names.get(msg.arbitration_id, hex(msg.arbitration_id))
            history.setdefault(msg.arbitration_id, {})[i] = bytes(msg.data)
            if a.loss[0] > 0.0 and i >= a.loss[1] and rnd.random() < a.loss[0]:
                actions.append([i, name, "loss"])
                continue
            if hit(a.corrupt, name, i):
                data = bytearray(msg.data)
                data[2] ^= 0x10
                msg = can.Message(arbitration_id=msg.arbitration_id, data=bytes(data), is_extended_id=False)
                actions.append([i, name, "corrupt"])
            for n, lo, hi, k in a.replay:
                old = history[msg.arbitration_id].get(i - k)
                if n == name and lo <= i < hi and old is not None:
                    msg = can.Message(arbitration_id=msg.arbitration_id, data=old, is_extended_id=False)
                    actions.append([i, name, f"replay {i - k}"])
            if a.delay and i >= a.delay[1]:
                held.append((syncs + a.delay[0], msg))
                actions.append([i, name, "delay"])
                continue
            to_a(msg)
    bus_a.shutdown()
    bus_b.shutdown()
    tmp = a.log + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"syncs": syncs, "actions": actions, **fwd}, f)
    os.replace(tmp, a.log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
