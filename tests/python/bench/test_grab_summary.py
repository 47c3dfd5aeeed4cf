"""The demo's real grab cycle (issue 15) and its summary: per-cycle masses and cargo, tonnes and
cycles per hour (cranebench.analysis.grab_summary, cranebench.demo). One offline run (the demo's
bridge scenario over crane-offline-loop, two cycles); the assertions are relations between the
summary's fields and independent sources (the plant's own fill draws, the shipped runtime.ini), not
values the code produced."""
from __future__ import annotations

import math
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cranebench import analysis, demo, runini
from cranebench import scenario as runner
from cranebench.paths import ROOT

CYCLES = 2


@pytest.fixture(scope="module")
def real_run(build, tmp_path_factory):
    out = tmp_path_factory.mktemp("grab")
    doc = demo.real_cycle_scenario("bridge", 0.02, 2, "auto")
    doc["cycles"]["count"] = CYCLES
    scn = runner.validate(doc, "demo bridge", "bridge")
    spec = runner.prepare(scn, out)
    runner.check_config(spec, build)
    rc, wall, tels = runner.execute([spec], out, build, vcan=False)
    res = runner.summarise([spec], build, rc, wall, tels, vcan=False)
    return scn, spec, res["machines"]["bridge"], tels[spec["name"]]


def test_the_demo_runs_the_shipped_empty_grab_mass_with_the_load_cell(real_run):
    scn, spec, m, _ = real_run
    import craneconfig
    rt = craneconfig.load_runtime(Path(spec["ini"]))
    shipped = float(runini.reference_value("cycle", "empty_grab_mass"))
    assert rt.cycle.empty_grab_mass == shipped                     # not the full mass
    assert rt.cycle.empty_grab_mass < analysis.closed_loop.crane_section("bridge")["m"]
    assert rt.can.load_cell == "required" and rt.cycle.mass_source == "measured"
    assert scn["plant"]["grab"]["empty_mass"] == shipped             # the plant's empty grab is the same
    assert m["final_phase"] == "WAIT_HANDOVER", m.get("cause")
    assert all(p["ran"] for p in m["phases"])


def test_cargo_and_throughput_are_consistent(real_run):
    _, _, m, _ = real_run
    g = m["grab"]
    cyc = g["cycles"]
    assert len(cyc) == CYCLES and g["complete"] and g["cycles_counted"] == CYCLES
    assert g["cargo_kg"] == pytest.approx(sum(c["cargo_kg"] for c in cyc), rel=1e-12)
    assert g["time_s"] == pytest.approx(sum(c["cycle_period_s"] for c in cyc), rel=1e-12)
    assert g["tonnes_per_hour"] == pytest.approx(g["cargo_kg"] / 1e3 / (g["time_s"] / 3600.0), rel=1e-12)
    assert g["cycles_per_hour"] == pytest.approx(CYCLES / (g["time_s"] / 3600.0), rel=1e-12)
    assert g["tonnes_per_hour_rated"] == pytest.approx(g["rated_cargo_kg"] * g["cycles_per_hour"] / 1e3, rel=1e-12)
    for c in cyc:
        assert c["cargo_kg"] == pytest.approx(c["true_full_mass_kg"] - c["true_empty_mass_kg"], rel=1e-12)
        # the period holds the move, then at least the grab's closing on the next fill
        closing = float(real_run[0]["plant"]["grab"]["dig"]["closing_time"])
        assert c["cycle_period_s"] >= c["move_time_s"] + closing - 1e-9


def test_cargo_is_the_plants_drawn_fill(real_run):
    """Each cycle's cargo is the plant's own seeded draw, fill_k x rated cargo (crane.ini m - empty)."""
    scn, _, m, _ = real_run
    from sim_plant.grab import dig_sequence
    from sim_plant.params import default_params
    from sim_plant.scenario import load_scenario_data
    params = default_params("bridge")
    s = load_scenario_data(scn["plant"], params, "demo")
    draws = dig_sequence(s.params.seed, s.disturbances.grab.dig, CYCLES)
    rated = params.mass - scn["plant"]["grab"]["empty_mass"]
    assert m["grab"]["rated_cargo_kg"] == pytest.approx(rated)
    lo, hi = scn["plant"]["grab"]["dig"]["fill_min"], scn["plant"]["grab"]["dig"]["fill_max"]
    for c, (fill, _, _) in zip(m["grab"]["cycles"], draws):
        assert lo <= fill <= hi
        assert c["cargo_kg"] == pytest.approx(fill * rated, rel=1e-9)
        assert c["true_empty_mass_kg"] == pytest.approx(scn["plant"]["grab"]["empty_mass"], rel=1e-9)


