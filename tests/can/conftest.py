"""Shared fixtures of the CAN tests.

Tests marked `vcan` need a real vcan0 (tools/vcan-vm/with-vcan.sh provides one,
on the host or in the QEMU VM). With CRANE_REQUIRE_VCAN=1 (set by
tools/run_can_tests.sh) a missing vcan0 is a failure, never a silent skip.
"""
import os
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DBC = os.path.join(ROOT, "can", "crane.dbc")
BUILD = os.environ.get("CRANE_BUILD", os.path.join(ROOT, "build"))
TOOL = os.path.join(BUILD, "bin", "crane-can-tool")
IFACE = os.environ.get("CRANE_VCAN_IFACE", "vcan0")


def pytest_configure(config):
    config.addinivalue_line("markers", "vcan: needs a real vcan interface (run via tools/run_can_tests.sh)")


def have_vcan() -> bool:
    return os.path.isdir(f"/sys/class/net/{IFACE}")


@pytest.fixture(scope="session")
def vcan_iface():
    """The vcan interface; fails (CRANE_REQUIRE_VCAN=1) or skips when it is missing."""
    if not have_vcan():
        msg = f"{IFACE} missing; run tools/run_can_tests.sh (host vcan or the QEMU VM)"
        if os.environ.get("CRANE_REQUIRE_VCAN") == "1":
            pytest.fail(msg)
        pytest.skip(msg)
    return IFACE


@pytest.fixture(scope="session")
def tool():
    if not os.access(TOOL, os.X_OK):
        pytest.fail(f"{TOOL} not built (cmake --build {BUILD}); set CRANE_BUILD")
    return TOOL


@pytest.fixture(scope="session")
def catalogue_cls():
    from cranecan.catalogue import Catalogue
    return Catalogue


def run_tool(*args, timeout=20):
    return subprocess.run([TOOL, *args], capture_output=True, text=True, timeout=timeout)
