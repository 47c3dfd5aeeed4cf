"""Closed loop without a CAN kernel, for tuning the control law on any host (not the bench).

    .venv/bin/python -m cranebench.offline_loop --build build [--machine bridge] [--feedback on]
        [--period 0.02] [--substeps 2] [--cycles 1] [--scenario FILE] [--plant-arg=--payload-mass=15000]
        [--ini control.hold_time=3]
(``crane-scenario run FILE --out DIR`` runs a scenario file over this path.)

The runtime side is build/bin/crane-offline-loop: the same crane_program + crane_canmap code as
crane-runtime, over the in-memory CAN port, one scan per request on a pipe. The plant side is
sim_plant's Plant and CanAdapter (the same frames, E2E and quantisation as over vcan), in the same
lock-step order as the bench: runtime scan k -> setpoints + SYNC -> plant cycle -> feedback -> scan
k+1. The run description, command script and metrics are cranebench.closed_loop's and
cranebench.analysis's, so a result here is comparable with a bench run of the same spec.
What it leaves out: the kernel, the executive's timing and LCM.
"""
from __future__ import annotations

import argparse
import json
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import analysis, closed_loop, runini
from .paths import ROOT

REC = struct.Struct("<IIII8sd")
STATE = struct.Struct("<III14d")
CMD = {"start": 1, "reset": 2, "stop": 3}
STATE_KEYS = ("force", "m_a", "m_b", "hoist_length", "hoist_speed", "correction", "ref_x", "ref_z",
              "ref_psi", "meas_x", "meas_z", "t_phase", "load_mass", "load_mass_valid")


class PipeBus:
    """The plant's side of the pipe: python-can's send() collects frames for the next scan."""

    def __init__(self):
        self.out = []

    def send(self, msg):
        self.out.append((msg.arbitration_id, bytes(msg.data)))


def parse_commands(path: Path) -> dict[int, tuple]:
    cmds = {}
    for line in path.read_text().splitlines():
        f = line.split()
        if not f:
            continue
        k = int(f[0])
        if f[1] == "start":
            cmds[k] = (CMD["start"], int(f[4]), float(f[2]), float(f[3]))
        else:
            cmds[k] = (CMD[f[1]], 0, 0.0, 0.0)
    return cmds


def _candump_line(k: int, period: float, channel: str, arb: int, data: bytes) -> str:
    """One frame in candump -L format, stamped with the virtual time of scan k."""
    us = int(round(k * period * 1e6))
    return f"({us // 1000000:010d}.{us % 1000000:06d}) {channel} {arb:03X}#{data.hex().upper()}\n"


