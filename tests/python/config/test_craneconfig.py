"""craneconfig and gen_config.py: one schema (config/schema.toml) for crane.ini and runtime.ini.

Run with PYTHONPATH=config:can/python:. (until the project is an installed package)."""
from __future__ import annotations

import configparser
import re
import subprocess
import sys
from pathlib import Path

import pytest

import craneconfig as cc
from craneconfig import SCHEMA, ConfigError

ROOT = Path(__file__).resolve().parents[3]
CRANE_INI = ROOT / "config" / "crane.ini"
RUNTIME_INI = ROOT / "config" / "runtime.ini"
GEN = ROOT / "config" / "gen_config.py"


def _gen(*args, cwd=None) -> subprocess.CompletedProcess:
    # plain python3 semantics: the script's directory (config/) is what puts craneconfig on the path
    return subprocess.run([sys.executable, "-E", str(GEN), *args], capture_output=True, text=True, check=True,
                          cwd=cwd)


def _independent_crane() -> configparser.ConfigParser:
    """crane.ini read without craneconfig: the expectation the readers are compared against."""
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cp.optionxform = str
    cp.read(CRANE_INI, encoding="utf-8")
    return cp


# ------------------------------------------------------------------------------------------ docs
def test_config_md_is_fresh():
    """docs/CONFIG.md is the generator's output for the current schema (regenerate: gen_config.py docs)."""
    committed = (ROOT / "docs" / "CONFIG.md").read_text(encoding="utf-8")
    assert _gen("docs").stdout == committed, "docs/CONFIG.md is stale: python3 config/gen_config.py docs docs/CONFIG.md"


def test_config_md_lists_every_key():
    text = (ROOT / "docs" / "CONFIG.md").read_text(encoding="utf-8")
    for k in SCHEMA.keys:
        section = text.split(f"### [{k.section}]\n", 1)[1].split("\n### ", 1)[0]
        assert f"| `{k.name}` | {k.type} |" in section, k.qualname


# ------------------------------------------------------------------------------- schema vs files
def test_schema_covers_the_shipped_files_exactly():
    cp = _independent_crane()
    in_file = {(s, k) for s in cp.sections() for k in cp[s]}
    assert in_file == {(k.section, k.name) for k in SCHEMA.keys_of("crane")}
    rt = configparser.ConfigParser(inline_comment_prefixes=(";",), interpolation=None)
    rt.optionxform = str
    rt.read(RUNTIME_INI, encoding="utf-8")
    in_rt = {(s, k) for s in rt.sections() for k in rt[s]}
    assert in_rt <= {(k.section, k.name) for k in SCHEMA.keys_of("runtime")}


def test_node_ids_are_not_restated():
    """The schema gives node_* keys the DBC's value; the numbers live in can/crane.dbc only."""
    nodes = [k for k in SCHEMA.keys_of("runtime", "can") if k.name.startswith("node_")]
    assert nodes and all(k.default_kind == "dbc" for k in nodes)
    assert "NodeId" not in (ROOT / "config" / "schema.toml").read_text(encoding="utf-8")


# ---------------------------------------------------------------------------- generated C
def test_c_key_table_uses_designated_initializers(tmp_path):
    _gen("c-keys", str(tmp_path))
    c = (tmp_path / "config_schema.c").read_text()
    h = (tmp_path / "config_schema.h").read_text()
    rows = re.findall(r"^    \[(CRANE_CFG_KEY_\w+)\] = \{", c, re.M)
    enum = re.findall(r"^    (CRANE_CFG_KEY_\w+)(?: = 0)?, /\*", h, re.M)
    assert len(rows) == len(SCHEMA.keys) == len(set(rows))
    assert set(rows) == set(enum)
    assert "[CRANE_CFG_KEY_PERIOD] = {" in c
    # node IDs: the catalogue's macros, never a number
    for k in SCHEMA.keys_of("runtime", "can"):
        if k.name.startswith("node_"):
            row = next(line for line in c.splitlines() if f"[CRANE_CFG_KEY_{k.name.upper()}]" in line)
            assert f".def = (double)CRANE_NODE_{k.name[5:].upper()}," in row


def test_lib_defaults_take_crane_ini_values(tmp_path):
    """Every value of lib/'s compiled-in defaults is crane.ini's (read independently), pivot A derived."""
    out = tmp_path / "crane_defaults.c"
    _gen("lib-defaults", str(CRANE_INI), str(out))
    src = out.read_text()
    cp = _independent_crane()
    got = dict(re.findall(r"machine->(\w+\.\w+) = ([^;]+);", src))
    for sec in ("bridge", "harbour"):
        for name, v in cp[sec].items():
            field = f"{sec}.{name}"
            if field in got and SCHEMA.key("crane", sec, name).type == "choice":
                # a choice is lib's enum constant CRANE_<KEY>_<CHOICE>
                assert got[field] == f"CRANE_{name.upper()}_{v.upper()}", field
            elif field in got:
                assert float(got[field]) == float(v), field
    h = cp["harbour"]
    assert float(got["harbour.x_A"]) == float(h["xk"]) + float(h["a"])
    assert float(got["harbour.z_A"]) == float(h["zk"]) + float(h["b"])


