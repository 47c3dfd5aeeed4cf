#!/usr/bin/env python3
"""Wake-up latency of crane-runtime's scan loop against cyclictest (rt-tests), on the host.

For each rate (1 kHz and 100 Hz) this runs, in the same invocation and with the same SCHED_FIFO
priority, (1) crane-runtime in real-time mode on the in-process memory CAN port with its echo peer
(the full scan cycle: decode feedback, program, encode + send, statistics; LCM off) and
(2) cyclictest -t1 with the same interval and loop count, alternating in --rounds rounds so both
see the same background load (histograms merged). Both report a 1 us histogram of the
wake-up latency (actual wake-up minus the absolute deadline); p50/p99/p99.9/max come from it.
Ratio = runtime p99 / cyclictest p99; target <= 1.2.

    python bench/bench_latency.py --build build [--loops-1k 20000] [--loops-100 3000] [--prio 80]
Writes a JSON summary (--out, default out/bench/latency.json) and prints a Markdown table.
Needs root (or CAP_SYS_NICE) for SCHED_FIFO; without it both run unprivileged and it says so.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def percentiles(hist: dict[int, int], overflow_max: float | None = None) -> dict:
    total = sum(hist.values())
    out = {}
    for name, q in (("p50", 0.5), ("p99", 0.99), ("p999", 0.999)):
        target = max(1, int(-(-q * total // 1)))
        acc = 0
        for us in sorted(hist):
            acc += hist[us]
            if acc >= target:
                out[name] = us
                break
    out["max"] = overflow_max if overflow_max is not None else max(k for k, v in hist.items() if v)
    out["samples"] = total
    return out


def run_runtime(exe: str, period_us: int, loops: int, prio: int) -> dict:
    with tempfile.TemporaryDirectory() as d:
        ini = os.path.join(d, "rt.ini")
        with open(ini, "w") as f:
            f.write(f"[machine]\nkind = bridge\ncrane = {ROOT}/config/crane.ini\n"
                    f"[runtime]\nperiod = {period_us / 1e6}\ntimebase = realtime\nrt_priority = {prio}\n"
                    f"overrun_fault_cycles = 1000\n[can]\ninterface = memory\n"
                    # the safe-stop ramp must respect the rate limits at every period
                    f"[safety]\nramp_cycles = {max(50, int(0.5e6 / period_us))}\n")
        hist_json = os.path.join(d, "stats.json")
        r = subprocess.run([exe, "--config", ini, "--no-lcm", "--cycles", str(loops), "--stats-json", hist_json,
                            "--hist", os.path.join(d, "hist.txt")], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"crane-runtime failed: {r.stderr}")
        st = json.load(open(hist_json))
        hist = {}
        for line in open(os.path.join(d, "hist.txt")):
            us, n = line.split()
            hist[int(us)] = int(n)
        res = percentiles(hist, st["wake_max_us"])
        res["hist"] = hist
        res.update(overruns=st["overruns"], exec_mean_us=st["exec_mean_us"], exec_max_us=st["exec_max_us"],
                   warning=[l for l in r.stderr.splitlines() if "warning" in l])
        return res


def run_cyclictest(period_us: int, loops: int, prio: int) -> dict:
    exe = shutil.which("cyclictest")
    if exe is None:
        raise SystemExit("cyclictest missing: apt-get install rt-tests")
    args = [exe, "-q", "-t1", "-i", str(period_us), "-l", str(loops), "-h", "20000"]
    args += ["-p", str(prio), "-m"] if prio > 0 else []
    r = subprocess.run(args, capture_output=True, text=True)
    hist, mx = {}, None
    for line in r.stdout.splitlines():
        if line.startswith("#"):
            if "Max Latencies" in line:
                mx = float(line.split(":")[1].split()[0])
            elif "Histogram Overflows" in line:
                # cyclictest leaves samples beyond the histogram out of it; the runtime counts them in
                # its last bin: do the same here so both percentiles see every sample
                over = int(line.split(":")[1].split()[0])
                hist[19999] = hist.get(19999, 0) + over
            continue
        parts = line.split()
        if len(parts) >= 2 and parts[0].isdigit():
            hist[int(parts[0])] = int(parts[1])
    if not hist:
        raise SystemExit(f"cyclictest produced no histogram: {r.stderr}")
    res = percentiles(hist, mx)
    res["hist"] = hist
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--loops-1k", type=int, default=20000)
    ap.add_argument("--loops-100", type=int, default=3000)
    ap.add_argument("--prio", type=int, default=80)
    ap.add_argument("--rounds", type=int, default=4, help="alternating runtime/cyclictest rounds per rate")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench", "latency.json"))
    a = ap.parse_args()
    exe = os.path.join(a.build, "bin", "crane-runtime")
    prio = a.prio if os.geteuid() == 0 else 0
    if prio == 0:
        print("bench_latency: not root: both run without SCHED_FIFO", file=sys.stderr)
    rows = []
    for hz, period_us, loops in ((1000, 1000, a.loops_1k), (100, 10000, a.loops_100)):
        # alternate the two in rounds so that both see the same background load
        rt_h, ct_h, rt_max, ct_max, extra = {}, {}, 0.0, 0.0, {}
        for _ in range(a.rounds):
            r1 = run_runtime(exe, period_us, loops // a.rounds, prio)
            r2 = run_cyclictest(period_us, loops // a.rounds, prio)
            for h, src in ((rt_h, r1["hist"]), (ct_h, r2["hist"])):
                for k, v in src.items():
                    h[k] = h.get(k, 0) + v
            rt_max, ct_max = max(rt_max, r1["max"]), max(ct_max, r2["max"])
            extra = {k: r1[k] for k in ("overruns", "exec_mean_us", "exec_max_us", "warning")}
        rt = percentiles(rt_h, rt_max)
        rt.update(extra)
        ct = percentiles(ct_h, ct_max)
        ratio = rt["p99"] / ct["p99"] if ct["p99"] > 0 else float("inf")
        rows.append(dict(rate_hz=hz, period_us=period_us, loops=loops, prio=prio, runtime=rt, cyclictest=ct,
                         ratio_p99=ratio, target_met=ratio <= 1.2 or rt["p99"] <= ct["p99"] + 1))
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(dict(host=os.uname().nodename, kernel=os.uname().release, nproc=os.cpu_count(), rows=rows), f,
                  indent=1)
    print("| rate | who | p50 us | p99 us | p99.9 us | max us | samples |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        for who in ("runtime", "cyclictest"):
            s = r[who]
            print(f"| {r['rate_hz']} Hz | {who} | {s['p50']} | {s['p99']} | {s['p999']} | {s['max']:.0f} | {s['samples']} |")
        print(f"| {r['rate_hz']} Hz | ratio p99 | | {r['ratio_p99']:.2f} | | | |")
    print(f"written {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
