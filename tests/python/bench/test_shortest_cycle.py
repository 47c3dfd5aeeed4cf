"""Issue 13's control targets at the shortest safe cycle: the demo's shortest-cycle run (the real grab
cycle of bench/scenarios/bridge_real_cycle.toml at the settings of bridge_shortest_cruise.toml:
tc = auto, smooth programme, cruise lift, 80 % of every limit), over the offline path (lock-step,
seeded: deterministic), with the rope-angle sensor noise on. Every phase end and 5 s later: residual
sway below 0.1 deg and horizontal payload error below 2 cm (the returns missed both before: 0.32 to
0.37 deg, 10 to 12 cm 5 s later); and the cycle is shorter than at the shipped tc."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cranebench import analysis, bench_control, closed_loop, demo
from cranebench import scenario as runner


@pytest.fixture(scope="module")
def shortest(tmp_path_factory, build):
    out = tmp_path_factory.mktemp("shortest_cycle")
    doc = demo.real_cycle_scenario(demo.SHORTEST, 0.02, 2, "auto", shortest=True)
    spec = runner.prepare(runner.validate(doc, "shortest cycle", doc["name"]), out)
    rc, _, tels = runner.execute([spec], out, build, vcan=False)
    tel = tels[spec["name"]]
    spec["schedule"] = closed_loop.schedule_from_telemetry(spec["schedule"], tel)
    return {"rc": rc, "spec": spec, "doc": doc, "tr": dict(np.load(spec["trace"])),
            "summary": analysis.run_summary(spec, build, offline_tel=tel)}


def test_it_is_the_shortest_cycle_with_the_noise_on(shortest):
    doc, s = shortest["doc"], shortest["summary"]
    assert shortest["rc"] == 0 and s["final_phase"] == "WAIT_HANDOVER" and s["cause"] == "none"
    assert doc["cycles"]["tc"] == "auto" and doc["runtime_ini"]["cycle"]["lift"] == "cruise"
    assert doc["plant"]["sensors"]["rope_angle"]["noise_std"] > 0.0
    ran = [p for p in s["phases"] if p["phase"] in ("transfer", "return")]
    assert len(ran) == 6 and all(p["ran"] for p in ran)
    # each move shorter than the tc it replaces (crane.ini's, which the shipped runtime.ini uses)
    tc = closed_loop.crane_section("bridge")["tc"]
    for p in ran:
        assert p["t_end"] - p["t_start"] < 0.7 * tc, p


def test_sway_and_horizontal_error_at_every_phase_end_and_5_s_later(shortest):
    tr, spec = shortest["tr"], shortest["spec"]
    n5 = int(round(5.0 / spec["period"]))
    for p in spec["schedule"]:
        ends = (p["end"],) if p["phase"] == "discharge" else (p["end"], p["end"] + n5)   # DISCHARGE: the return follows
        for i in ends:
            assert i < len(tr["t"])
            w = math.sqrt(analysis.G / tr["rope_length"][i])
            sway = math.degrees(math.hypot(tr["psi"][i], tr["psi_rate"][i] / w))
            assert sway < bench_control.SWAY_TARGET_DEG, (p["cycle"], p["phase"], i, sway)
            err = abs(tr["payload_x"][i] - p["target"][0])
            assert err < bench_control.HORIZONTAL_TARGET_M, (p["cycle"], p["phase"], i, err)


def test_bench_shortest_rows_take_the_one_description():
    """bench-control --shortest: tc = auto and the shortest-cycle file's keys, the method's [control]
    over them (feedback and hold_time are the method's, never the file's)."""
    doc = bench_control.scenario("ff", "nominal", shortest=True)
    fast = runner.read_file(bench_control.SHORTEST_FILES["bridge"])
    assert doc["cycles"]["tc"] == fast["cycles"]["tc"] == "auto"
    assert doc["runtime_ini"]["cycle"] == fast["runtime_ini"]["cycle"]
    assert doc["runtime_ini"]["control"]["feedback"] == "off"
    assert "hold_time" not in doc["runtime_ini"]["control"]
    for k in ("hoist_lag", "q_position"):
        assert doc["runtime_ini"]["control"][k] == fast["runtime_ini"]["control"][k]
    runner.validate(doc, "bench", doc["name"])
    plain = bench_control.scenario("ff", "nominal")
    assert "tc" not in plain["cycles"] and "cycle" not in plain["runtime_ini"]
