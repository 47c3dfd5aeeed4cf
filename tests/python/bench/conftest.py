"""Fixtures of the scenario-runner tests: the build directory ($CRANE_BUILD, default <repo>/build).
A missing build is an error saying how to build, not a skip."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from cranebench.paths import ROOT


@pytest.fixture(scope="session")
def build() -> Path:
    b = Path(os.environ.get("CRANE_BUILD", ROOT / "build"))
    b = b if b.is_absolute() else ROOT / b
    for exe in ("crane-runtime", "crane-offline-loop"):
        if not (b / "bin" / exe).is_file():
            pytest.fail(f"{b / 'bin' / exe} missing: make build (or set CRANE_BUILD)")
    return b.resolve()
