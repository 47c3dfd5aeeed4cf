#!/usr/bin/env python3
"""Soak of the real crane-runtime binary (issue 7): N automatic cycles in lock-step.

The runtime runs on the in-memory CAN bus with its built-in peer (runtime/src/memory_peer.c: the
drives and a trolley-pendulum plant, so every cycle really moves the payload to the hopper and
back), a --commands script that starts a cycle after each handback, short transfers
(tests/soak/soak.ini: 0.25 m in 5 s, 20 ms scan: 530 scans a cycle), real LCM telemetry captured
by the real lcm-logger. LCM multicast stays inside a network namespace of our own that has only
`lo` (this script re-runs itself under `unshare --net --mount`; the mount namespace holds the
tmpfs the logger writes to).

  --sanitizer asan      the ASan/UBSan build (build-test): ASan, UBSan and LeakSanitizer clean
  --sanitizer valgrind  a plain build under valgrind memcheck: no error, definitely/indirectly lost
                        0, and the heap-allocation count of the run equal to that of a one-cycle
                        run (nothing allocated per scan)

Checks (each failure is listed, exit status 1): every start accepted and every cycle completed,
the phase-change events exactly 5 per cycle, the runtime's counters (E2E errors, missing frames,
lock-step timeouts, tx errors, telemetry failures, peer errors) 0, telemetry sequence numbers
0..n-1 without a gap and every message in the LCM log (n = scans run = messages published),
events likewise, RSS flat, and no drift in the per-cycle statistics between the first and the
last 10 % of the cycles (scans per cycle, frames per cycle, execution time, residual error at
handback). Writes OUT/summary.json and prints the figures.
"""
from __future__ import annotations

import argparse
import configparser
import csv
import json
import math
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOAK_INI = ROOT / "tests" / "soak" / "soak.ini"
# ttl=0: the datagrams never leave the host, and the namespace has no interface but lo anyway.
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
# The logger's socket buffer: 4 MiB (the host's net.core.rmem_max here), so the kernel has room
# for a burst too (see start_logger for where the losses really happen).
LOGGER_URL = LCM_URL + "&recv_buf_size=4194304"
LOGGER_UNWRITTEN_MB = 2048  # lcm-logger's in-memory backlog before it drops (its default: 100 MB)
PROBE_CHANNEL = "SOAK_PROBE"
SOAK_CPU = min(os.sched_getaffinity(0))   # the runtime and the logger share it (see start_logger)
FIRST_START = 5          # scan of the first start command
HANDOVER_GAP = 5         # scans in WAIT_HANDOVER between a handback and the next start
PHASES = ["WAIT_HANDOVER", "TRANSFER_TO_HOPPER", "DISCHARGE", "RETURN_TO_VESSEL", "HANDBACK",
          "SAFE_STOP", "FAULT"]
CYCLE_PATH = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)]   # the phase changes of one automatic cycle

# Drift tolerances between the first and the last 10 % of the cycles (means). Scans and frames
# are exact in lock-step (a heartbeat every 5 scans may fall either side of a cycle boundary).
# The residual settles at the zero-order hold's error (23 mm at 20 ms) within ~50 cycles, swinging
# between 4 and 46 mm before (the undamped pendulum carries a cycle's residual sway into the next
# start), so a trend is a change beyond that half-width, 25 mm; the rope angle at handback swings the
# same way (13 to 41 mdeg over the first cycles since HANDBACK's brake-in, which moved the next start
# to another phase of the swing), a trend is a change beyond 60 mdeg. The execution time is the host's
# (2 shared cores): each cycle counts with its median scan (one scan preempted for 40 ms moves a
# 530-scan mean by 75 us, not the median), and a trend is every one of the last 10 % slower than
# twice the first 10 %'s median (the host's load slows some cycles, a trend all). RSS must not grow
# over the second half of the run (RSS_GROWTH_MAX_KIB).
DRIFT_TOL = {"scans": 0.0, "frames": 1.0, "residual_mm": 25.0, "residual_psi_mdeg": 60.0}
EXEC_RATIO_MAX = 2.0
# RSS growth allowed over the second half of the run: valgrind's own tables grew by up to 372 KiB
# there in 1000-cycle runs (memcheck found nothing, the allocation count stayed flat), ASan's none.
RSS_GROWTH_MAX_KIB = {"asan": 512, "valgrind": 1024}
RESIDUAL_MAX_MM = 100.0   # no single cycle may end further than this from its end point


