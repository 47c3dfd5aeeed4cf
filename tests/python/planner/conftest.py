"""Shared fixtures for the planner tests: locating and running the crane-plan CLI.

The CLI is found under $CRANE_BUILD/bin (the Makefile sets CRANE_BUILD=build); without the variable
the default is <repo>/build. The tests never build anything themselves: a missing binary is an
error that says how to build it, not a skip (a suite that silently skips cannot fail).
"""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]


def _cli_path() -> Path:
    build = Path(os.environ.get("CRANE_BUILD", ROOT / "build"))
    if not build.is_absolute():
        build = ROOT / build
    return build / "bin" / "crane-plan"


class CranePlan:
    """Runs crane-plan; CSV output comes back as {column: float64 array} (correctly rounded: %.17g
    round-trips through Python's float())."""

    def __init__(self, exe: Path):
        self.exe = exe

    @staticmethod
    def _args(machine: str, opts: dict) -> list[str]:
        args = [machine]
        for key, val in opts.items():
            args += [f"--{key}", val if isinstance(val, str) else repr(float(val))]
        return args

    def run(self, machine: str, **opts) -> subprocess.CompletedProcess:
        return subprocess.run([str(self.exe), *self._args(machine, opts)], capture_output=True,
                              text=True, timeout=120, check=False)

    def csv(self, machine: str, **opts) -> dict[str, np.ndarray]:
        proc = self.run(machine, **opts)
        if proc.returncode != 0:
            raise AssertionError(f"crane-plan {machine} {opts} failed ({proc.returncode}): {proc.stderr}")
        lines = proc.stdout.strip().split("\n")
        header = lines[0].split(",")
        data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
        return {name: data[:, i] for i, name in enumerate(header)}

    def json(self, machine: str, **opts) -> dict:
        proc = self.run(machine, format="json", **opts)
        if proc.returncode != 0:
            raise AssertionError(f"crane-plan {machine} {opts} failed ({proc.returncode}): {proc.stderr}")
        return json.loads(proc.stdout)


@pytest.fixture(scope="session")
def crane_plan() -> CranePlan:
    exe = _cli_path()
    if not exe.is_file():
        pytest.fail(f"{exe} not found: build first (make build, or cmake -S . -B build && cmake --build build) "
                    "or point CRANE_BUILD at the build directory")
    return CranePlan(exe)