def test_measured_mass_within_two_percent_at_every_handover(real_run):
    """Issue 15's target, on the runtime's own estimate (the offline telemetry's load_mass)."""
    _, _, m, _ = real_run
    for c in m["grab"]["cycles"]:
        assert c["measured_mass_source"] == "runtime"
        for k in ("full", "empty"):
            t, e = c[f"true_{k}_mass_kg"], c[f"measured_{k}_mass_kg"]
            assert abs(e - t) <= 0.02 * t, (c["cycle"], k, t, e)


def test_the_offline_telemetrys_estimate_is_valid_and_matches_the_readings(real_run):
    """The offline telemetry carries the runtime's estimate and its validity (load_mass,
    load_mass_valid, as the LCM telemetry over vcan does): valid at every transfer and return start,
    where the runtime took it; its value agrees with the mean of the load cell's readings over the
    runtime's window (the plant's trace, an independent source) to the noise of one window's mean."""
    _, spec, m, tel = real_run
    tr = dict(np.load(spec["trace"]))
    window = m["grab"]["load_window_cycles"]
    noise = 200.0 / 9.81 / math.sqrt(window)    # bridge_real_cycle.toml's 200 N rms, one window's mean [kg]
    for ph in m["phases"]:
        if ph["phase"] == "discharge":
            continue
        scan = int(round(ph["t_start"] / spec["period"]))
        row = int(np.nonzero(np.asarray(tel["cycle"]) == scan)[0][0])
        assert np.asarray(tel["load_mass_valid"])[row] == 1.0, (ph["cycle"], ph["phase"])
        rt, src = analysis.measured_mass(tr, tel, scan, window)
        rd, src2 = analysis.measured_mass(tr, None, scan, window)
        assert (src, src2) == ("runtime", "load cell readings")
        assert abs(rt - rd) <= 4.0 * noise + 0.001 * rt, (ph["cycle"], ph["phase"], rt, rd)


def _peer_noise_n() -> float:
    """CRANE_PEER_LOAD_NOISE_N, the memory peer's load-cell noise bound, from its header."""
    h = (ROOT / "runtime" / "include" / "craneruntime" / "memory_peer.h").read_text()
    return float(re.search(r"#define CRANE_PEER_LOAD_NOISE_N ([0-9.]+)", h).group(1))


