"""Issue 17 item 7: a drive time constant the integrator cannot resolve is refused when the run's
cycle and substeps are known, naming the smallest tau for the step and the substeps the tau needs."""
from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import pytest

from sim_plant import Plant, Setpoint
from sim_plant.scenario import RK4_LAG_LIMIT, ScenarioError, check_resolvable, load_scenario_data


def _fast_trolley(params, tau, cycle, substeps):
    scn = load_scenario_data({"drives": {"trolley": {"tau": tau}}}, params)
    p = scn.params
    p.cycle, p.substeps = cycle, substeps
    return p


def _rk4_gain(z):
    return 1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24


def test_limit_is_the_rk4_stability_bound():
    """The bound is where the RK4 polynomial of the lag leaves the unit circle."""
    assert abs(_rk4_gain(-RK4_LAG_LIMIT)) <= 1.0
    assert abs(_rk4_gain(-RK4_LAG_LIMIT - 0.01)) > 1.0


def test_unresolvable_tau_is_refused_with_the_limit(bridge):
    p = _fast_trolley(bridge, 0.002, 0.02, 2)
    with pytest.raises(ScenarioError) as e:
        check_resolvable(p, "scn.toml")
    msg = str(e.value)
    h = 0.02 / 2
    assert "drives.trolley.tau = 0.002" in msg
    assert f"smallest tau is {h / RK4_LAG_LIMIT:.4g} s" in msg
    need = math.ceil(0.02 / (RK4_LAG_LIMIT * 0.002))
    assert f"substeps >= {need}" in msg
    check_resolvable(dataclasses.replace(p, substeps=need))      # the named substeps are enough


def test_refused_case_diverges_and_named_substeps_do_not(bridge):
    """What the check prevents: with the refused step the lag grows without bound; with the
    substeps the message names it follows the setpoint."""
    F = 1.0e4

    def run(p, n=40):
        plant = Plant(p)
        l0 = plant.y[4]
        out = None
        for _ in range(n):
            out = plant.step({"trolley": Setpoint(F), "hoist": Setpoint(l0)}).drives["trolley"].actual
        return out
    p_bad = _fast_trolley(bridge, 0.002, 0.02, 2)
    try:
        bad = run(p_bad)
        diverged = not math.isfinite(bad) or abs(bad) > 1e6 * F
    except (ValueError, OverflowError, FloatingPointError):
        diverged = True
    assert diverged
    p_ok = dataclasses.replace(p_bad, substeps=math.ceil(0.02 / (RK4_LAG_LIMIT * 0.002)))
    assert run(p_ok) == pytest.approx(F, rel=1e-3)


def test_cli_refuses_at_load(tmp_path):
    """python -m sim_plant: exit 2 with the message, before the plant starts (no math domain error)."""
    f = tmp_path / "fast.toml"
    f.write_text("[drives.trolley]\ntau = 0.002\n")
    r = subprocess.run([sys.executable, "-m", "sim_plant", "--machine", "bridge", "--scenario", str(f),
                        "--cycle", "0.02", "--substeps", "2", "--check"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "drives.trolley.tau = 0.002" in r.stderr and "substeps >= 4" in r.stderr
