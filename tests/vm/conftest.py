"""vcan integration tests of crane-runtime: they need a real vcan0 (the project's QEMU VM).

Run:  tools/vcan-vm/with-vcan.sh .venv/bin/python -m pytest -q tests/vm
      (CRANE_BUILD=<build dir> selects the build; default build-test, then build).
Without vcan0 every test here is skipped with the reason. LCM multicast is only used where it
cannot leak: inside the VM (only lo exists) the multicast route is pointed at lo.
"""
from __future__ import annotations

import json
import os
import subprocess

import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"


def _vcan_present() -> bool:
    return os.path.isdir("/sys/class/net/vcan0")


def pytest_configure(config):
    config.addinivalue_line("markers", "host: needs no bus (runs on the host as well as in the VM)")


def pytest_collection_modifyitems(config, items):
    if _vcan_present():
        return
    skip = pytest.mark.skip(reason="vcan0 absent: run inside the vcan VM, "
                                   "tools/vcan-vm/with-vcan.sh .venv/bin/python -m pytest tests/vm")
    for item in items:
        if item.get_closest_marker("host") is None:
            item.add_marker(skip)


@pytest.fixture
def matrix_row(request):
    """A fault-matrix row: the test fills in what it measured; the verdict is pytest's (hook below)."""
    row: dict = {}
    request.node.matrix_row = row
    return row


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Appends each fault-matrix row with its outcome to $CRANE_FAULT_RESULTS/rows.jsonl
    (tools/cranebench/fault_matrix.py renders them into docs/RELIABILITY.md)."""
    rep = (yield).get_result()
    out = os.environ.get("CRANE_FAULT_RESULTS")
    row = getattr(item, "matrix_row", None)
    if not out or row is None or not (rep.when == "call" or (rep.when == "setup" and rep.skipped)):
        return
    if hasattr(rep, "wasxfail"):
        outcome = "xfail" if rep.skipped else "xpass"
    else:
        outcome = rep.outcome
    rec = dict(row, test=item.nodeid, outcome=outcome)
    if rep.failed and call.excinfo is not None:
        rec["error"] = str(call.excinfo.value).splitlines()[0][:300] if str(call.excinfo.value) else call.excinfo.typename
    if hasattr(rep, "wasxfail"):
        rec["xfail_reason"] = rep.wasxfail
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "rows.jsonl"), "a") as f:
        f.write(json.dumps(rec) + "\n")


def _build_dir() -> str:
    for cand in (os.environ.get("CRANE_BUILD"), os.path.join(ROOT, "build-test"), os.path.join(ROOT, "build")):
        if cand and os.path.exists(os.path.join(cand, "bin", "crane-runtime")):
            return cand
    pytest.skip("crane-runtime not built (set CRANE_BUILD)")
    return ""


@pytest.fixture(scope="session")
def build():
    b = _build_dir()
    from cranebench import lcmtypes
    lcmtypes.load(b)      # the generated craneruntime package of this build: import craneruntime works
    return b


@pytest.fixture(scope="session")
def vcan1():
    """The runtime's side of the fault gateway (the plant stays on vcan0)."""
    if not os.path.isdir("/sys/class/net/vcan1"):
        subprocess.run(["ip", "link", "add", "dev", "vcan1", "type", "vcan"], check=True)
    subprocess.run(["ip", "link", "set", "up", "vcan1"], check=True)
    return "vcan1"


@pytest.fixture(scope="session")
def lcm_env():
    """LCM multicast only where it cannot leak: the VM (lo only) or a namespace the caller made."""
    if os.environ.get("VCAN_VM") != "1" and not os.environ.get("CRANE_TEST_NETNS"):
        pytest.skip("LCM multicast only inside the vcan VM or a test network namespace")
    subprocess.run(["ip", "link", "set", "lo", "up"], check=False)
    r = subprocess.run(["ip", "route", "show", "224.0.0.0/4"], capture_output=True, text=True)
    if "lo" not in r.stdout:
        subprocess.run(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)
    env = dict(os.environ, LCM_DEFAULT_URL=LCM_URL)
    return env