def test_lcm_telemetry_carries_the_runtimes_mass_estimate(build, tmp_path):
    """crane-runtime's own LCM telemetry (telemetry.c, written by LCM's file provider) on the
    memory peer's load cell, read back by the summary's vcan reader: the estimate turns valid after
    one window of scans at rest, and at the transfer's and the return's start it is valid and equal
    to the peer's true mass (crane.ini m, then [cycle] empty_grab_mass) within the peer's bounded
    noise and the quantum's rounding, one window's mean of them (the mean cannot exceed the bound)."""
    import craneconfig
    src = (ROOT / "config" / "runtime.ini").read_text()
    # the peer's trolley has no friction: the runtime's friction feedforward off (test_runtime_cli.sh 7.)
    over = {"crane": str(ROOT / "config" / "crane.ini"), "rt_priority": "0", "load_cell": "required",
            "mass_source": "measured", "friction_coeff": "0.0", "friction_viscous": "0.0",
            "overrun_fault_cycles": "1000"}
    lines = []
    for line in src.splitlines():
        k = line.split("=")[0].strip()
        lines.append(f"{k} = {over.pop(k)}" if k in over and "=" in line else line)
    assert not over, over
    ini = tmp_path / "rt.ini"
    ini.write_text("\n".join(lines) + "\n")
    (tmp_path / "c.cmd").write_text("60 start 0 0 1\n")
    log = tmp_path / "t.lcmlog"
    env = {**os.environ, "LCM_DEFAULT_URL": f"file://{log}?mode=w"}
    subprocess.run([str(build / "bin" / "crane-runtime"), "--config", str(ini), "--interface", "memory",
                    "--timebase", "lockstep", "--cycles", "4500", "--commands", str(tmp_path / "c.cmd"),
                    "--quiet"], env=env, check=True, timeout=120)
    tel = analysis.load_telemetry(log, build)
    rt = craneconfig.load_runtime(ini)
    window = int(rt.cycle.load_window_cycles)
    full = float(analysis.closed_loop.crane_section("bridge")["m"])
    empty = float(rt.cycle.empty_grab_mass)
    valid = tel["load_mass_valid"] > 0.5
    assert int(tel["cycle"][np.argmax(valid)]) == window - 1         # scans 0 .. window - 1 at rest
    ph = tel["phase"].astype(int)
    starts = {int(ph[i + 1]): i + 1 for i in np.nonzero(np.diff(ph))[0]}
    bound = (_peer_noise_n() + 5.0) / 9.81 + 1e-4 * full             # + the residual sway's share
    for phase, true in ((1, full), (3, empty)):                      # TRANSFER_TO_HOPPER, RETURN_TO_VESSEL
        i = starts[phase]
        assert valid[i], phase
        assert abs(tel["load_mass"][i] - true) <= bound, (phase, tel["load_mass"][i], true)
        est, source = analysis.measured_mass({}, tel, int(tel["cycle"][i]), window)
        assert (est, source) == (tel["load_mass"][i], "runtime")
    assert int(ph[-1]) == 0                                          # the whole cycle ran: WAIT_HANDOVER


def test_throughput_side_by_side_keys():
    g = {"cycles": [{"move_time_s": 45.0}], "cycles_per_hour": 1.0, "tonnes_per_hour": 2.0,
         "tonnes_per_hour_rated": 3.0, "cargo_kg": 4.0, "time_s": 5.0, "cycles_counted": 1, "rated_cargo_kg": 6.0}
    res = {"machines": {"bridge": {"tc_s": 20.0, "grab": g}}, "shortest_cycle": {"tc_s": "auto", "grab": g}}
    t = demo.throughput(res)
    assert set(t) == {"shipped_tc", "shortest"}
    assert t["shipped_tc"]["tc"] == 20.0 and t["shortest"]["tc"] == "auto"
    assert t["shipped_tc"]["tonnes_per_hour"] == g["tonnes_per_hour"]


def test_the_demos_runs_the_real_cycle_and_its_shortest_cycle():
    """The bridge's two runs are the same real cycle (bridge_real_cycle.toml), the second at the
    runtime's shortest safe tc with the smooth programme and the cruise lift (the cycle of
    bridge_shortest_cruise.toml); both valid scenarios."""
    docs = {d["name"]: d for d in demo.closed_loop_docs(0.02, 2, "auto")}
    assert set(docs) == {"bridge", "harbour", demo.SHORTEST}
    base, short = docs["bridge"], docs[demo.SHORTEST]
    shipped = float(runini.reference_value("cycle", "empty_grab_mass"))
    for d in (base, short):
        runner.validate(d, d["name"], d["name"])
        assert d["runtime_ini"]["cycle"]["empty_grab_mass"] == shipped
        assert d["plant"]["grab"] == {**runner.read_file(demo.REAL_CYCLE)["plant"]["grab"], "empty_mass": shipped}
    assert "tc" not in base["cycles"] and "programme" not in base["runtime_ini"]["cycle"]
    fast = runner.read_file(demo.SHORTEST_CYCLE)
    assert short["cycles"]["tc"] == "auto" and short["runtime_ini"]["cycle"]["programme"] == "smooth"
    assert short["runtime_ini"]["cycle"]["lift"] == "cruise" == fast["runtime_ini"]["cycle"]["lift"]
    # the shortest run moves what the tc = 20 s run moves: the same end points (demo.shortest_cycle_keys),
    # the same real cycle (dig, dwell, start delay, count); only the tc differs
    assert short["cycles"].get("end_points") == base["cycles"].get("end_points")
    assert {k: v for k, v in short["cycles"].items() if k != "tc"} == base["cycles"]