def site_packages() -> Path:
    import lcm
    return Path(lcm.__file__).resolve().parent.parent


def run_quiet(cmd, **kw):
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


# ---------------------------------------------------------------- schedule

def calibrate(exe: Path, work: Path) -> int:
    """Scans of one automatic cycle (start to WAIT_HANDOVER), measured with the binary itself."""
    script = work / "calibrate.txt"
    script.write_text(f"{FIRST_START} start 0 0 0\n")
    peer = work / "calibrate.peer.csv"
    run_quiet([str(exe), "--config", str(SOAK_INI), "--commands", str(script), "--cycles", "20000",
               "--no-lcm", "--quiet", "--peer-log", str(peer)])
    rows = list(csv.DictReader(peer.open()))
    if len(rows) != 1:
        raise SystemExit(f"soak: calibration run completed {len(rows)} automatic cycles, expected 1")
    return int(rows[0]["scans"])


def write_script(path: Path, cycles: int, length: int) -> tuple[list[int], int]:
    starts = [FIRST_START + k * (length + HANDOVER_GAP) for k in range(cycles)]
    path.write_text("".join(f"{s} start 0 0 0\n" for s in starts))
    return starts, starts[-1] + length + HANDOVER_GAP


# ---------------------------------------------------------------- the run (inside the namespace)

class RssSampler(threading.Thread):
    def __init__(self, pid: int, period: float = 0.05):
        super().__init__(daemon=True)
        self.pid, self.period, self.samples, self.stop = pid, period, [], threading.Event()

    def run(self):
        t0 = time.monotonic()
        while not self.stop.is_set():
            try:
                text = Path(f"/proc/{self.pid}/status").read_text()
            except OSError:
                break
            m = re.search(r"^VmRSS:\s+(\d+) kB", text, re.M)
            if m:
                self.samples.append((time.monotonic() - t0, int(m.group(1))))
            self.stop.wait(self.period)


