#!/usr/bin/env python3
"""CAN bus-load budget of the crane catalogue (can/crane.dbc).

Frame length of a classic CAN data frame with n data bytes, worst-case bit
stuffing (Davis, Burns, Bril, Lukkien 2007, "CAN schedulability analysis:
refuted, revisited and revised", eq. 3):

    standard 11-bit ID:  C = 8n + 47 + floor((34 + 8n - 1) / 4)   (n=8: 135 bit)
    extended 29-bit ID:  C = 8n + 67 + floor((54 + 8n - 1) / 4)

47 = SOF, ID, RTR, IDE, r0, DLC, CRC, CRC delimiter, ACK slot + delimiter, EOF
and the 3-bit intermission; 34 + 8n of those bits are exposed to stuffing, one
stuff bit per 4 bits in the worst case (the first after 5).

Which frames run at the control cycle: every message whose DBC GenMsgCycleTime
equals the default 10 ms cycle (SYNC, command, setpoints, feedback, rope angle)
runs once per control cycle at the cycle frequency under study; the drive status
(50 ms) and heartbeats (100 ms) keep their DBC periods; EMCY is event-driven and
budgeted separately as a burst of one EMCY per node.

Profiles (runtime.ini [can] profile): native is can/crane.dbc; cia402 is its frame set with the
drive frames replaced by can/crane_cia402.dbc's CiA 402 PDOs (cranecan.profile, the one rule).

Usage: busload.py [--dbc PATH] [--profile native|cia402] [--markdown] [--check]
  --check: exit 1 unless every machine stays <= 30 % at 100 Hz, 500 kbit/s.
"""
from __future__ import annotations

import argparse
import os
import sys

import cantools

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DEFAULT_DBC = os.path.join(ROOT, "can", "crane.dbc")
DEFAULT_CYCLE_MS = 10
BUDGET = 0.30
RATES_HZ = (100, 250, 1000)
BITRATES = (500_000, 1_000_000)

# The nodes present on each machine's bus (DBC node names).
MACHINES = {
    "unloading bridge": {"CTRL", "TROLLEY", "HOIST", "ROPESENS"},
    "harbour crane": {"CTRL", "SLEW", "LUFF", "HOIST", "ROPESENS"},
}


def frame_bits(n_bytes: int, extended: bool = False, stuffing: bool = True) -> int:
    if extended:
        base, exposed = 67, 54
    else:
        base, exposed = 47, 34
    stuff = (exposed + 8 * n_bytes - 1) // 4 if stuffing else 0
    return 8 * n_bytes + base + stuff


def machine_messages(db, nodes: set[str]):
    """Messages sent on this machine: sender on the bus and, for the controller's
    setpoints, a receiving drive on the bus."""
    out = []
    for m in db.messages:
        if m.senders[0] not in nodes:
            continue
        receivers = set().union(*(s.receivers for s in m.signals)) if m.signals else set()
        if m.senders[0] == "CTRL" and receivers and not (receivers & nodes):
            continue
        out.append(m)
    return out


def load(db, nodes, rate_hz: float, bitrate: int, stuffing: bool = True) -> dict:
    cyc = per = 0.0
    emcy_bits = 0
    rows = []
    for m in machine_messages(db, nodes):
        bits = frame_bits(m.length, m.is_extended_frame, stuffing)
        if m.name.startswith("Emcy"):
            emcy_bits += bits
            continue
        if m.cycle_time == DEFAULT_CYCLE_MS:
            bps = bits * rate_hz
            cyc += bps
        else:
            bps = bits * 1000.0 / m.cycle_time
            per += bps
        rows.append((m.name, bits, bps))
    total = cyc + per
    return {"load": total / bitrate, "bps": total, "control_bps": cyc, "slow_bps": per,
            "emcy_burst_ms": 1000.0 * emcy_bits / bitrate, "rows": rows,
            "cycle_bits": cyc / rate_hz, "cycle_time_ms": 1000.0 * (cyc / rate_hz) / bitrate}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dbc", default=DEFAULT_DBC)
    ap.add_argument("--profile", default="native", choices=("native", "cia402"))
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    if a.profile == "native":
        db = cantools.database.load_file(a.dbc, strict=True)
    else:
        sys.path.insert(0, os.path.join(ROOT, "can", "python"))
        from cranecan import profile as bus_profile
        db = bus_profile.load(a.profile, dbc_path=a.dbc)
    ok = True
    if a.markdown:
        print("| machine | cycle | bitrate | frames/cycle | bits/cycle | load (worst-case stuffing) | load (no stuffing) |")
        print("|---|---|---|---|---|---|---|")
    for name, nodes in MACHINES.items():
        if not a.markdown:
            print(f"{name}:")
            for mname, bits, _ in load(db, nodes, 100, 500_000)["rows"]:
                print(f"    {mname:<18} {bits:4d} bit")
        for rate in RATES_HZ:
            for br in BITRATES:
                w = load(db, nodes, rate, br)
                n = load(db, nodes, rate, br, stuffing=False)
                frames = sum(1 for m in machine_messages(db, nodes)
                             if m.cycle_time == DEFAULT_CYCLE_MS)
                default = (rate == 100 and br == 500_000)
                flag = ""
                if w["load"] > 1.0:
                    flag = " (infeasible)"
                elif default and w["load"] > BUDGET:
                    flag, ok = " (default: OVER the 30 % budget)", False
                elif default:
                    flag = " (default: within the 30 % budget)"
                elif w["load"] > BUDGET:
                    flag = " (over 30 %)"
                if a.markdown:
                    print(f"| {name} | {rate} Hz | {br // 1000} kbit/s | {frames} | {w['cycle_bits']:.0f} | "
                          f"{100 * w['load']:.1f} %{flag} | {100 * n['load']:.1f} % |")
                else:
                    print(f"  {rate:5d} Hz @ {br // 1000:4d} kbit/s: {100 * w['load']:6.1f} % worst case, "
                          f"{100 * n['load']:5.1f} % unstuffed; control frames {w['cycle_time_ms']:.3f} ms "
                          f"of each cycle{flag}")
        if not a.markdown:
            b = load(db, nodes, 100, 500_000)
            print(f"  EMCY burst (one per node): {b['emcy_burst_ms']:.3f} ms at 500 kbit/s")
    if a.check and not ok:
        print("bus load over budget at the default cycle and bitrate", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
