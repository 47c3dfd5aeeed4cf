"""Scripted python-can peer for the runtime's vcan integration tests (lock-step, SYNC-driven).

It plays the unloading bridge's drives and rope sensor: on each SYNC it applies the setpoints
received since the previous SYNC and answers with TrolleyFeedback, HoistFeedback, RopeAngle,
TrolleyStatus, HoistStatus (and heartbeats every 10 SYNCs), E2E-protected via can/python/cranecan.

Trolley model: the centre of mass of trolley + payload, (m1 + m) x'' = F_d, which is exact for the
horizontal motion (F_d is the only external horizontal force), so at rest it equals the trolley
position. Hoist: follows the length setpoint (mode 1), integrates the speed (mode 2), holds (0).

Faults (SYNC index ranges, half-open): --drop MSG:A:B, --corrupt MSG:A:B, --fault-status A:B;
--mute-from K: from SYNC K on the peer answers nothing at all (feedback, status, heartbeat): the plant
stops responding. --payload-mass: the true grab mass when it differs from the configured one.
At exit it writes a JSON log: one record per SYNC with what the runtime sent before it.
"""
from __future__ import annotations

import argparse
import configparser
import json
import os
import signal
import sys
import time

import can

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
from cranecan.catalogue import Catalogue  # noqa: E402  (installed: pyproject.toml)


def span(s):
    name, a, b = s.rsplit(":", 2)
    return name, int(a), int(b)


def main(argv=None, cat=None) -> int:
    """argv: as on the command line; cat: an unused Catalogue to start from (a forked test
    process passes its own, so the DBC is not parsed again)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--channel", default="vcan0")
    ap.add_argument("--log", required=True)
    ap.add_argument("--crane", default=os.path.join(ROOT, "config", "crane.ini"))
    ap.add_argument("--empty-mass", type=float, default=5000.0)
    ap.add_argument("--x0", type=float, default=0.0)
    ap.add_argument("--idle", type=float, default=5.0, help="exit after this long without a SYNC [s]")
    ap.add_argument("--period", type=float, default=0.01)
    ap.add_argument("--drop", action="append", default=[], type=span)
    ap.add_argument("--corrupt", action="append", default=[], type=span)
    ap.add_argument("--fault-status", action="append", default=[], type=lambda s: span("x:" + s))
    ap.add_argument("--mute-from", type=int, default=None)
    ap.add_argument("--payload-mass", type=float, default=None, help="true full grab mass [kg]")
    a = ap.parse_args(argv)

    ini = configparser.ConfigParser(inline_comment_prefixes=(";",))
    ini.read(a.crane)
    m1 = float(ini["bridge"]["m1"])
    m_full = float(ini["bridge"]["m"]) if a.payload_mass is None else a.payload_mass
    zt = float(ini["bridge"]["zt"])

    cat = cat if cat is not None else Catalogue()
    bus = can.Bus(interface="socketcan", channel=a.channel,
                  can_filters=[{"can_id": 0x080, "can_mask": 0x7FF}, {"can_id": 0x181, "can_mask": 0x7FF},
                               {"can_id": 0x200, "can_mask": 0x7F8}, {"can_id": 0x701, "can_mask": 0x7FF}])
    print("ready", flush=True)
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__("now", True))

    x, v = a.x0, 0.0            # trolley + payload centre of mass
    length, lspeed = zt, 0.0    # rope: payload at z = 0
    cur = {"force": 0.0, "hmode": 0, "hlen": zt, "hspeed": 0.0, "mode": 0, "phase": 0, "enable": False,
           "brake": False, "reset": False, "tick": -1}
    bad = 0
    frames = 0
    records = []
    n_sync = 0
    last_sync = time.monotonic()
    t_start = time.monotonic()

    def in_span(lst, name, i):
        return any(n == name and lo <= i < hi for n, lo, hi in lst)

    def send(name, values, corrupt=False):
        arb, data = cat.encode(name, values)
        if corrupt:
            data = bytearray(data)
            data[7] ^= 0x01
            data = bytes(data)
        bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))

    while not stop["now"]:
        msg = bus.recv(timeout=0.2)
        now = time.monotonic()
        if msg is None:
            if (n_sync > 0 and now - last_sync > a.idle) or now - t_start > 170.0:
                break
            continue
        frames += 1
        d = cat.decode(msg.arbitration_id, bytes(msg.data))
        if not d.ok:
            bad += 1
            continue
        if d.name == "Command":
            cur.update(mode=int(d.values["Mode"]), phase=int(d.values["Phase"]), enable=bool(d.values["Enable"]),
                       brake=bool(d.values["BrakeRelease"]), reset=bool(d.values["FaultReset"]),
                       tick=int(d.values["Tick"]))
        elif d.name == "TrolleySetpoint":
            cur["force"] = d.values["Force"]
        elif d.name == "HoistSetpoint":
            cur.update(hmode=int(d.values["Mode"]), hlen=d.values["Length"], hspeed=d.values["Speed"])
        elif d.name == "Sync":
            i = n_sync
            records.append(dict(i=i, sync=int(d.values["SyncCounter"]), bad=bad, frames=frames, x=x, **cur))
            bad = 0
            frames = 0
            n_sync += 1
            last_sync = now
            # apply this cycle's setpoints for one period
            dt = a.period
            m = a.empty_mass if cur["phase"] in (2, 3, 4) else m_full
            acc = cur["force"] / (m1 + m) if cur["enable"] else 0.0
            if not cur["enable"]:
                v = 0.0
            x += v * dt + 0.5 * acc * dt * dt
            v += acc * dt
            if cur["hmode"] == 1 and cur["enable"]:
                lspeed = cur["hspeed"]
                length = cur["hlen"]
            elif cur["hmode"] == 2 and cur["enable"]:
                lspeed = cur["hspeed"]
                length += lspeed * dt
            else:
                lspeed = 0.0
            if a.mute_from is not None and i >= a.mute_from:
                continue
            cat.answer_sync(int(d.values["SyncCounter"]))   # freshness: the feedback echoes this SYNC
            fault = in_span(a.fault_status, "x", i)
            if not in_span(a.drop, "TrolleyFeedback", i):
                send("TrolleyFeedback", {"Position": round(x, 6), "Velocity": round(v, 6)},
                     in_span(a.corrupt, "TrolleyFeedback", i))
            if not in_span(a.drop, "HoistFeedback", i):
                send("HoistFeedback", {"Length": round(length, 6), "Speed": round(lspeed, 6)},
                     in_span(a.corrupt, "HoistFeedback", i))
            if not in_span(a.drop, "RopeAngle", i):
                send("RopeAngle", {"Valid": 1, "AngleX": 0.0, "AngleY": 0.0}, in_span(a.corrupt, "RopeAngle", i))
            for node in ("Trolley", "Hoist"):
                send(f"{node}Status", {"StatusWord": 0x0208 if fault else 0x0237, "ModeDisplay": 10,
                                        "ErrorCode": 0x5000 if fault else 0})
            if i % 10 == 0:
                for node in ("Trolley", "Hoist", "RopeSens"):
                    send(f"Heartbeat{node}", {"NmtState": 5})
    bus.shutdown()
    tmp = a.log + ".tmp"
    with open(tmp, "w") as f:
        json.dump(records, f)
    os.replace(tmp, a.log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