def namespace_ready():
    """Only lo may exist here, or LCM multicast could leave the host."""
    links = run_quiet(["ip", "-o", "link", "show"]).stdout.splitlines()
    names = [ln.split(":")[1].strip().split("@")[0] for ln in links]
    if names != ["lo"]:
        raise SystemExit(f"soak: refusing LCM multicast: interfaces {names} (expected a namespace with lo only)")
    run_quiet(["ip", "link", "set", "lo", "up"])
    run_quiet(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"])


def start_logger(log: Path, env, report: Path) -> subprocess.Popen:
    import lcm
    # The runtime publishes as fast as lock-step on the memory bus allows (20 000 to 30 000 messages/s
    # under ASan, ~11 MB/s), and lcm-logger loses messages in user space two ways, silently for the
    # kernel's counters:
    # - liblcm queues at most 30 messages per subscription and lcm-logger keeps that default, so a
    #   logger descheduled for ~1.5 ms drops the excess. It runs SCHED_FIFO on the runtime's CPU:
    #   each datagram wakes it ahead of the runtime, and it is never behind.
    # - its writer thread keeps at most -m MB unwritten; a disk stalled by the host's other jobs
    #   filled the default 100 MB. The log is written to a tmpfs of the private mount namespace
    #   (inner()) with a 2 GiB backlog allowed.
    logger = subprocess.Popen(["taskset", "-c", str(SOAK_CPU), "chrt", "-f", "20",
                               str(site_packages() / "bin" / "lcm-logger"), f"--lcm-url={LOGGER_URL}", "-f", "-q",
                               "-m", str(LOGGER_UNWRITTEN_MB), str(log)],
                              env=env, stdout=report.open("w"), stderr=subprocess.STDOUT)
    # Ready when a probe message has reached the file: nothing the runtime sends can be missed.
    lc = lcm.LCM(LCM_URL)
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        lc.publish(PROBE_CHANNEL, b"probe")
        time.sleep(0.2)
        if log.exists() and log.stat().st_size > 0:
            return logger
        if logger.poll() is not None:
            break
    logger.kill()
    raise SystemExit(f"soak: lcm-logger did not start: {report.read_text(errors='replace')}")


def inner(args) -> int:
    namespace_ready()
    out = Path(args.out)
    ram = out / "ram"  # tmpfs of this mount namespace only: gone with it
    ram.mkdir(exist_ok=True)
    run_quiet(["mount", "-t", "tmpfs", "-o", "size=3g", "soak", str(ram)])
    env = dict(os.environ, LCM_DEFAULT_URL=LCM_URL)
    if args.sanitizer == "valgrind":
        # The same run with one automatic cycle (LCM on, nobody listening): its allocation count is
        # what start-up costs; the long run must not add to it.
        subprocess.run(["valgrind", f"--log-file={out / 'valgrind-ref.log'}", args.exe, "--config", str(SOAK_INI),
                        "--commands", str(out / "commands-ref.txt"), "--cycles", str(args.ref_scans), "--quiet",
                        "--peer-log", str(out / "ref.peer.csv"), "--stats-json", str(out / "ref.stats.json")],
                       env=env, check=True, stdout=subprocess.DEVNULL)
    logger = start_logger(ram / "soak.lcmlog", env, out / "lcm-logger.txt")
    cmd = [args.exe, "--config", str(SOAK_INI), "--commands", str(out / "commands.txt"),
           "--cycles", str(args.scans), "--peer-log", str(out / "peer.csv"), "--stats-json", str(out / "stats.json"),
           "--quiet"]
    if args.sanitizer == "valgrind":
        cmd = ["valgrind", "--tool=memcheck", "--leak-check=full", "--show-leak-kinds=definite,indirect",
               "--errors-for-leak-kinds=definite,indirect", "--error-exitcode=97", "--num-callers=30",
               f"--log-file={out / 'valgrind.log'}"] + cmd
    else:
        env["ASAN_OPTIONS"] = "detect_leaks=1:halt_on_error=1:abort_on_error=0:exitcode=97"
        env["UBSAN_OPTIONS"] = "halt_on_error=1:print_stacktrace=1"
    cmd = ["taskset", "-c", str(SOAK_CPU)] + cmd
    t0 = time.monotonic()
    with (out / "runtime.stderr").open("w") as err:
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=err)
        rss = RssSampler(proc.pid)
        rss.start()
        rc = proc.wait()
        rss.stop.set()
        rss.join()
    wall = time.monotonic() - t0
    time.sleep(0.5)  # the last datagrams reach the logger
    # the namespace's UDP counters and per-socket drops, to tell a kernel drop from a logger's
    (out / "net.txt").write_text(Path("/proc/net/snmp").read_text() + run_quiet(["ss", "-uamnp"]).stdout)
    logger.send_signal(signal.SIGINT)
    logger.wait(timeout=120)
    shutil.move(str(ram / "soak.lcmlog"), str(out / "soak.lcmlog"))
    run_quiet(["umount", str(ram)])
    ram.rmdir()
    (out / "rss.csv").write_text("t_s,rss_kib\n" + "".join(f"{t:.3f},{k}\n" for t, k in rss.samples))
    (out / "run.json").write_text(json.dumps({"rc": rc, "wall_s": wall, "cmd": cmd}))
    return 0


# ---------------------------------------------------------------- analysis

def read_lcm_log(path: Path, build: Path):
    import lcm
    from cranebench import lcmtypes
    event_t, telemetry_t = lcmtypes.event_t(build), lcmtypes.telemetry_t(build)
    tel = {k: [] for k in ("seq", "cycle", "wall_ns", "phase", "exec_us", "e2e", "missing", "timeouts")}
    events, other = [], 0
    for ev in lcm.EventLog(str(path), "r"):
        if ev.channel == "CRANE_TELEMETRY":
            m = telemetry_t.decode(ev.data)
            tel["seq"].append(m.seq)
            tel["cycle"].append(m.cycle)
            tel["wall_ns"].append(m.wall_ns)
            tel["phase"].append(m.phase)
            tel["exec_us"].append(m.exec_us)
            tel["e2e"].append(m.e2e_errors)
            tel["missing"].append(m.missing)
            tel["timeouts"].append(m.lockstep_timeouts)
        elif ev.channel == "CRANE_EVENTS":
            events.append(event_t.decode(ev.data))
        elif ev.channel not in (PROBE_CHANNEL, "LCM_SELF_TEST"):  # liblcm's own start-up probe
            other += 1
    return tel, events, other


def drift(values, frac=0.1):
    k = max(1, int(round(len(values) * frac)))
    first, last = statistics.fmean(values[:k]), statistics.fmean(values[-k:])
    return first, last, k


