"""Runs the fault-injection matrix (issue 7) and rewrites its table in docs/RELIABILITY.md.

    python -m cranebench.fault_matrix               # host rows + one vcan boot (VM where needed), then the table
    python -m cranebench.fault_matrix --from DIR    # only render, from the rows of an earlier run (make test
                                                    # leaves them in build/can-test-results/fault-matrix)
    python -m cranebench.fault_matrix --check       # run, render to stdout, leave the doc alone

Rows come from the tests themselves (tests/vm/test_fault_matrix.py on real vcan, and its load-cell
rows on the host over the offline path; tests/vm/test_fault_config.py on the host): each records what it measured through the `matrix_row`
fixture and conftest appends it with pytest's verdict to DIR/rows.jsonl. Exit status 1 when a row
failed (an xfail is a documented gap, not a failure of the run).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from collections import OrderedDict

from .paths import ROOT as _ROOT

ROOT = str(_ROOT)
DOC = os.path.join(ROOT, "docs", "RELIABILITY.md")
BEGIN, END = "<!-- fault-matrix:begin -->", "<!-- fault-matrix:end -->"
ORDER = ["reference", "plant_silent", "runtime_killed", "loss_1pct", "loss_10pct", "delay_1", "delay_4",
         "corrupt_crc", "replay_one", "replay_run", "error_frames", "bus_off", "overrun", "config",
         "infeasible", "lcm_down", "load_reference", "load_silent", "load_stuck", "load_double", "load_overload",
         "heavy_grab", "heavy_grab_no_load_cell"]
VERDICT = {"passed": "pass", "failed": "**FAIL**", "xfail": "**gap** (xfail)", "xpass": "**XPASS**",
           "skipped": "skipped"}


def run(results: str, build: str, py: str) -> int:
    shutil.rmtree(results, ignore_errors=True)
    os.makedirs(results)
    env = dict(os.environ, CRANE_FAULT_RESULTS=results, CRANE_BUILD=build)
    rc = 0
    print("fault_matrix: configuration and load-cell rows (host)", flush=True)
    rc |= subprocess.run([py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "host",
                          "tests/vm/test_fault_config.py", "tests/vm/test_fault_matrix.py"], cwd=ROOT, env=env).returncode
    print("fault_matrix: vcan rows (one boot)", flush=True)
    env.update(CRANE_VCAN_VM_RW=results, CRANE_REQUIRE_VCAN="1")
    rc |= subprocess.run([os.path.join(ROOT, "tools", "vcan-vm", "with-vcan.sh"), py, "-m", "pytest", "-q",
                          "-p", "no:cacheprovider", "-m", "not host", "tests/vm/test_fault_matrix.py"],
                         cwd=ROOT, env=env).returncode
    return rc


def cyc(measured, bound):
    if bound is None and measured is None:
        return "-"
    m = "-" if measured is None else str(measured)
    return m if bound is None else f"{m} / {bound}"


def render(rows: list[dict]) -> tuple[str, bool]:
    by_id: "OrderedDict[str, dict]" = OrderedDict()
    config = [r for r in rows if r.get("id", "").startswith("config:")]
    for r in rows:
        if not r.get("id", "").startswith("config:"):
            by_id[r.get("id", r["test"])] = r
    failed = any(r["outcome"] in ("failed", "xpass") for r in rows)
    out = ["| fault | injected by | reaction (documented or expected) | detection [cycles] measured / bound "
           "| safe state [cycles] measured / bound | bus monitor | result |",
           "|---|---|---|---|---|---|---|"]
    keys = [k for k in ORDER if k in by_id or k == "config"] + [k for k in by_id if k not in ORDER]
    for k in keys:
        if k == "config":
            if not config:
                continue
            n = len(config)
            ok = sum(1 for r in config if r["outcome"] == "passed")
            files = sorted({r["id"].split(":")[1] for r in config})
            bad = [r["id"][len("config:"):] for r in config if r["outcome"] != "passed"]
            res = "pass" if ok == n else f"**{n - ok} FAIL**: {', '.join(bad)}"
            out.append(f"| each invalid configuration field ({n} fields of {' and '.join(files)}) | a value "
                       "outside its range, an unknown choice, a string over its limit | `--check-config` exits 2 "
                       "naming field and range; a start on the memory interface runs no cycle | at start-up | "
                       f"nothing sent | - | {ok}/{n} {res} |")
            continue
        r = by_id[k]
        mon = "-" if r.get("violations") is None else ("clean" if r["violations"] == 0 else
                                                        f"**{r['violations']} violations**")
        note = f" ({r['note']})" if r.get("note") else ""
        res = VERDICT.get(r["outcome"], r["outcome"])
        if r["outcome"] == "failed" and r.get("error"):
            res += f": {r['error'][:160]}"
        out.append(f"| {r.get('fault', k)} | {r.get('injection', '')} | {r.get('reaction', '')}{note} | "
                   f"{cyc(r.get('detect'), r.get('detect_bound'))} | {cyc(r.get('safe'), r.get('safe_bound'))} "
                   f"| {mon} | {res} |".replace("\n", " "))
        out[-1] = "| " + " | ".join(c.strip().replace("|", "\\|") for c in out[-1][2:-2].split(" | ")) + " |"
    gaps = [r for r in by_id.values() if r["outcome"] in ("xfail", "failed", "xpass")]
    gaps += [r for r in config if r["outcome"] != "passed"]
    out.append("")
    if gaps:
        out.append("Faults without a bounded reaction (or rows that failed) in this run:")
        out.append("")
        for r in gaps:
            why = r.get("xfail_reason") or r.get("error") or r["outcome"]
            out.append(f"* **{r.get('fault', r['id'])}** ({VERDICT.get(r['outcome'], r['outcome'])}): {why}")
    else:
        out.append("Every fault of this run had a bounded reaction.")
    return "\n".join(out) + "\n", failed


def write_doc(table: str) -> None:
    text = open(DOC).read()
    a, b = text.find(BEGIN), text.find(END)
    if a < 0 or b < a:
        raise SystemExit(f"fault_matrix: {DOC} has no {BEGIN} ... {END} markers")
    new = text[:a + len(BEGIN)] + "\n" + table + text[b:]
    with open(DOC + ".tmp", "w") as f:
        f.write(new)
    os.replace(DOC + ".tmp", DOC)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="src", help="render the rows of an earlier run from this directory")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "fault-matrix"), help="results directory of a run")
    ap.add_argument("--build", default=os.environ.get("CRANE_BUILD", os.path.join(ROOT, "build")))
    ap.add_argument("--check", action="store_true", help="print the table, do not touch the doc")
    a = ap.parse_args()
    py = os.path.join(ROOT, ".venv", "bin", "python")
    rc = 0
    src = a.src
    if src is None:
        if not os.path.exists(os.path.join(a.build, "bin", "crane-runtime")):
            print(f"fault_matrix: {a.build}/bin/crane-runtime missing: make build first", file=sys.stderr)
            return 2
        rc = run(os.path.abspath(a.out), os.path.abspath(a.build), py)
        src = a.out
    path = os.path.join(src, "rows.jsonl")
    if not os.path.exists(path):
        print(f"fault_matrix: no rows in {path}", file=sys.stderr)
        return 2
    with open(path) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    table, failed = render(rows)
    if a.check:
        print(table)
    else:
        write_doc(table)
        print(f"fault_matrix: {len(rows)} rows -> {os.path.relpath(DOC, ROOT)}")
    return 1 if (failed or rc) else 0


if __name__ == "__main__":
    sys.exit(main())
