"""Every console script of pyproject.toml answers --help (exit 0, its usage on stdout).

argparse formats help strings with %-interpolation, so a '%' in a generated help text (a case named
"cell+5%") crashes --help and nothing else: this is the only test that reaches that code path."""
from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_help(name):
    module, _, func = SCRIPTS[name].partition(":")
    code = f"import sys, {module} as m; sys.argv[0] = {name!r}; sys.exit(m.{func}(['--help']))"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "usage:" in p.stdout