def analyse(out: Path, build: Path, sanitizer: str, n_cycles: int, starts: list[int], scans_run: int,
            ref_allocs: int | None) -> dict:
    fail: list[str] = []
    run = json.loads((out / "run.json").read_text())
    stderr = (out / "runtime.stderr").read_text(errors="replace")
    if run["rc"] != 0:
        fail.append(f"crane-runtime exit status {run['rc']}")
    res: dict = {"sanitizer": sanitizer, "automatic_cycles_requested": n_cycles, "scans": scans_run,
                 "wall_s": round(run["wall_s"], 1)}

    # --- memory checker
    if sanitizer == "asan":
        bad = [ln for ln in stderr.splitlines() if re.search(r"Sanitizer|runtime error:", ln)]
        if bad:
            fail.append(f"ASan/UBSan/LSan reports: {bad[:3]}")
        res["asan_reports"] = len(bad)
    else:
        vg = (out / "valgrind.log").read_text(errors="replace")
        m_err = re.search(r"ERROR SUMMARY: (\d+) errors", vg)
        m_def = re.search(r"definitely lost: ([\d,]+) bytes", vg)
        m_ind = re.search(r"indirectly lost: ([\d,]+) bytes", vg)
        m_heap = re.search(r"total heap usage: ([\d,]+) allocs, ([\d,]+) frees, ([\d,]+) bytes", vg)
        num = (lambda m, i=1: int(m.group(i).replace(",", "")) if m else None)
        res.update({"valgrind_errors": num(m_err), "definitely_lost_bytes": num(m_def) if m_def else 0,
                    "indirectly_lost_bytes": num(m_ind) if m_ind else 0, "heap_allocs": num(m_heap),
                    "heap_frees": num(m_heap, 2), "heap_bytes": num(m_heap, 3)})
        if "All heap blocks were freed" in vg:
            res["definitely_lost_bytes"] = res["indirectly_lost_bytes"] = 0
        if res["valgrind_errors"] != 0:
            fail.append(f"valgrind: {res['valgrind_errors']} errors")
        if res["definitely_lost_bytes"] or res["indirectly_lost_bytes"]:
            fail.append(f"valgrind: definitely lost {res['definitely_lost_bytes']} B, "
                        f"indirectly lost {res['indirectly_lost_bytes']} B")
        if ref_allocs is not None:
            res["heap_allocs_one_cycle_run"] = ref_allocs
            if res["heap_allocs"] != ref_allocs:
                fail.append(f"heap allocations grow with the run: {res['heap_allocs']} vs {ref_allocs} "
                            f"for one cycle")

    # --- the runtime's own statistics
    st = json.loads((out / "stats.json").read_text())
    res["runtime_stats"] = st
    if st["cycles"] != scans_run:
        fail.append(f"stats: {st['cycles']} scans, expected {scans_run}")
    for key in ("lockstep_timeouts", "e2e_errors", "missing", "tx_errors", "telemetry_failures", "overruns",
                "peer_errors"):
        if st[key] != 0:
            fail.append(f"stats: {key} = {st[key]}")
    if st["final_phase"] != "WAIT_HANDOVER" or st["cause"] != "none":
        fail.append(f"stats: final phase {st['final_phase']} cause {st['cause']}")

    # --- telemetry and events in the LCM log
    tel, events, other = read_lcm_log(out / "soak.lcmlog", build)
    n_tel = len(tel["seq"])
    logger_txt = out / "lcm-logger.txt"
    said = logger_txt.read_text(errors="replace").splitlines() if logger_txt.exists() else []
    res["lcm_logger_output"] = [ln for ln in said if ln.strip() and ln.strip() != "Logger exiting"][:5]
    res.update({"telemetry_logged": n_tel, "telemetry_published": st["telemetry_published"],
                "events_logged": len(events), "events_published": st["events"], "other_messages": other})
    if tel["seq"] != list(range(st["telemetry_published"])):
        seen = set(tel["seq"])
        gaps = [s for s in range(st["telemetry_published"]) if s not in seen]
        fail.append(f"telemetry: {len(gaps)} sequence numbers missing from the log (first {gaps[:5]}), "
                    f"{n_tel - len(seen)} duplicates, published {st['telemetry_published']}")
    if st["telemetry_published"] != scans_run:
        fail.append(f"telemetry: {st['telemetry_published']} published for {scans_run} scans")
    if tel["cycle"] != tel["seq"]:
        fail.append("telemetry: cycle field differs from the sequence number")
    if [e.seq for e in events] != list(range(st["events"])):
        fail.append(f"events: sequence {len(events)} logged of {st['events']} published, or out of order")
    rejected = [e for e in events if e.rejected]
    path = [(e.from_phase, e.to_phase) for e in events if not e.rejected]
    if rejected:
        fail.append(f"events: {len(rejected)} rejected commands, first: cycle {rejected[0].cycle} {rejected[0].text}")
    if path != CYCLE_PATH * n_cycles:
        fail.append(f"events: phase changes are not {n_cycles} x the automatic cycle ({len(path)} changes)")
    if [e.cycle for e in events if (e.from_phase, e.to_phase) == (0, 1)] != starts:
        fail.append("events: the cycles did not start at the scripted scans")
    if other:
        fail.append(f"LCM log: {other} messages on unexpected channels")

    # --- per automatic cycle
    peer = list(csv.DictReader((out / "peer.csv").open()))
    res["automatic_cycles_completed"] = len(peer)
    if len(peer) != n_cycles:
        fail.append(f"peer: {len(peer)} automatic cycles completed, expected {n_cycles}")
    cfg = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cfg.read(SOAK_INI)
    end = (cfg.getfloat("cycle", "end_x0"), cfg.getfloat("cycle", "end_z0"))
    tel_complete = tel["seq"] == list(range(n_tel))
    per = {k: [] for k in ("scans", "frames", "exec_median_us", "exec_mean_us", "exec_max_us", "wall_ms",
                           "residual_mm", "residual_psi_mdeg")}
    for r in peer:
        for key in ("decode_errors", "sync_errors", "tick_errors"):
            if int(r[key]) != 0:
                fail.append(f"peer: cycle {r['index']}: {key} = {r[key]}")
        a, n = int(r["start_scan"]), int(r["scans"])
        per["scans"].append(n)
        per["frames"].append(int(r["frames"]))
        if a + n < n_tel and tel_complete:
            ex = tel["exec_us"][a:a + n]
            per["exec_median_us"].append(statistics.median(ex))
            per["exec_mean_us"].append(statistics.fmean(ex))
            per["exec_max_us"].append(max(ex))
            per["wall_ms"].append((tel["wall_ns"][a + n] - tel["wall_ns"][a]) * 1e-6)
        per["residual_mm"].append(1e3 * math.hypot(float(r["x"]) - end[0], float(r["z"]) - end[1]))
        per["residual_psi_mdeg"].append(1e3 * math.degrees(abs(float(r["psi"]))))
    with (out / "cycles.csv").open("w") as f:  # the per-cycle series, for plots and a second look
        f.write("index," + ",".join(per) + "\n")
        for i in range(len(peer)):
            f.write(f"{i}," + ",".join(f"{per[k][i]:.6g}" if i < len(per[k]) else "" for k in per) + "\n")
    summary = {}
    for key, vals in per.items():
        if not vals:
            continue
        first, last, k = drift(vals)
        summary[key] = {"first10_mean": first, "last10_mean": last, "min": min(vals), "max": max(vals),
                        "median": statistics.median(vals), "cycles_each_end": k}
        if key in DRIFT_TOL and abs(last - first) > DRIFT_TOL[key]:
            fail.append(f"drift: {key} first 10 % {first:.6g}, last 10 % {last:.6g} (tolerance {DRIFT_TOL[key]})")
    res["per_cycle"] = summary
    if per["exec_median_us"]:
        # a trend slows every one of the last cycles; the host's load slows some of them
        ex = per["exec_median_us"]
        k = summary["exec_median_us"]["cycles_each_end"]
        if min(ex[-k:]) > EXEC_RATIO_MAX * statistics.median(ex[:k]):
            fail.append(f"drift: exec time (cycle medians) first 10 % {statistics.median(ex[:k]):.1f} us, "
                        f"every one of the last 10 % above {min(ex[-k:]):.1f} us")
    elif n_cycles:
        fail.append("per-cycle execution times unavailable (telemetry incomplete)")
    if per["residual_mm"] and max(per["residual_mm"]) > RESIDUAL_MAX_MM:
        fail.append(f"residual at handback up to {max(per['residual_mm']):.1f} mm (> {RESIDUAL_MAX_MM} mm)")

    # --- RSS over the second half of the run (the first half holds the warm-up: page faults of the
    # first cycles, and under valgrind its translation of each code path met for the first time)
    rss = [(float(t), int(k)) for t, k in csv.reader((out / "rss.csv").read_text().splitlines()[1:])]
    if len(rss) >= 4:
        t_end = rss[-1][0]
        after = [k for t, k in rss if t >= 0.5 * t_end]
        res["rss_kib"] = {"first": rss[0][1], "at_50pct": after[0], "max": max(k for _, k in rss), "last": rss[-1][1],
                          "samples": len(rss)}
        if max(after) - after[0] > RSS_GROWTH_MAX_KIB[sanitizer]:
            fail.append(f"RSS grew {max(after) - after[0]} KiB over the second half of the run")
    else:
        res["rss_kib"] = {"samples": len(rss), "note": "run too short to sample"}
    res["failures"] = fail
    (out / "summary.json").write_text(json.dumps(res, indent=1, default=str))
    return res


