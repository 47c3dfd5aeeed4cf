"""Scenario validation messages, CLI --help / bad arguments, SIGTERM, trace + summary."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sim_plant.params import default_params
from sim_plant.scenario import ScenarioError, load_scenario, load_scenario_data

ROOT = Path(__file__).resolve().parents[3]
PY = sys.executable


@pytest.mark.parametrize("data,msg", [
    ({"wind": {"gust": [{"start": 1.0, "duration": 2.0, "amplitude": 1e6}]}},
     "s.toml: wind.gust[0].amplitude = 1000000.0 is out of range [-100000.0, 100000.0] N"),
    ({"payload": {"mass": -5.0}}, "s.toml: payload.mass = -5.0 is out of range [1.0, 1000000.0] kg"),
    ({"payload": {"mass": "full"}}, "s.toml: payload.mass = 'full' must be a number"),
    ({"can": {"drop_probability": 1.5}}, "s.toml: can.drop_probability = 1.5 is out of range [0.0, 1.0]"),
    ({"can": {"delay_cycles": 2.5}}, "s.toml: can.delay_cycles = 2.5 must be an integer"),
    ({"rope": {"lenght_error": 0.1}}, "s.toml: unknown field rope.lenght_error (allowed: length_error)"),
    ({"drive_fault": [{"drive": "jib", "at": 1.0}]},
     "s.toml: drive_fault[0].drive = 'jib' is not a drive of the bridge (allowed: trolley, hoist)"),
    ({"drive_fault": [{"drive": "trolley"}]}, "s.toml: drive_fault[0].at is required"),
    ({"sensors": {"rope_angle": {"latency": -0.1}}},
     "s.toml: sensors.rope_angle.latency = -0.1 is out of range [0.0, 10.0] s"),
    ({"initial": {"phi": 0.3}}, "s.toml: initial.phi does not apply to the bridge"),
    ({"seed": True}, "s.toml: seed = True must be an integer"),
])
def test_scenario_errors_name_field_and_range(data, msg):
    with pytest.raises(ScenarioError) as e:
        load_scenario_data(data, default_params("bridge"), "s.toml")
    assert str(e.value) == msg


def test_scenario_file_applies(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('seed = 9\n[payload]\nmass = 4000.0\n[rope]\nlength_error = 0.25\n'
                 '[[wind.gust]]\nstart = 1.0\nduration = 2.0\namplitude = 500.0\n'
                 '[[drive_fault]]\ndrive = "hoist"\nat = 3.0\n[drives.trolley]\nwatchdog = 0.1\n')
    scn = load_scenario(f, default_params("bridge"))
    assert scn.params.seed == 9 and scn.params.mass == 4000.0 and scn.params.rope_length_error == 0.25
    assert scn.params.drives["trolley"].watchdog == 0.1
    assert scn.disturbances.wind.force(2.0) == pytest.approx(500.0)   # gust peak at mid-duration
    assert scn.disturbances.drive_faults[0].drive == "hoist"
    assert default_params("bridge").drives["trolley"].watchdog == 0.05  # defaults untouched
    bad = tmp_path / "b.toml"
    bad.write_text("[payload\nmass = 1")
    with pytest.raises(ScenarioError, match=r"b.toml: syntax error"):
        load_scenario(bad, default_params("bridge"))


def run_cli(*args, **kw):
    return subprocess.run([PY, "-m", "sim_plant", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=60, **kw)


def test_cli_help():
    r = run_cli("--help")
    assert r.returncode == 0
    for word in ("--machine", "--channel", "--mode", "--scenario", "lockstep", "freerun"):
        assert word in r.stdout


@pytest.mark.parametrize("args,needle", [
    (["--machine", "crane"], "argument --machine: invalid choice: 'crane'"),
    ([], "the following arguments are required: --machine"),
    (["--machine", "bridge", "--cycle", "5"], "argument --cycle: 5 is out of range [0.0001, 1.0] s"),
    (["--machine", "bridge", "--substeps", "x"], "argument --substeps: 'x' is not an integer"),
    (["--machine", "bridge", "--payload-mass", "0"], "argument --payload-mass: 0 is out of range [1.0, 1000000.0] kg"),
    (["--machine", "bridge", "--scenario", "/nonexistent.toml"], "/nonexistent.toml: cannot read scenario file"),
])
def test_cli_bad_arguments_exit_2(args, needle):
    r = run_cli(*args)
    assert r.returncode == 2
    assert needle in r.stderr


def test_cli_bad_scenario_exit_2(tmp_path):
    f = tmp_path / "s.json"
    f.write_text(json.dumps({"wind": {"mean": 1e9}}))
    r = run_cli("--machine", "harbour", "--scenario", str(f))
    assert r.returncode == 2
    assert f"{f}: wind.mean = 1000000000.0 is out of range [-100000.0, 100000.0] N" in r.stderr


def test_cli_freerun_sigterm_clean_exit_writes_trace_and_summary(tmp_path):
    """Free-running on python-can's virtual interface; SIGTERM -> exit 0, trace + summary."""
    trace = tmp_path / "t.npz"
    p = subprocess.Popen([PY, "-m", "sim_plant", "--machine", "bridge", "--interface", "virtual",
                          "--channel", "t", "--mode", "freerun", "--trace", str(trace)],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # SIGTERM only once its handler is installed (it says "ready" after that): the imports alone took
    # over 2 s on a loaded machine, and the default action then killed it (-15) before the test began
    head = []
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        line = p.stderr.readline()
        head.append(line)
        if not line or "sim_plant: ready" in line:
            break
    assert "sim_plant: ready" in head[-1], "".join(head)
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=30)
    err = "".join(head) + err
    assert p.returncode == 0, err
    import numpy as np
    a = np.load(trace)
    assert len(a["t"]) > 10 and np.all(np.diff(a["t"]) > 0)
    s = json.loads((tmp_path / "t_summary.json").read_text())
    assert s["phases"][0]["name"] == "transfer"
