"""The soak's checks fail when what they check is broken.

One real two-cycle soak under ASan (build-test, or $CRANE_TBUILD) is run once; each test copies its
output, breaks one thing the way a defect would (a telemetry message or an event missing from the
LCM log, a cycle not completed, a frame more per cycle, a residual beyond the bound, every scan of
the last cycle slower, a counter, RSS growth, a sanitizer or valgrind report) and asserts that soak.analyse() names it. The unbroken
copy must pass.
"""
import json
import os
import re
import shutil
from pathlib import Path

import pytest

import soak  # tests/soak/soak.py: pytest puts the test's directory on the import path

TBUILD = Path(os.environ.get("CRANE_TBUILD", soak.ROOT / "build-test"))


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    if not (TBUILD / "bin" / "crane-runtime").exists():
        pytest.fail(f"no {TBUILD}/bin/crane-runtime: make build-test first")
    out = tmp_path_factory.mktemp("soak2")
    rc = soak.main_args(["--sanitizer", "asan", "--build", str(TBUILD), "--cycles", "2", "--out", str(out)])
    assert rc == 0, (out / "summary.json").read_text()
    return out


def analyse(out: Path, sanitizer="asan"):
    starts = [int(ln.split()[0]) for ln in (out / "commands.txt").read_text().splitlines()]
    scans = json.loads((out / "stats.json").read_text())["cycles"]
    ref = None
    if sanitizer == "valgrind":
        m = re.search(r"total heap usage: ([\d,]+) allocs", (out / "valgrind-ref.log").read_text())
        ref = int(m.group(1).replace(",", ""))
    return soak.analyse(out, TBUILD, sanitizer, len(starts), starts, scans, ref)["failures"]


@pytest.fixture
def run(real_run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(real_run, out)
    return out


def rewrite_log(out: Path, drop):
    import lcm
    src, dst = out / "soak.lcmlog", out / "new.lcmlog"
    r, w = lcm.EventLog(str(src), "r"), lcm.EventLog(str(dst), "w")
    n = 0
    for ev in r:
        if drop(ev, n):
            n += 1
            continue
        w.write_event(ev.timestamp, ev.channel, ev.data)
    r.close()
    w.close()
    dst.replace(src)


def edit_peer(out: Path, row: int, **cols):
    lines = (out / "peer.csv").read_text().splitlines()
    head = lines[0].split(",")
    vals = lines[1 + row].split(",")
    for k, v in cols.items():
        vals[head.index(k)] = str(v)
    lines[1 + row] = ",".join(vals)
    (out / "peer.csv").write_text("\n".join(lines) + "\n")


def test_unbroken_run_passes(run):
    assert analyse(run) == []


def test_missing_telemetry_message(run):
    rewrite_log(run, lambda ev, n: ev.channel == "CRANE_TELEMETRY" and n == 0 and ev.eventnum > 600)
    assert any("telemetry: 1 sequence numbers missing" in f for f in analyse(run))


def test_missing_event(run):
    rewrite_log(run, lambda ev, n: ev.channel == "CRANE_EVENTS" and n == 0)
    fails = analyse(run)
    assert any(f.startswith("events: sequence") for f in fails)


def test_cycle_not_completed(run):
    lines = (run / "peer.csv").read_text().splitlines()
    (run / "peer.csv").write_text("\n".join(lines[:-1]) + "\n")
    assert any("peer: 1 automatic cycles completed, expected 2" in f for f in analyse(run))


def test_frames_per_cycle_drift(run):
    frames = int((run / "peer.csv").read_text().splitlines()[2].split(",")[3])
    edit_peer(run, 1, frames=frames + 2)
    assert any(f.startswith("drift: frames") for f in analyse(run))


def test_residual_beyond_bound(run):
    edit_peer(run, 1, x=0.2)
    fails = analyse(run)
    assert any(f.startswith("residual at handback up to 200.0 mm") for f in fails)
    assert any(f.startswith("drift: residual_mm") for f in fails)


def test_peer_saw_a_bad_frame(run):
    edit_peer(run, 0, decode_errors=1)
    assert any("decode_errors = 1" in f for f in analyse(run))


def test_runtime_counter(run):
    st = json.loads((run / "stats.json").read_text())
    st["e2e_errors"] = 1
    (run / "stats.json").write_text(json.dumps(st))
    assert "stats: e2e_errors = 1" in analyse(run)


def test_rss_growth(run):
    rows = (run / "rss.csv").read_text().splitlines()
    t_last, k_last = rows[-1].split(",")
    extra = [f"{float(t_last) + 0.1 * i:.3f},{int(k_last) + 400 * i}" for i in range(1, 40)]
    (run / "rss.csv").write_text("\n".join(rows + extra) + "\n")
    assert any(f.startswith("RSS grew") for f in analyse(run))


def test_sanitizer_report(run):
    (run / "runtime.stderr").write_text("==42==ERROR: LeakSanitizer: detected memory leaks\n")
    assert any(f.startswith("ASan/UBSan/LSan reports") for f in analyse(run))


def test_valgrind_leak_and_heap_growth(run):
    summary = ("==1== HEAP SUMMARY:\n==1==   total heap usage: {n} allocs, {n} frees, 1,000 bytes allocated\n"
               "==1== LEAK SUMMARY:\n==1==    definitely lost: {d} bytes in 1 blocks\n"
               "==1==    indirectly lost: 0 bytes in 0 blocks\n==1== ERROR SUMMARY: {e} errors from 1 contexts\n")
    (run / "valgrind-ref.log").write_text(summary.format(n="2,118", d=0, e=0))
    (run / "valgrind.log").write_text(summary.format(n="2,118", d=0, e=0))
    assert analyse(run, "valgrind") == []
    (run / "valgrind.log").write_text(summary.format(n="2,119", d=16, e=1))
    fails = analyse(run, "valgrind")
    assert "valgrind: 1 errors" in fails
    assert "valgrind: definitely lost 16 B, indirectly lost 0 B" in fails
    assert any(f.startswith("heap allocations grow with the run: 2119 vs 2118") for f in fails)


def test_exec_time_trend(run):
    import lcm
    from cranebench import lcmtypes
    telemetry_t = lcmtypes.telemetry_t(TBUILD)
    last_start = int((run / "commands.txt").read_text().splitlines()[-1].split()[0])
    src, dst = run / "soak.lcmlog", run / "new.lcmlog"
    r, w = lcm.EventLog(str(src), "r"), lcm.EventLog(str(dst), "w")
    for ev in r:
        data = ev.data
        if ev.channel == "CRANE_TELEMETRY":
            m = telemetry_t.decode(data)
            if m.cycle >= last_start:
                m.exec_us *= 5.0  # every scan of the last cycle slower: a trend, not a load spike
                data = m.encode()
        w.write_event(ev.timestamp, ev.channel, data)
    r.close()
    w.close()
    dst.replace(src)
    assert any(f.startswith("drift: exec time") for f in analyse(run))
