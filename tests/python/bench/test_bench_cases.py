"""bench-control's full case list (issue 14): every case of both machines is a valid scenario, each
changes the plant as its name says against sim_plant's own defaults, the existing cases keep their
tables (the baseline traces), and the target check flags what misses."""
from __future__ import annotations

import pytest

from cranebench import bench_control as bc
from cranebench import scenario as runner
from sim_plant import params as sp

ORIGINAL = ("nominal", "mass0.8", "mass1.2", "rope+5%", "gust", "noise")


def test_default_cases_are_the_original_six():
    assert bc.ORIGINAL_CASES == ORIGINAL


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_every_case_validates_whole_cycle(machine):
    cases, methods = bc.MACHINES[machine]
    for c in cases:
        doc = bc.scenario(next(iter(methods)), c, machine=machine, cycle=True)
        assert doc["cycles"]["stop_after"] == "settle"
        runner.validate(doc, "bench", doc["name"])
    names = [bc.run_name("m", c) for c in cases]
    assert len(set(names)) == len(names)  # one file set per case


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_cases_change_what_they_say(machine):
    cases, _ = bc.MACHINES[machine]
    p = sp.default_params(machine)
    m = p.crane.m
    for c in ORIGINAL:
        assert c in cases
    assert cases["mass0.4"]["payload"]["mass"] == pytest.approx(0.4 * m)
    assert cases["mass1.5"]["payload"]["mass"] == pytest.approx(1.5 * m)
    assert cases["rope-10%"]["rope"]["length_error"] == pytest.approx(-2.0 * cases["rope+5%"]["rope"]["length_error"])
    amps = {c: cases[c]["wind"]["gust"][0]["amplitude"] for c in ("gust", "gust-3k", "gust+6k", "gust-6k")}
    assert amps == {"gust": 3000.0, "gust-3k": -3000.0, "gust+6k": 6000.0, "gust-6k": -6000.0}
    for name, d in cases["lag2x"]["drives"].items():
        assert d["tau"] == pytest.approx(2.0 * p.drives[name].tau)
    assert cases["lag2x"]["hoist"]["tau"] == pytest.approx(2.0 * p.hoist.tau)
    if machine == "bridge":
        assert cases["friction2x"]["friction"]["coulomb_coeff"] == pytest.approx(2.0 * p.friction.coulomb_coeff)
    else:
        assert "friction2x" not in cases  # the harbour plant has no joint friction to double
    seeds = [cases[c].get("seed", p.seed) for c in cases if c.startswith("noise")]
    assert len(seeds) == bc.NOISE_SEEDS and len(set(seeds)) == bc.NOISE_SEEDS


def test_targets_flag_every_phase_end_and_the_nominal_limit():
    pe = [{"phase": "transfer", "sway_deg": 0.05, "sway_deg_5s": 0.02, "x_err_m": 0.01, "x_err_m_5s": -0.019,
           "z_err_m": 0.0},
          {"phase": "return", "sway_deg": 0.02, "sway_deg_5s": None, "x_err_m": -0.001, "x_err_m_5s": None,
           "z_err_m": 0.0}]
    t = bc.targets({"case": "gust", "phase_ends": pe, "safe_stop": False})
    assert t["sway"] and t["horizontal"] and t["no_safe_stop"]
    assert not bc.targets({"case": "nominal", "phase_ends": pe, "safe_stop": False})["sway"]  # 0.05 > 0.01
    pe[0]["x_err_m_5s"] = -0.021  # 5 s later counts too
    assert not bc.targets({"case": "gust", "phase_ends": pe, "safe_stop": False})["horizontal"]
    assert bc.targets({"case": "gust", "phase_ends": pe, "safe_stop": True})["no_safe_stop"] is False