def run_offline(run: dict, build: Path) -> dict:
    """Runs one closed_loop.make_run spec; writes its trace like the bench; returns telemetry. With
    run["candump"] set, the frames the pipe carries (both ways) go there in candump -L format."""
    import can
    from sim_plant.can_io import CanAdapter
    from sim_plant.cli import build_parser
    from sim_plant.params import default_params
    from sim_plant.plant import Plant
    from sim_plant.scenario import check_resolvable, default_scenario, load_scenario
    from sim_plant.trace import Trace

    args = build_parser().parse_args(["--machine", run["machine"], *run["plant_args"]])
    params = default_params(args.machine, args.config)
    scn = load_scenario(args.scenario, params) if args.scenario else default_scenario(params)
    p = scn.params
    for name in ("seed", "cycle", "substeps", "payload_mass", "rope_length_error"):
        v = getattr(args, name)
        if v is not None:
            setattr(p, name, v)
    check_resolvable(p, "plant")
    plant = Plant(p, scn.disturbances, scn.initial)
    bus = PipeBus()
    trace = Trace()
    trace.add(plant.true_state())
    import craneconfig
    rcfg = craneconfig.load_runtime(run["ini"])    # [can] profile: the plant's drives speak the runtime's profile
    adapter = CanAdapter(plant, bus, scn.disturbances.can, on_cycle=lambda pl: trace.add(pl.true_state()),
                         profile=rcfg.can.profile, crane=rcfg.crane)
    cmds = parse_commands(Path(run["commands"]))
    proc = subprocess.Popen([str(build / "bin" / "crane-offline-loop"), "--config", run["ini"]],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    tel = {k: [] for k in ("cycle", "phase", "cause", "detail", *STATE_KEYS, "rx_frames", "tx_frames")}
    dump = open(run["candump"], "w", encoding="utf-8") if run.get("candump") else None
    try:
        for k in range(run["cycles"]):
            buf = bytearray()
            tel["rx_frames"].append(len(bus.out))       # into the runtime in this scan
            for arb, data in bus.out:
                buf += REC.pack(1, arb, len(data), 0, data.ljust(8, b"\0"), 0.0)
                if dump:
                    dump.write(_candump_line(k, run["period"], run["channel"], arb, data))
            bus.out.clear()
            kind, ep, x0, z0 = cmds.get(k, (0, 0, 0.0, 0.0))
            buf += REC.pack(2, kind, ep, 0, struct.pack("<d", x0), z0)
            proc.stdin.write(buf)
            proc.stdin.flush()
            hdr = REC.unpack(proc.stdout.read(REC.size))
            frames = [REC.unpack(proc.stdout.read(REC.size)) for _ in range(hdr[1])]
            st = STATE.unpack(proc.stdout.read(STATE.size))
            tel["tx_frames"].append(hdr[1])
            tel["cycle"].append(k)
            tel["phase"].append(st[1])
            tel["cause"].append(st[2] & 0xFF)
            tel["detail"].append((st[2] >> 8) - 1)
            for name, v in zip(STATE_KEYS, st[3:]):
                tel[name].append(v)
            for _, arb, dlc, _, data, _ in frames:
                if dump:
                    dump.write(_candump_line(k, run["period"], run["channel"], arb, data[:dlc]))
                msg = can.Message(arbitration_id=arb, data=data[:dlc], is_extended_id=False)
                if adapter.handle(msg):
                    adapter.cycle()
    finally:
        if dump:
            dump.close()
        proc.stdin.close()
        proc.wait(timeout=10)
    trace.save(run["trace"])
    return {k: np.asarray(v) for k, v in tel.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--out", default=str(ROOT / "out" / "offline"))
    ap.add_argument("--machine", default="bridge", choices=("bridge", "harbour"))
    ap.add_argument("--feedback", default="on", choices=("on", "off"))
    ap.add_argument("--period", type=float, default=0.02)
    ap.add_argument("--substeps", type=int, default=2)
    ap.add_argument("--cycles", type=int, default=1)
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--plant-arg", action="append", default=[], help="extra sim_plant argument (repeat)")
    ap.add_argument("--ini", action="append", default=[],
                    help="runtime.ini override [SECTION.]KEY=VALUE, section default control (repeat); replaces the key")
    ap.add_argument("--hold", type=float, default=0.0)
    ap.add_argument("--name", default="offline")
    args = ap.parse_args(argv)
    out = Path(args.out)
    pa = list(args.plant_arg)
    if args.scenario:
        pa += ["--scenario", args.scenario]
    ini = {"control": {"feedback": args.feedback, "hold_time": "%g" % args.hold}}
    try:
        for sect, keys in runini.parse_key_values(args.ini).items():
            ini.setdefault(sect, {}).update(keys)
        run = closed_loop.make_run(args.name, args.machine, out, cycles=args.cycles, period=args.period,
                                   substeps=args.substeps, ini=ini, plant_args=tuple(pa), hold=args.hold)
    except (runini.IniError, ValueError) as e:
        print(f"offline_loop: {e}", file=sys.stderr)
        return 2
    tel = run_offline(run, Path(args.build).resolve())
    tr = dict(np.load(run["trace"]))
    np.savez(out / f"{args.name}_telemetry.npz", **tel)
    ph = analysis.phase_metrics(run, tr, tel=tel)
    last = int(tel["phase"][-1])
    print(json.dumps({"final_phase": last, "cause": int(tel["cause"][-1]),
                      "max_abs_correction_N": float(np.max(np.abs(tel["correction"]))),
                      "phases": ph}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