def test_lib_defaults_reject_a_bad_crane_ini(tmp_path):
    bad = tmp_path / "crane.ini"
    bad.write_text(CRANE_INI.read_text().replace("g = 9.81 ", "g = 1.0 ", 1))
    r = subprocess.run([sys.executable, "-E", str(GEN), "lib-defaults", str(bad), str(tmp_path / "x.c")],
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert "[bridge] g = 1 outside the allowed range [9.7, 10] m/s^2" in r.stderr


# -------------------------------------------------------------------------------- derived values
def test_pivot_a():
    """The same expectation as tests/runtime/test_runtime_config.c (test_harbour): A = (xk + a, zk + b)."""
    h = _independent_crane()["harbour"]
    expect = (float(h["xk"]) + float(h["a"]), float(h["zk"]) + float(h["b"]))
    assert expect == (32.0, 12.0)
    crane = cc.load_crane(CRANE_INI)
    assert cc.pivot_a(crane.harbour) == expect
    assert (crane.derived["harbour"]["x_A"], crane.derived["harbour"]["z_A"]) == expect
    from sim_plant.params import load_crane
    assert load_crane("harbour", CRANE_INI).pivot == expect


# ------------------------------------------------------------------------------------- loading
def test_load_shipped_files():
    rt = cc.load_runtime(RUNTIME_INI)
    cp = _independent_crane()
    assert rt.machine.kind == "bridge"
    assert rt.runtime.period == 0.010
    assert rt.cycle.hopper_x == float(cp["bridge"]["xk"])       # derived default
    assert rt.cycle.transfer_tc == float(cp["bridge"]["tc"])
    assert rt.cycle.return_tc == rt.cycle.transfer_tc
    assert rt.cycle.empty_grab_mass == 5000.0
    assert rt.can.interface == "vcan0"
    assert rt.crane.bridge.m == float(cp["bridge"]["m"]) and rt.crane.harbour is None
    assert rt.lines["runtime.period"] == 12


def test_sections_are_dataclasses():
    import dataclasses
    cls = cc.section_class("runtime", "safety")
    assert dataclasses.is_dataclass(cls)
    assert cls().ramp_cycles == 50 and cls().trolley_hold == "zero"
    with pytest.raises(dataclasses.FrozenInstanceError):
        cls().ramp_cycles = 1


# The same messages as the runtime's (tests/runtime/test_runtime_config.c).
BASE = "[machine]\nkind = bridge\ncrane = crane.ini\n"


@pytest.mark.parametrize("extra, needle", [
    ("[runtime]\nperiod = 0.03\n", "runtime.ini:5: [runtime] period = 0.03 outside the allowed range [0.001, 0.02] s"),
    ("[runtime]\nperiod = 10 kg\n", "runtime.ini:5: [runtime] period = '10 kg': wrong unit; allowed [0.001, 0.02] s"),
    ("[runtime]\nperiod = fast\n", "not a finite number"),
    ("[runtime]\nperiod = 0.01\nperiod = 0.01\n", "runtime.ini:6: duplicate key [runtime] period (first set on line 5)"),
    ("[runtime]\nperoid = 0.01\n", "runtime.ini:5: unknown key peroid in [runtime]"),
    ("[bridge]\nzt = 1\n", "unknown section [bridge]"),
    ("[runtime]\ntimebase = fast\n", "allowed realtime|lockstep"),
    ("[safety]\nramp_cycles = 2.5\n", "not an integer"),
    ("[cycle]\nempty_grab_mass = 20000\n", "empty_grab_mass = 20000 kg: allowed [1, 12500] kg"),
    ("[runtime]\nlockstep_timeout = 0.01\nperiod = 0.02\n", "lockstep_timeout = 0.01 s: allowed [0.02, 60] s"),
    ("[control]\nq_angle = 1e13\n", "runtime.ini:5: [control] q_angle = 1e+13 outside the allowed range [0, 1e+12]"),
])
def test_errors_match_the_runtime(tmp_path, extra, needle):
    (tmp_path / "crane.ini").write_text(CRANE_INI.read_text())
    p = tmp_path / "runtime.ini"
    p.write_text(BASE + extra)
    with pytest.raises(ConfigError) as e:
        cc.load_runtime(p)
    assert needle.replace("runtime.ini", str(p)) in str(e.value)


def test_dbc_node_ids():
    pytest.importorskip("cantools")
    assert cc.validate("can", "node_hoist", 5) == 5
    with pytest.raises(ConfigError, match=r"\[can\] node_hoist = 7: the catalogue \(can/crane.dbc\) fixes it to 5"):
        cc.validate("can", "node_hoist", 7)


def test_missing_file_is_one_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot open"):
        cc.load_runtime(tmp_path / "none.ini")
    (tmp_path / "rt.ini").write_text("[machine]\nkind = harbour\ncrane = nope.ini\n")
    with pytest.raises(ConfigError, match=r"nope.ini: cannot open: fix \[machine\] crane"):
        cc.load_runtime(tmp_path / "rt.ini")


def test_validate_names_everything():
    with pytest.raises(ConfigError) as e:
        cc.validate("runtime", "period", 0.5)
    err = e.value
    assert (err.file, err.section, err.key, err.value) == ("runtime.ini", "runtime", "period", 0.5)
    assert err.allowed == "[0.001, 0.02] s"
    with pytest.raises(ConfigError, match=r"\[control\] reference = 'fast': allowed optimal\|trapezoid\|zv\|zvd"):
        cc.validate("control", "reference", "fast")
    with pytest.raises(ConfigError, match="unknown key nope in \\[runtime\\]"):
        cc.validate("runtime", "nope", 1)
    with pytest.raises(ConfigError, match=r"\[harbour\] g = 1 outside the allowed range \[9.7, 10\] m/s\^2"):
        cc.validate("harbour", "g", 1.0, file="crane")
    assert cc.validate("runtime", "period", "10 ms") == pytest.approx(0.01)


# ---------------------------------------------------------------------------------------- writing
def _count(text: str, section: str, key: str) -> int:
    cur, n = None, 0
    for line in text.splitlines():
        if line.startswith("["):
            cur = line.strip("[]")
        elif cur == section and line.split("=")[0].strip() == key:
            n += 1
    return n


def test_render_override_replaces(tmp_path):
    text = cc.render_runtime_ini({"cycle.dwell": 5.0, "runtime": {"period": 0.02}}, base=RUNTIME_INI)
    assert _count(text, "cycle", "dwell") == 1 and _count(text, "runtime", "period") == 1
    p = tmp_path / "rt.ini"
    p.write_text(text)
    rt = cc.load_runtime(p)
    assert rt.cycle.dwell == 5.0 and rt.runtime.period == 0.02
    shipped = cc.load_runtime(RUNTIME_INI)
    assert rt.control == shipped.control and rt.safety == shipped.safety     # the rest is the base's
    assert Path(rt.machine.crane).is_absolute()


def test_render_from_schema_defaults(tmp_path):
    p = cc.write_runtime_ini(tmp_path / "rt.ini", {"machine.kind": "harbour", "machine.crane": str(CRANE_INI),
                                                   "runtime.timebase": "lockstep", "cycle.transfer_tc": 15.0},
                             header="a test run")
    text = p.read_text()
    assert text.startswith("; a test run\n")
    rt = cc.load_runtime(p)
    assert rt.machine.kind == "harbour" and rt.runtime.timebase == "lockstep"
    assert rt.cycle.transfer_tc == 15.0 and rt.cycle.return_tc == 15.0
    for k in SCHEMA.keys_of("runtime"):                     # every schema default, each key once
        assert _count(text, k.section, k.name) == (1 if k.default_kind == "value" or k.qualname in (
            "machine.kind", "machine.crane", "cycle.transfer_tc") else 0), k.qualname
    assert rt.safety == cc.section_class("runtime", "safety")()


@pytest.mark.parametrize("values, needle", [
    ({"runtime.peroid": 0.01}, "unknown key peroid in [runtime]"),
    ({"nosuch.key": 1}, "unknown section [nosuch] (key key)"),
    ({"runtime.period": 0.5}, "[runtime] period = 0.5 outside the allowed range [0.001, 0.02] s"),
    ({"safety.ramp_cycles": 2.5}, "not an integer"),
    ({"control.feedback": "yes"}, "[control] feedback = 'yes': allowed on|off"),
    ({"runtime.period": 0.02, "runtime.lockstep_timeout": 0.01}, "lockstep_timeout = 0.01 s: allowed [0.02, 60] s"),
])
def test_render_rejects(values, needle):
    with pytest.raises(ConfigError) as e:
        cc.render_runtime_ini(values, base=RUNTIME_INI)
    assert needle in str(e.value)


def test_render_requires_machine():
    with pytest.raises(ConfigError, match=r"missing key \[machine\] kind"):
        cc.render_runtime_ini({"runtime.period": 0.01})
