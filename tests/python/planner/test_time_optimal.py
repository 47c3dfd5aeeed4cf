"""The time-optimal bound of bench/time_optimal.py (issue 6): properties its collocation result must
have, whatever the numbers.

- The bench optimises over the planner's own model: fed the planner's state and controls, its
  equations give the planner's psi'', F_d, phi, theta, M_A and M_B (to rounding).
- Every hoist variant admits the planner's own transfer, so its minimum tf cannot exceed the
  planner's shortest tc; and the variants are nested (planner programme within monotone within
  free), so their minima are ordered.
- The returned controls, re-simulated by an adaptive integrator rather than read off the NLP's
  variables, bring the payload to rest at the end point within the limits. The only excess allowed
  is the transcription's: the hoist may start and stop within one interval (the planner has no
  hoist acceleration limit), so l' and what depends on l'' overshoot by O(h) between collocation
  points: shrinking with each mesh doubling, 10 %, 4.9 %, 2.2 %, 0.3 % of l' at N = 50 ... 400 for the
  bridge with a free hoist, the worst case. At the N = 100 used here the test allows 6 %. The end
  point drifts by the transcription's integration error, largest (~1 cm at N = 100) where the
  payload follows the planner's quintic, whose jerk steps at 0 and tf/2.

casadi is a bench-only dependency (tools/requirements-bench.txt, `make bench-time-optimal`
installs it); without it this module is skipped, and says why.
"""
from __future__ import annotations

import sys

import pytest

pytest.importorskip("casadi", reason="bench-only dependency: `make bench-time-optimal` installs casadi")

from conftest import ROOT  # noqa: E402

def _bench_module(name: str):
    """A bench script as a module, loaded from its file (bench/ is scripts, not a package)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


to = _bench_module("time_optimal")

MACHINES = ("bridge", "harbour")
HOISTS = ("free", "monotone", "planner")
N_MESH = 100
OVERSHOOT = 0.06          # see the module docstring
END_POSITION_M = 0.02     # re-simulated end point against (xk, zk): 1e-3 of the harbour's 20 m
END_SWAY_DEG = 0.05       # amplitude of the free swing left at tf


@pytest.fixture(scope="module")
def planned(crane_plan):
    out = {}
    for m in MACHINES:
        summary, csv = to.planner_transfer(str(crane_plan.exe), m)
        out[m] = (to.Machine.from_summary(summary), summary, csv)
    return out


@pytest.fixture(scope="module")
def bounds(planned):
    out = {}
    for m in MACHINES:
        mc, summary, csv = planned[m]
        for h in HOISTS:
            gt, gs, gu = to.planner_state(csv)
            out[(m, h)] = to.solve_collocation(mc, N_MESH, gt, gs, gu, summary["tc"], hoist=h)
    return out


@pytest.mark.parametrize("machine", MACHINES)
def test_model_is_the_planners(planned, machine):
    mc, _, csv = planned[machine]
    dev = to.model_crosscheck(mc, csv)
    assert set(dev) >= {"psidd"} | ({"Fd"} if machine == "bridge" else {"M_A", "M_B", "phi", "theta"})
    for name, rel in dev.items():
        assert rel < 1e-9, f"{machine}: {name} differs from the planner's by {rel:.2e} (relative)"


@pytest.mark.parametrize("machine", MACHINES)
@pytest.mark.parametrize("hoist", HOISTS)
def test_bound_not_longer_than_planner(planned, bounds, machine, hoist):
    sol = bounds[(machine, hoist)]
    assert sol.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    tc = planned[machine][1]["tc"]
    assert 0.0 < sol.tf <= tc, f"{machine}/{hoist}: tf {sol.tf} > planner tc {tc}"


@pytest.mark.parametrize("machine", MACHINES)
def test_variants_are_ordered(bounds, machine):
    free, mono, plan = (bounds[(machine, h)].tf for h in HOISTS)
    # nested feasible sets; 1e-4 relative leaves room for the discretisation of each
    assert free <= mono * (1.0 + 1e-4)
    assert mono <= plan * (1.0 + 1e-4)


@pytest.mark.parametrize("machine", MACHINES)
@pytest.mark.parametrize("hoist", HOISTS)
def test_resimulated_bound_is_a_safe_rest_to_rest_transfer(planned, bounds, machine, hoist):
    mc = planned[machine][0]
    sim = to.resimulate(mc, bounds[(machine, hoist)])
    over = {k: v for k, v in sim["utilisation"].items() if v > 1.0 + OVERSHOOT}
    assert not over, f"{machine}/{hoist}: limits exceeded in the re-simulation: {over}"
    # the rope stays taut (S >= 0) and the harbour crane inside its workspace, to the same tolerance
    # as a fraction of g
    assert sim["domain_min"] >= -OVERSHOOT * mc.p["g"]
    assert sim["position_error_m"] < END_POSITION_M
    assert sim["residual_sway_deg"] < END_SWAY_DEG
    assert abs(sim["end_error"][1]) < 0.01 and abs(sim["end_error"][3]) < 0.01  # xi', l' at rest
