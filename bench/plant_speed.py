#!/usr/bin/env python3
"""Speed of the simulated plant (sim_plant): start-up and per-scan cost, old code vs new, one run.

    python bench/plant_speed.py [--scans 1000] [--repeat 5] [--baseline REV] [--cycle 0.02 --substeps 2]

What one scan is: the lock-step loop of ``python -m sim_plant --mode lockstep`` as ``make demo``
runs it (20 ms scan, 2 RK4 substeps, the plant's default friction, drive lags and sensors): receive
and decode the runtime's Command, setpoints and SYNC, one plant cycle, encode and send the
feedback, status and (every 5th scan) heartbeat frames, and the per-scan trace row.  The CAN bus
is an in-memory one fed with frames pre-encoded by the cantools reference catalogue, so the figure
is the plant process's own CPU cost, without the kernel's CAN path (the host has no CAN).

Old vs new in one invocation: the old code is ``git archive`` of --baseline (default: the commit
before the speed work) unpacked into a temporary tree; each tree runs in its own worker process,
alternating --repeat times so both see the same background load.  Start-up is measured from
process spawn to "ready" (interpreter, imports, crane.ini, DBC, plant and adapter built), like the
CLI's ready line, and separately as the real ``python -m sim_plant`` (virtual bus) to its ready
line on stderr, each tree as it sets itself up.  Both trees must send the same bytes for the same input: the frame digests are
compared and a mismatch is an error (exit 1).

--io N (needs a real vcan0, i.e. inside tools/vcan-vm/run-in-vm.sh): also the per-frame cost of
the CAN I/O itself, N frames sent and received one at a time on vcan0, through python-can's
socketcan send/recv (the old path) and through sim_plant.can_io.FrameIO on the same bus's socket
(the new path).  --io-only skips the plant part.

Prints a Markdown table and writes JSON (--out, default out/bench/plant_speed.json).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
BASELINE = "453d92aea15aa9bb0fdf43c0b9d9f89de0f587d9"     # last commit before the plant speed work
TREE_PATHS = ("sim_plant", "can/python", "can/crane.dbc", "config")


# ---------------------------------------------------------------------------------------- worker
def worker(tree: str, frames_file: str, machine: str, scans: int, cycle: float, substeps: int) -> int:
    """Runs inside a fresh interpreter whose import path starts at ``tree`` (PYTHONPATH, run_worker):
    start-up, then the scans."""
    t_start = time.perf_counter()
    import threading

    import can
    import sim_plant.cli  # noqa: F401  (what the CLI imports before it opens the bus)
    from sim_plant.can_io import CanAdapter
    from sim_plant.params import default_params
    from sim_plant.plant import Plant
    from sim_plant.trace import Trace

    p = default_params(machine)
    p.cycle, p.substeps = cycle, substeps
    plant = Plant(p)
    trace = Trace()
    with open(frames_file, encoding="utf-8") as f:
        frames = [can.Message(arbitration_id=a, data=bytes.fromhex(d), is_extended_id=False)
                  for a, d in json.load(f)]

    class MemoryBus:
        """recv() hands out the scripted frames; send() keeps what the plant sends."""
        def __init__(self):
            self.i, self.sent = 0, hashlib.sha256()
            self.n_sent = 0

        def recv(self, timeout=None):
            if self.i >= len(frames):
                return None
            self.i += 1
            return frames[self.i - 1]

        def send(self, msg):
            self.sent.update(msg.arbitration_id.to_bytes(2, "little") + bytes(msg.data))
            self.n_sent += 1

    bus = MemoryBus()
    stamps = []

    def on_cycle(pl):
        trace.add(pl.true_state())
        stamps.append(time.perf_counter())

    adapter = CanAdapter(plant, bus, on_cycle=on_cycle)
    t_ready = time.perf_counter()
    cpu_ready = time.process_time()       # CPU since exec: interpreter start-up included
    print("ready", flush=True)
    t0, c0 = time.perf_counter(), time.process_time()
    n = adapter.run_lockstep(threading.Event(), scans)
    t1, c1 = time.perf_counter(), time.process_time()
    per = [b - a for a, b in zip([t0] + stamps[:-1], stamps)]
    print(json.dumps({"startup_inproc_s": t_ready - t_start, "startup_cpu_s": cpu_ready,
                      "scan_cpu_ms": (c1 - c0) / n * 1e3, "scans": n, "scan_mean_ms": (t1 - t0) / n * 1e3,
                      "scan_median_ms": statistics.median(per) * 1e3,
                      "scan_p90_ms": sorted(per)[int(0.9 * len(per))] * 1e3,
                      "frames_sent": bus.n_sent, "digest": bus.sent.hexdigest(),
                      "final_state": [float(v) for v in plant.y]}), flush=True)
    return 0


def socketcan_io(n: int, channel: str = "vcan0") -> dict:
    """Per-frame send and recv cost [us] on a real vcan: python-can's calls vs FrameIO's."""
    import can
    from sim_plant.can_io import FrameIO
    tx = can.Bus(interface="socketcan", channel=channel)
    rx = can.Bus(interface="socketcan", channel=channel)
    out = {}
    try:
        msg = can.Message(arbitration_id=0x182, data=bytes(range(8)), is_extended_id=False)
        ts = tr = 0.0
        for _ in range(n):          # one at a time: the receive queue never overflows
            t0 = time.perf_counter()
            tx.send(msg)
            t1 = time.perf_counter()
            got = rx.recv(timeout=1.0)
            t2 = time.perf_counter()
            assert got is not None and got.arbitration_id == 0x182
            ts, tr = ts + t1 - t0, tr + t2 - t1
        out["python_can"] = {"send_us": ts / n * 1e6, "recv_us": tr / n * 1e6}
        io_tx, io_rx = FrameIO(tx), FrameIO(rx)
        assert io_tx.sock is not None and io_rx.sock is not None
        ts = tr = 0.0
        for _ in range(n):
            t0 = time.perf_counter()
            io_tx.send(0x182, bytes(range(8)))
            t1 = time.perf_counter()
            got = io_rx.recv(1.0)
            t2 = time.perf_counter()
            assert got == (0x182, bytes(range(8)))
            ts, tr = ts + t1 - t0, tr + t2 - t1
        out["frame_io"] = {"send_us": ts / n * 1e6, "recv_us": tr / n * 1e6}
    finally:
        tx.shutdown()
        rx.shutdown()
    return out


# ---------------------------------------------------------------------------------------- parent
def scripted_frames(machine: str, scans: int, cycle: float) -> list:
    """The runtime's side of the lock-step, encoded once by the cantools reference catalogue:
    Command, the drives' setpoints, SYNC.  Bridge: a force that crosses the trolley's breakaway
    level both ways (stick/slip), a hoist length ramp.  Harbour: the holding torques, modulated."""
    from cranecan.catalogue import Catalogue
    from sim_plant.params import default_params
    from sim_plant.plant import Plant
    cat = Catalogue()
    p = default_params(machine)
    pl = Plant(p)
    static = pl.model.static_forces(pl.y[:pl.n], pl.y[2 * pl.n])
    l0 = float(pl.y[2 * pl.n])
    out = []
    for k in range(scans):
        t = k * cycle
        fr = [cat.encode("Command", {"Mode": 1, "Enable": 1, "FaultReset": 0, "BrakeRelease": 1,
                                     "Phase": 1, "Tick": k % 65536})]
        if machine == "bridge":
            fr.append(cat.encode("TrolleySetpoint", {"Force": round(4000.0 * math.sin(0.5 * t), 1)}))
        else:
            fr.append(cat.encode("SlewSetpoint", {"Torque": round(static[0] * (1 + 0.002 * math.sin(0.5 * t)))}))
            fr.append(cat.encode("LuffSetpoint", {"Torque": round(static[1])}))
        fr.append(cat.encode("HoistSetpoint", {"Mode": 1, "Length": max(1.0, l0 - 0.2 * t), "Speed": -0.2}))
        fr.append((0x080, bytes([k % 240 + 1])))
        out += [(a, d.hex()) for a, d in fr]
    return out


def unpack_baseline(rev: str, dest: str) -> None:
    arch = subprocess.run(["git", "-C", ROOT, "archive", "--format=tar", rev, *TREE_PATHS],
                          capture_output=True, check=True).stdout
    tar_path = os.path.join(dest, "baseline.tar")
    with open(tar_path, "wb") as f:
        f.write(arch)
    with tarfile.open(tar_path) as t:
        t.extractall(dest, filter="data")


def cli_startup(tree: str, machine: str, tmp: str) -> float:
    """Wall time from spawning the real ``python -m sim_plant`` (python-can's virtual bus) to its
    'ready' line: interpreter, imports, crane.ini, scenario, plant, bus, DBC codec."""
    trace = os.path.join(tmp, f"startup_{machine}.npz")
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "sim_plant", "--machine", machine, "--interface", "virtual",
                          "--channel", "plant_speed", "--trace", trace], cwd=tree,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=tree_env(tree))
    line = p.stderr.readline()
    t = time.perf_counter() - t0
    p.terminate()
    p.communicate(timeout=60)
    if "ready" not in line:
        raise SystemExit(f"plant_speed: python -m sim_plant in {tree} did not start: {line!r}")
    return t


def tree_env(tree: str, **extra) -> dict:
    """The environment of a process that imports sim_plant and cranecan from ``tree`` (the baseline's
    archive or this tree) ahead of the installed editable package (its finder comes after PYTHONPATH)."""
    return dict(os.environ, PYTHONPATH=os.pathsep.join([tree, os.path.join(tree, "can", "python")]), **extra)


def run_worker(tree, frames_file, a, machine) -> dict:
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker", tree, frames_file, machine,
                          str(a.scans), repr(a.cycle), str(a.substeps)],
                         stdout=subprocess.PIPE, text=True, cwd=tree,
                         # one BLAS thread in both trees (python -m sim_plant now sets it itself):
                         # idle OpenBLAS workers otherwise add CPU time that is not the plant's
                         env=tree_env(tree, OPENBLAS_NUM_THREADS="1"))
    line = p.stdout.readline()
    t_ready = time.perf_counter()
    if line.strip() != "ready":
        raise SystemExit(f"plant_speed: worker for {tree} failed to start: {line!r}")
    res = json.loads(p.stdout.readline())
    if p.wait() != 0:
        raise SystemExit(f"plant_speed: worker for {tree} exited {p.returncode}")
    res["startup_spawn_s"] = t_ready - t0
    return res


def main() -> int:
    if len(sys.argv) == 8 and sys.argv[1] == "--worker":
        return worker(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), float(sys.argv[6]), int(sys.argv[7]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scans", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cycle", type=float, default=0.02, help="scan period [s] (make demo: 0.02)")
    ap.add_argument("--substeps", type=int, default=2, help="RK4 substeps per scan (make demo: 2)")
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the old code ('' : new only)")
    ap.add_argument("--machine", nargs="+", default=["bridge", "harbour"], choices=["bridge", "harbour"])
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench", "plant_speed.json"))
    ap.add_argument("--io", type=int, default=0, help="frames for the vcan0 I/O measurement (0: skip)")
    ap.add_argument("--io-only", action="store_true", help="only the vcan0 I/O measurement")
    a = ap.parse_args()
    result = {"scans": a.scans, "repeat": a.repeat, "cycle": a.cycle, "substeps": a.substeps,
              "baseline": a.baseline, "machines": {}}
    if a.io or a.io_only:
        if not os.path.isdir("/sys/class/net/vcan0"):
            print("plant_speed: --io needs vcan0 (run inside tools/vcan-vm/run-in-vm.sh)", file=sys.stderr)
            return 2
        result["io"] = socketcan_io(a.io or 1000)
        for k, v in result["io"].items():
            print(f"CAN I/O on vcan0, {k}: send {v['send_us']:.0f} us/frame, recv {v['recv_us']:.0f} us/frame")
        if a.io_only:
            os.makedirs(os.path.dirname(a.out), exist_ok=True)
            with open(a.out, "w", encoding="utf-8") as f:
                json.dump(result, f, indent=1)
            return 0
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"new": ROOT}
        if a.baseline:
            old = os.path.join(tmp, "old")
            os.makedirs(old)
            unpack_baseline(a.baseline, old)
            trees = {"old": old, "new": ROOT}
        bad = False
        for machine in a.machine:
            ff = os.path.join(tmp, f"{machine}_frames.json")
            with open(ff, "w", encoding="utf-8") as f:
                json.dump(scripted_frames(machine, a.scans, a.cycle), f)
            runs = {k: [] for k in trees}
            for _ in range(a.repeat):
                for k, tree in trees.items():
                    runs[k].append(run_worker(tree, ff, a, machine))
                    runs[k][-1]["startup_cli_s"] = cli_startup(tree, machine, tmp)
            m = {}
            for k, rs in runs.items():
                m[k] = {"scan_cpu_ms_min": min(r["scan_cpu_ms"] for r in rs),
                        "startup_cpu_s_min": min(r["startup_cpu_s"] for r in rs),
                        "scan_mean_ms_min": min(r["scan_mean_ms"] for r in rs),
                        "scan_mean_ms_median": statistics.median(r["scan_mean_ms"] for r in rs),
                        "scan_median_ms_min": min(r["scan_median_ms"] for r in rs),
                        "startup_spawn_s_min": min(r["startup_spawn_s"] for r in rs),
                        "startup_spawn_s_median": statistics.median(r["startup_spawn_s"] for r in rs),
                        "startup_inproc_s_min": min(r["startup_inproc_s"] for r in rs),
                        "startup_cli_s_min": min(r["startup_cli_s"] for r in rs),
                        "startup_cli_s_median": statistics.median(r["startup_cli_s"] for r in rs),
                        "frames_sent": rs[0]["frames_sent"], "digest": rs[0]["digest"],
                        "final_state": rs[0]["final_state"]}
                if len({r["digest"] for r in rs}) != 1:
                    print(f"plant_speed: {machine} {k}: runs of the same tree sent different frames", file=sys.stderr)
                    bad = True
            if "old" in m:
                same = m["old"]["digest"] == m["new"]["digest"]
                m["same_frames"] = same
                m["ratio_scan"] = m["old"]["scan_mean_ms_min"] / m["new"]["scan_mean_ms_min"]
                m["ratio_scan_cpu"] = m["old"]["scan_cpu_ms_min"] / m["new"]["scan_cpu_ms_min"]
                m["ratio_startup_cpu"] = m["old"]["startup_cpu_s_min"] / m["new"]["startup_cpu_s_min"]
                m["ratio_startup_inproc"] = m["old"]["startup_inproc_s_min"] / m["new"]["startup_inproc_s_min"]
                m["ratio_startup_spawn"] = m["old"]["startup_spawn_s_min"] / m["new"]["startup_spawn_s_min"]
                m["ratio_startup_cli"] = m["old"]["startup_cli_s_min"] / m["new"]["startup_cli_s_min"]
                if not same:
                    print(f"plant_speed: {machine}: old and new code sent different frames", file=sys.stderr)
                    bad = True
            result["machines"][machine] = m
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    print(f"sim_plant speed: {a.scans} scans of {a.cycle * 1e3:g} ms, {a.substeps} substeps, "
          f"best of {a.repeat} (wall: median in brackets); baseline {a.baseline[:12] or '-'}\n")
    print("| machine | code | per scan, CPU [ms] | per scan, wall [ms] | start-up, CPU [s] | "
          "start-up, spawn to ready [s] | CLI to ready [s] | frames sent |")
    print("|---|---|---|---|---|---|---|---|")
    for machine, m in result["machines"].items():
        for k in ("old", "new"):
            if k in m:
                r = m[k]
                print(f"| {machine} | {k} | {r['scan_cpu_ms_min']:.3f} | {r['scan_mean_ms_min']:.3f} "
                      f"({r['scan_mean_ms_median']:.3f}) | {r['startup_cpu_s_min']:.3f} | "
                      f"{r['startup_spawn_s_min']:.3f} ({r['startup_spawn_s_median']:.3f}) | "
                      f"{r['startup_cli_s_min']:.3f} ({r['startup_cli_s_median']:.3f}) | {r['frames_sent']} |")
        if "old" in m:
            print(f"| {machine} | old/new | **{m['ratio_scan_cpu']:.2f}x** | {m['ratio_scan']:.2f}x | "
                  f"{m['ratio_startup_cpu']:.2f}x | {m['ratio_startup_spawn']:.2f}x | "
                  f"**{m['ratio_startup_cli']:.2f}x** | same bytes: {'yes' if m['same_frames'] else 'NO'} |")
    print(f"\nJSON: {a.out}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
