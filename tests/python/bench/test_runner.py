"""crane-scenario (cranebench.scenario), the one runtime.ini writer (cranebench.runini) and the
summary's metrics (cranebench.analysis)."""
from __future__ import annotations

import configparser
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from cranebench import analysis, bench_control, closed_loop, offline_loop, runini
from cranebench import scenario as runner
from cranebench.paths import CRANE_INI, ROOT

CRANE_SCENARIO = Path(sys.executable).parent / "crane-scenario"


def _strict(path: Path) -> configparser.ConfigParser:
    """Parsed like the runtime does it: a duplicate section or key is an error."""
    cp = configparser.ConfigParser(strict=True, inline_comment_prefixes=(";",), interpolation=None)
    cp.read(path, encoding="utf-8")
    return cp


# ------------------------------------------------------------------------------------------ runini
def test_override_replaces_a_written_key(tmp_path):
    p = runini.write_runtime_ini(tmp_path / "r.ini", {"control": {"feedback": "off", "hold_time": 0.0}},
                                 {"control": {"feedback": "on"}, "safety": {"ramp_cycles": 40}})
    text = p.read_text()
    assert len(re.findall(r"^feedback\s*=", text, re.M)) == 1
    cp = _strict(p)
    assert cp["control"]["feedback"] == "on" and cp["control"]["hold_time"] == "0.0"
    assert cp["safety"]["ramp_cycles"] == "40"


@pytest.mark.parametrize("ov, named", [
    ({"control": {"feedbak": "on"}}, "runtime_ini.control.feedbak = 'on'"),
    ({"contrl": {"feedback": "on"}}, "runtime_ini.contrl = "),
    ({"control": {"feedback": [1]}}, "runtime_ini.control.feedback = [1]"),
])
def test_bad_override_is_named(ov, named):
    with pytest.raises(runini.IniError) as e:
        runini.check_overrides(ov, runini.RUNTIME_INI, "runtime_ini")
    assert named in str(e.value)


def test_crane_ini_copy_replaces_only_that_section(tmp_path):
    p = runini.write_crane_ini(tmp_path / "c.ini", {"bridge": {"m": 15000.0}})
    ref, new = closed_loop.crane_section("bridge"), closed_loop.crane_section("bridge", p)
    assert new["m"] == 15000.0 and {k: v for k, v in new.items() if k != "m"} == \
        {k: v for k, v in ref.items() if k != "m"}
    assert closed_loop.crane_section("harbour", p) == closed_loop.crane_section("harbour", CRANE_INI)


def test_offline_loop_ini_option_replaces_the_key(tmp_path, build):
    """Issue 17 item 6: --ini for a key the tool writes itself replaces it (no duplicate key)."""
    rc = offline_loop.main(["--build", str(build), "--out", str(tmp_path), "--cycles", "1",
                            "--ini", "feedback=off", "--ini", "control.hold_time=1", "--ini", "safety.ramp_cycles=40"])
    assert rc == 0
    cp = _strict(tmp_path / "offline_runtime.ini")
    assert cp["control"]["feedback"] == "off" and cp["control"]["hold_time"] == "1"
    assert cp["safety"]["ramp_cycles"] == "40"


# ------------------------------------------------------------------------------------ bad scenarios
BAD = [
    ({"machine": "bridge", "colour": 1}, ["colour", "allowed"]),
    ({"machine": "crane"}, ["machine = 'crane'", "bridge"]),
    ({"machine": "bridge", "period": "fast"}, ["period = 'fast'", "number"]),
    ({"machine": "bridge", "cycles": {"count": 5}}, ["cycles.count = 5", "[1, 3]"]),
    ({"machine": "bridge", "plant": {"wind": {"mean": 1e9}}}, ["wind.mean = 1000000000.0", "[-100000.0, 100000.0]"]),
    ({"machine": "bridge", "runtime_ini": {"control": {"feedbak": "on"}}}, ["runtime_ini.control.feedbak = 'on'"]),
    ({"machine": "bridge", "runtime_ini": {"runtime": {"period": 0.01}}}, ["runtime_ini.runtime.period", "use period"]),
    ({"machine": "bridge", "runtime_ini": {"runtime": {"overrun_fault_cycles": 100000}}},
     ["overrun_fault_cycles = 100000", "[1, 1000]"]),
    ({"machine": "bridge", "plant": {"drives": {"trolley": {"tau": 0.002}}}},
     ["drives.trolley.tau = 0.002", "smallest tau", "substeps >= 4"]),
    ({"machine": "bridge", "crane_ini": {"bridge": {"mass": 1.0}}}, ["crane_ini.bridge.mass = 1.0"]),
]


