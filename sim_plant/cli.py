"""python -m sim_plant: the simulated drives and crane on a CAN bus."""
from __future__ import annotations

import argparse
import dataclasses
import math
import signal
import sys
import threading
from pathlib import Path

from .params import ConfigError, default_params
from .plant import Plant
from .scenario import ScenarioError, check_resolvable, load_scenario, default_scenario
from .trace import Trace, save_summary, summary


def _ranged(kind, lo, hi, unit=""):
    def conv(text):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if kind is int else 'a number'}")
        if isinstance(v, float) and not math.isfinite(v) or not (lo <= v <= hi):
            raise argparse.ArgumentTypeError(f"{text} is out of range [{lo}, {hi}]{' ' + unit if unit else ''}")
        return v
    return conv


def _sdo_object(text: str) -> tuple[int, int, int]:
    """NODE:INDEX:SUB (each decimal or 0x hex) -> (node, index, sub)."""
    try:
        node, index, sub = (int(p, 0) for p in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NODE:INDEX:SUB, e.g. 2:0x1600:1") from None
    if not (1 <= node <= 127 and 0 <= index <= 0xFFFF and 0 <= sub <= 0xFF):
        raise argparse.ArgumentTypeError(f"{text!r}: node 1..127, index 0..0xFFFF, sub 0..0xFF")
    return node, index, sub


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m sim_plant",
        description="Simulated drives, non-linear crane mechanics and sensors behind the project's "
                    "CAN catalogue (can/crane.dbc). Lock-step: one cycle per SYNC (0x080); "
                    "free-running: real time on its own clock.")
    ap.add_argument("--machine", required=True, choices=("bridge", "harbour"), help="which crane to simulate")
    ap.add_argument("--channel", default="vcan0", help="CAN channel (default vcan0)")
    ap.add_argument("--interface", default="socketcan", help="python-can interface (default socketcan)")
    ap.add_argument("--mode", default="lockstep", choices=("lockstep", "freerun"),
                    help="lockstep: advance one cycle per SYNC (default); freerun: own real-time clock")
    ap.add_argument("--scenario", type=Path, help="scenario file (.toml or .json): disturbances, faults, overrides")
    ap.add_argument("--config", type=Path, help="crane description (default: <repo>/config/crane.ini)")
    ap.add_argument("--seed", type=_ranged(int, 0, 2**63 - 1), help="RNG seed (sensor noise, CAN faults)")
    ap.add_argument("--cycle", type=_ranged(float, 1e-4, 1.0, "s"), help="cycle time [s] (default 0.01)")
    ap.add_argument("--substeps", type=_ranged(int, 1, 1000), help="RK4 substeps per cycle (default 10)")
    ap.add_argument("--payload-mass", type=_ranged(float, 1.0, 1e6, "kg"), help="true payload mass [kg]")
    ap.add_argument("--rope-length-error", type=_ranged(float, -10.0, 10.0, "m"),
                    help="true rope length minus encoder reading [m]")
    ap.add_argument("--duration", type=_ranged(float, 0.0, 1e6, "s"), help="stop after this simulated time [s]")
    ap.add_argument("--max-cycles", type=_ranged(int, 1, 10**9), help="lock-step: stop after N SYNCs")
    ap.add_argument("--trace", type=Path, default=None,
                    help="true-state trace, .npz or .csv (default out/sim_plant/<machine>_trace.npz)")
    ap.add_argument("--summary", type=Path, default=None,
                    help="summary JSON (default: next to the trace, _summary.json)")
    ap.add_argument("--progress", type=_ranged(int, 0, 10**9), default=0,
                    help="print 'sim_plant: cycle N t T' on stderr every N cycles (0: off)")
    ap.add_argument("--canopen", choices=("on", "off"),
                    help="the nodes' CiA 301 layer: boot-up, NMT, SDO, EMCY (default: scenario [canopen] "
                         "enabled, true)")
    ap.add_argument("--nmt-autostart", choices=("on", "off"),
                    help="on: the nodes go operational after boot-up on their own; off: pre-operational "
                         "until an NMT start (default: scenario [canopen] autostart, true)")
    ap.add_argument("--profile", choices=("native", "cia402"), default="native",
                    help="bus profile, as the runtime's [can] profile (cia402: the drives as CiA 402 drives, "
                         "their torque scale from the crane description's [*_drive] sections; docs/CAN.md)")
    ap.add_argument("--sdo-read-only", action="append", default=[], type=_sdo_object, metavar="NODE:INDEX:SUB",
                    help="fault injection: this node's object aborts every SDO write (0x06010002, read-only), "
                         "e.g. 2:0x1600:1 (repeatable)")
    ap.add_argument("--check", action="store_true", help="validate config and scenario, print them, exit")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        params = default_params(args.machine, args.config)
        scn = load_scenario(args.scenario, params) if args.scenario else default_scenario(params)
    except (ConfigError, ScenarioError) as e:
        ap.exit(2, f"{ap.prog}: error: {e}\n")
    p = scn.params
    for name, attr in (("seed", "seed"), ("cycle", "cycle"), ("substeps", "substeps"),
                       ("payload_mass", "payload_mass"), ("rope_length_error", "rope_length_error")):
        v = getattr(args, name)
        if v is not None:
            setattr(p, attr, v)
    duration = args.duration if args.duration is not None else scn.duration
    canopen = scn.canopen
    if args.canopen is not None:
        canopen = dataclasses.replace(canopen, enabled=args.canopen == "on")
    if args.nmt_autostart is not None:
        canopen = dataclasses.replace(canopen, autostart=args.nmt_autostart == "on")
    if args.sdo_read_only:
        canopen = dataclasses.replace(canopen, read_only=tuple(args.sdo_read_only))
    try:
        check_resolvable(p, str(args.scenario or "plant"))
    except ScenarioError as e:
        ap.exit(2, f"{ap.prog}: error: {e}\n")
    try:
        plant = Plant(p, scn.disturbances, scn.initial)
    except ValueError as e:
        ap.exit(2, f"{ap.prog}: error: initial state: {e}\n")
    if args.check:
        print(f"machine {p.machine}: crane {p.crane}")
        print(f"payload mass {p.mass} kg, rope length error {p.rope_length_error} m, seed {p.seed}")
        print(f"disturbances {scn.disturbances}")
        print(f"phases {scn.phases}")
        print(f"canopen {'on' if canopen.enabled else 'off'}, autostart {'on' if canopen.autostart else 'off'}")
        return 0
    trace_path = args.trace or Path("out/sim_plant") / f"{p.machine}_trace.npz"
    summary_path = args.summary or trace_path.with_name(trace_path.stem + "_summary.json")

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())

    import can
    from .can_io import CanAdapter
    try:
        bus = can.Bus(interface=args.interface, channel=args.channel)
    except Exception as e:  # python-can raises several types (OSError, CanError, ImportError...)
        print(f"{ap.prog}: error: cannot open CAN {args.interface}:{args.channel}: {e}", file=sys.stderr)
        return 1
    trace = Trace()
    trace.add(plant.true_state())
    max_cycles = args.max_cycles
    if duration is not None and args.mode == "lockstep":
        n = int(round(duration / p.cycle))
        max_cycles = n if max_cycles is None else min(max_cycles, n)
    every = args.progress

    def on_cycle(pl):
        trace.add(pl.true_state())
        if every and pl.cycle % every == 0:
            print(f"sim_plant: cycle {pl.cycle} t {pl.t:.2f}", file=sys.stderr, flush=True)
    crane = None
    if args.profile == "cia402":
        import craneconfig
        from .params import DEFAULT_CONFIG
        crane = craneconfig.load_crane(args.config or DEFAULT_CONFIG, machine=args.machine)
    adapter = CanAdapter(plant, bus, scn.disturbances.can, on_cycle=on_cycle, canopen=canopen,
                         profile=args.profile, crane=crane)
    print(f"sim_plant: ready on {args.interface}:{args.channel} ({args.mode})", file=sys.stderr, flush=True)
    try:
        if args.mode == "lockstep":
            adapter.run_lockstep(stop, max_cycles)
        else:
            adapter.run_freerun(stop, duration)
    finally:
        bus.shutdown()
        trace.save(trace_path)
        s = summary(trace, scn.phases, p.crane.g)
        s["can"] = {"frames_sent": adapter.sent, "frames_received": adapter.received,
                    "setpoints_rejected": dict(adapter.rx_rejected)}
        save_summary(s, summary_path)
    print(f"{plant.cycle} cycles, t = {plant.t:.3f} s; trace {trace_path}, summary {summary_path}")
    return 0