def report(res: dict) -> None:
    p = res.get("per_cycle", {})
    print(f"soak [{res['sanitizer']}]: {res.get('automatic_cycles_completed')} / {res['automatic_cycles_requested']} "
          f"automatic cycles, {res['scans']} scans in {res['wall_s']} s")
    if res["sanitizer"] == "valgrind":
        print(f"  valgrind: {res.get('valgrind_errors')} errors, definitely lost {res.get('definitely_lost_bytes')} B, "
              f"indirectly lost {res.get('indirectly_lost_bytes')} B, heap {res.get('heap_allocs')} allocs "
              f"(one-cycle run: {res.get('heap_allocs_one_cycle_run')})")
    else:
        print(f"  ASan/UBSan/LSan reports: {res.get('asan_reports')}")
    print(f"  telemetry {res.get('telemetry_logged')} logged / {res.get('telemetry_published')} published, "
          f"events {res.get('events_logged')} / {res.get('events_published')}")
    if "rss_kib" in res:
        print(f"  RSS [KiB]: {res['rss_kib']}")
    for key, s in p.items():
        print(f"  {key:18s} first 10 % {s['first10_mean']:12.4f}  last 10 % {s['last10_mean']:12.4f}  "
              f"min {s['min']:12.4f}  max {s['max']:12.4f}")
    for line in res.get("lcm_logger_output", []):
        print(f"  lcm-logger: {line}")
    for f in res["failures"]:
        print(f"  FAIL: {f}")
    print(f"soak [{res['sanitizer']}]: {'ok' if not res['failures'] else 'FAILED'}")