@pytest.mark.parametrize("doc, named", BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_scenario_exits_2_naming_key_value_range(tmp_path, build, doc, named):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    r = subprocess.run([str(CRANE_SCENARIO), "run", str(f), "--out", str(tmp_path / "out"), "--build", str(build)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    for s in named:
        assert s in r.stderr
    assert "Traceback" not in r.stderr


def test_example_scenarios_and_bench_scenarios_validate():
    files = sorted((ROOT / "bench" / "scenarios").glob("*.*"))
    assert {f.stem for f in files} >= {"bridge_nominal", "bridge_gust_noise", "harbour_nominal"}
    for f in files:
        runner.load(f)
    for m in bench_control.METHODS:
        for c in bench_control.CASES:
            doc = bench_control.scenario(m, c)
            runner.validate(doc, "bench", doc["name"])


def test_bench_ini_overrides_merge_into_every_run():
    ini = bench_control.parse_ini(["cycle.start_window=0.4", "control.discharge_hold=friction_aware"])
    assert ini == {"cycle": {"start_window": 0.4}, "control": {"discharge_hold": "friction_aware"}}
    doc = bench_control.scenario("ff+fb", "noise", ini=ini)
    # the method's own [control] keys stay, the overrides join them
    assert doc["runtime_ini"]["control"] == {**bench_control.METHODS["ff+fb"], "discharge_hold": "friction_aware"}
    assert doc["runtime_ini"]["cycle"] == {**bench_control.WRONG_MODEL_INI["cycle"], "start_window": 0.4}
    runner.validate(doc, "bench", doc["name"])
    # the method's table is not modified by a run's overrides
    assert "discharge_hold" not in bench_control.METHODS["ff+fb"]


@pytest.mark.parametrize("bad", ["start_window=0.4", "cycle.=1", ".x=1", "cycle.start_window"])
def test_bench_bad_ini_override_is_named(bad):
    with pytest.raises(SystemExit, match="SECTION.KEY=VALUE"):
        bench_control.parse_ini([bad])


def test_setpoint_rate_rms_of_known_signals():
    import numpy as np
    T = 0.02
    n = 501
    t = np.arange(n) * T
    run = {"machine": "bridge", "period": T}
    # a ramp of 3 kN/s: every scan's rate is the slope
    r = analysis.setpoint_rate_rms(run, {"trolley_command": 3000.0 * t}, 0, n - 1)
    assert r["trolley_force_N_s"] == pytest.approx(3000.0, rel=1e-12)
    # one step of 1 kN among n - 1 differences: (1 kN / T) / sqrt(n - 1)
    u = np.where(t >= 5.0, 1000.0, 0.0)
    r = analysis.setpoint_rate_rms(run, {"trolley_command": u}, 0, n - 1)
    assert r["trolley_force_N_s"] == pytest.approx(1000.0 / T / np.sqrt(n - 1), rel=1e-12)
    # the window: the step outside it does not count
    r = analysis.setpoint_rate_rms(run, {"trolley_command": u}, 0, 200)
    assert r["trolley_force_N_s"] == 0.0
    # the harbour crane: both torques, each on its own
    h = analysis.setpoint_rate_rms({"machine": "harbour", "period": T},
                                   {"jib_command": 2.0 * t, "lever_command": -5.0 * t}, 0, n - 1)
    assert h == pytest.approx({"jib_torque_Nm_s": 2.0, "lever_torque_Nm_s": 5.0}, rel=1e-12)


# ------------------------------------------------------------------------------ an offline run
CANDUMP = re.compile(r"^\(\d{10}\.\d{6}\) vcan0 [0-9A-F]{3}#(?:[0-9A-F]{2}){0,8}$")


@pytest.fixture(scope="module")
def offline_run(tmp_path_factory, build):
    out = tmp_path_factory.mktemp("scn")
    f = out / "one.toml"
    f.write_text('machine = "bridge"\n[cycles]\ncount = 1\n[runtime_ini.control]\nfeedback = "on"\nhold_time = 2.0\n')
    r = subprocess.run([str(CRANE_SCENARIO), "run", str(f), "--out", str(out), "--candump", "--build", str(build)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return out, json.loads((out / "summary.json").read_text())


def test_summary_has_the_demo_schema(offline_run):
    _, s = offline_run
    assert {"exit_code", "wall_s", "feedback", "period_s", "plant_substeps", "machines"} <= set(s)
    m = s["machines"]["bridge"]
    assert {"phases", "final_phase", "cause", "frames", "telemetry", "timing", "cycle_time_s"} <= set(m)
    assert [p["phase"] for p in m["phases"]] == ["transfer", "discharge", "return"]
    assert m["final_phase"] == "WAIT_HANDOVER" and m["cause"] == "none"
    t = m["phases"][0]
    for k in ("residual_sway_deg", "residual_sway_cm", "position_error_x_m", "position_error_z_m",
              "residual_sway_deg_5s", "position_error_m_5s", "peak", "energy_abs_J"):
        assert t[k] is not None
    assert t["residual_sway_deg"] < 0.5 and t["position_error_m"] < 0.05


def test_discharge_has_no_plus_5s_into_the_next_move(offline_run):
    """Issue 17 item 9: DISCHARGE ends when the return starts; its +5 s would be the next move."""
    _, s = offline_run
    ph = {p["phase"]: p for p in s["machines"]["bridge"]["phases"]}
    d = ph["discharge"]
    assert d["residual_sway_deg_5s"] is None and d["position_error_m_5s"] is None
    assert "next move" in d["window_5s_note"] and not d["window_5s_complete"]
    assert ph["return"]["residual_sway_deg_5s"] is not None      # HANDBACK + settle follow: at rest


def test_candump_log_of_the_pipe(offline_run):
    out, s = offline_run
    lines = (out / "one_candump.log").read_text().splitlines()
    assert lines and all(CANDUMP.match(x) for x in lines)
    ids = {x.split()[2].split("#")[0] for x in lines}
    assert {"080", "202"} <= ids          # the runtime's SYNC and trolley setpoint are in the log
    f = s["machines"]["bridge"]["frames"]
    assert len(lines) == f["runtime_sent"] + f["runtime_received"] > 0     # both directions of the pipe
    assert s["machines"]["bridge"]["candump"]["frames"] == len(lines) == \
        s["machines"]["bridge"]["candump"]["frames_sent_on_bus"]
    stamps = [float(x[1:18]) for x in lines]
    assert stamps == sorted(stamps) and stamps[-1] <= s["machines"]["bridge"]["simulated_s"]


# ----------------------------------------------------------------------------------- one source
def _c_names(array: str) -> list[str]:
    # the sequencer's files (program.c, program_check.c: the arrays live in one of them)
    src = "".join(f.read_text() for f in sorted((ROOT / "runtime" / "src").glob("program*.c")))
    body = re.search(array + r"\[[^\]]*\]\s*=\s*\{(.*?)\};", src, re.S).group(1)
    return re.findall(r'"([^"]*)"', body)


def test_phase_and_cause_names_are_the_runtimes():
    assert list(closed_loop.PHASES) == _c_names("PHASE_NAMES")
    assert list(closed_loop.CAUSES) == _c_names("CAUSE_NAMES")


def test_telemetry_gap_is_reported_loudly(capsys):
    """Issue 17 item 8: a gap in the LCM telemetry's sequence is a WARNING, not a silent number."""
    summary = {"machine": "bridge", "scan_cycles": 100, "telemetry": {"messages_logged": 98, "sequence_gaps": 2}}
    assert analysis.warn_telemetry(summary, "demo") == 1
    err = capsys.readouterr().err
    assert "WARNING" in err and "2 sequence gap" in err
    ok = {"machine": "bridge", "scan_cycles": 100, "telemetry": {"messages_logged": 100, "sequence_gaps": 0}}
    assert analysis.telemetry_problems(ok) == []
