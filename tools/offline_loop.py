#!/usr/bin/env python3
"""Closed loop without a CAN kernel, for tuning the control law on any host (not the bench).

    .venv/bin/python tools/offline_loop.py --build build [--machine bridge] [--feedback on]
        [--period 0.02] [--substeps 2] [--cycles 1] [--scenario FILE] [--plant-arg=--payload-mass=15000]

The runtime side is build/bin/crane-offline-loop: the same crane_program + crane_canmap code as
crane-runtime, over the in-memory CAN port, one scan per request on a pipe. The plant side is
sim_plant's Plant and CanAdapter (the same frames, E2E and quantisation as over vcan), in the same
lock-step order as the bench: runtime scan k -> setpoints + SYNC -> plant cycle -> feedback -> scan
k+1. The run description, command script and metrics are tools/closed_loop.py's and
tools/bench_lib/analysis.py's, so a result here is comparable with a bench run of the same spec.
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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT))
import closed_loop  # noqa: E402
from bench_lib import analysis  # noqa: E402

REC = struct.Struct("<IIII8sd")
STATE = struct.Struct("<III12d")
CMD = {"start": 1, "reset": 2, "stop": 3}
STATE_KEYS = ("force", "m_a", "m_b", "hoist_length", "hoist_speed", "correction", "ref_x", "ref_z",
              "ref_psi", "meas_x", "meas_z", "t_phase")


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


def run_offline(run: dict, build: Path) -> dict:
    """Runs one closed_loop.make_run spec; writes its trace like the bench; returns telemetry."""
    import can
    from sim_plant.can_io import CanAdapter
    from sim_plant.cli import build_parser
    from sim_plant.params import default_params
    from sim_plant.plant import Plant
    from sim_plant.scenario import default_scenario, load_scenario
    from sim_plant.trace import Trace

    args = build_parser().parse_args(["--machine", run["machine"], *run["plant_args"]])
    params = default_params(args.machine, args.config)
    scn = load_scenario(args.scenario, params) if args.scenario else default_scenario(params)
    p = scn.params
    for name in ("seed", "cycle", "substeps", "payload_mass", "rope_length_error"):
        v = getattr(args, name)
        if v is not None:
            setattr(p, name, v)
    plant = Plant(p, scn.disturbances, scn.initial)
    bus = PipeBus()
    trace = Trace()
    trace.add(plant.true_state())
    adapter = CanAdapter(plant, bus, scn.disturbances.can, on_cycle=lambda pl: trace.add(pl.true_state()))
    cmds = parse_commands(Path(run["commands"]))
    proc = subprocess.Popen([str(build / "bin" / "crane-offline-loop"), "--config", run["ini"]],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    tel = {k: [] for k in ("cycle", "phase", "cause", "detail", *STATE_KEYS)}
    try:
        for k in range(run["cycles"]):
            buf = bytearray()
            for arb, data in bus.out:
                buf += REC.pack(1, arb, len(data), 0, data.ljust(8, b"\0"), 0.0)
            bus.out.clear()
            kind, ep, x0, z0 = cmds.get(k, (0, 0, 0.0, 0.0))
            buf += REC.pack(2, kind, ep, 0, struct.pack("<d", x0), z0)
            proc.stdin.write(buf)
            proc.stdin.flush()
            hdr = REC.unpack(proc.stdout.read(REC.size))
            frames = [REC.unpack(proc.stdout.read(REC.size)) for _ in range(hdr[1])]
            st = STATE.unpack(proc.stdout.read(STATE.size))
            tel["cycle"].append(k)
            tel["phase"].append(st[1])
            tel["cause"].append(st[2] & 0xFF)
            tel["detail"].append((st[2] >> 8) - 1)
            for name, v in zip(STATE_KEYS, st[3:]):
                tel[name].append(v)
            for _, arb, dlc, _, data, _ in frames:
                msg = can.Message(arbitration_id=arb, data=data[:dlc], is_extended_id=False)
                if adapter.handle(msg):
                    adapter.cycle()
    finally:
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
    ap.add_argument("--ini", action="append", default=[], help="extra runtime.ini line (repeat)")
    ap.add_argument("--hold", type=float, default=0.0)
    ap.add_argument("--name", default="offline")
    args = ap.parse_args(argv)
    out = Path(args.out)
    pa = list(args.plant_arg)
    if args.scenario:
        pa += ["--scenario", args.scenario]
    extra = "[control]\nfeedback = %s\nhold_time = %g\n%s\n" % (args.feedback, args.hold, "\n".join(args.ini))
    run = closed_loop.make_run(args.name, args.machine, out, cycles=args.cycles, period=args.period,
                               substeps=args.substeps, extra_ini=extra, plant_args=tuple(pa), hold=args.hold)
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