def outer(args) -> int:
    build = Path(args.build).resolve()
    exe = build / "bin" / "crane-runtime"
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*"):
        if old.is_file():
            old.unlink()
    length = calibrate(exe, out)
    starts, scans = write_script(out / "commands.txt", args.cycles, length)
    (out / "commands-ref.txt").write_text(f"{starts[0]} start 0 0 0\n")
    subprocess.run(["unshare", "--net", "--mount", "--propagation", "private", "--", sys.executable, __file__,
                    "--inner", "--sanitizer", args.sanitizer,
                    "--exe", str(exe), "--out", str(out), "--scans", str(scans),
                    "--ref-scans", str(starts[0] + length + HANDOVER_GAP)], check=True)
    ref_allocs = None
    if args.sanitizer == "valgrind":
        m = re.search(r"total heap usage: ([\d,]+) allocs", (out / "valgrind-ref.log").read_text())
        ref_allocs = int(m.group(1).replace(",", "")) if m else None
    res = analyse(out, build, args.sanitizer, args.cycles, starts, scans, ref_allocs)
    report(res)
    return 0 if not res["failures"] else 1


def main_args(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sanitizer", choices=("asan", "valgrind"), required=True)
    ap.add_argument("--build", help="build directory (asan: build-test, valgrind: a build without sanitizers)")
    ap.add_argument("--cycles", type=int, default=1000, help="automatic cycles (default 1000)")
    ap.add_argument("--out", default=str(ROOT / "out" / "soak"))
    ap.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--exe", help=argparse.SUPPRESS)
    ap.add_argument("--scans", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--ref-scans", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.inner:
        return inner(args)
    if args.build is None or args.cycles < 1:
        ap.error("--build DIR and --cycles >= 1 are required")
    return outer(args)


if __name__ == "__main__":
    sys.exit(main_args(sys.argv[1:]))
