"""Fault matrix, configuration rows (issue 7): every field of config/runtime.ini and config/crane.ini
set to a value outside what it allows. Needs no bus (runs on the host): `crane-runtime --check-config`
must exit 2 with an error naming the field and its allowed range (or choices), and a start on the
memory interface must refuse to run at all (no statistics: not one cycle, so nothing was sent).

The fields are read from the shipped files at collection, so a new key gets its row without an edit
here; the invalid value follows from the field's kind (a number far outside any range, an unknown
choice, a string over its length limit), not from the runtime's answer.
"""
from __future__ import annotations

import os
import re
import subprocess

import pytest

from conftest import ROOT

pytestmark = pytest.mark.host

import craneconfig

# every choice key of the one configuration schema (config/schema.toml)
CHOICES = {k.name for k in craneconfig.SCHEMA.keys if k.type == "choice"}
# string fields and their limits (docs/RUNTIME.md): one character over
TOO_LONG = {("can", "interface"): 16, ("lcm", "telemetry_channel"): 64, ("lcm", "events_channel"): 64,
            ("lcm", "command_channel"): 64}


def fields(path):
    out, sec = [], None
    with open(path) as f:
        for line in f:
            s = line.split(";", 1)[0].strip()
            m = re.fullmatch(r"\[(.+)\]", s)
            if m:
                sec = m[1]
            elif "=" in s:
                key, _, value = s.partition("=")
                out.append((sec, key.strip(), value.strip()))
    return out


# accepts any text: an unusable LCM URL is a run-time fault, the lcm_down row of the matrix. The
# obstacle polygons are read by lib's planner through crane-plan, not by the runtime yet (issue 13):
# crane-plan refuses a bad polygon naming it (tests/cli/test_cli_errors.sh).
NO_INVALID_VALUE = {("lcm", "url")} | {(k.section, k.name) for k in craneconfig.SCHEMA.keys
                                        if k.section.endswith(".obstacles") and k.type == "string"}


def cases():
    for name in ("runtime.ini", "crane.ini"):
        for sec, key, value in fields(os.path.join(ROOT, "config", name)):
            if (sec, key) not in NO_INVALID_VALUE:
                yield pytest.param(name, sec, key, value, id=f"{name}:{sec}.{key}")


def invalid(sec, key, value):
    if key in CHOICES:
        return "bogus"
    if (sec, key) in TOO_LONG:
        return "x" * TOO_LONG[(sec, key)]
    if (sec, key) == ("machine", "crane"):
        return "no-such-crane.ini"
    try:
        float(value)
    except ValueError:
        return None
    return "1e300"


def with_value(text, sec, key, value):
    out, cur = [], None
    for line in text.splitlines():
        m = re.match(r"\s*\[(.+)\]", line)
        if m:
            cur = m[1]
        elif cur == sec and re.match(rf"\s*{re.escape(key)}\s*=", line):
            line = f"{key} = {value}"
        out.append(line)
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("name,sec,key,value", list(cases()))
def test_invalid_field_is_rejected(tmp_path, build, matrix_row, name, sec, key, value):
    bad = invalid(sec, key, value)
    matrix_row.update(id=f"config:{name}:{sec}.{key}", fault=f"invalid [{sec}] {key} in {name}")
    assert bad is not None, f"[{sec}] {key} = {value!r}: no rule for an invalid value (add one above)"
    files = {n: open(os.path.join(ROOT, "config", n)).read() for n in ("runtime.ini", "crane.ini")}
    files[name] = with_value(files[name], sec, key, bad)
    for n, text in files.items():
        (tmp_path / n).write_text(text)
    ini = str(tmp_path / "runtime.ini")
    exe = os.path.join(build, "bin", "crane-runtime")
    chk = subprocess.run([exe, "--config", ini, "--check-config"], capture_output=True, text=True, timeout=60)
    stats = tmp_path / "stats.json"
    run = subprocess.run([exe, "--config", ini, "--interface", "memory", "--timebase", "lockstep", "--no-lcm",
                          "--cycles", "5", "--stats-json", str(stats)], capture_output=True, text=True, timeout=60)
    first = chk.stderr.strip().splitlines()[0] if chk.stderr.strip() else ""
    matrix_row["note"] = first.replace(str(tmp_path) + "/", "")
    assert chk.returncode == 2, chk.stdout + chk.stderr
    assert run.returncode == 2 and not stats.exists(), run.stderr
    if (sec, key) == ("machine", "crane"):
        assert f"{bad}: cannot open" in chk.stderr     # the error names the file, not the key
    else:
        assert f"[{sec}] {key}" in first, first
        assert re.search(r"allowed|longer than \d+ characters", first), first
        if bad == "1e300":
            assert re.search(r"allowed range \[[-+0-9.e]+, [-+0-9.e]+\]", first), first
