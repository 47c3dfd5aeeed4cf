"""Issue 15's control targets on the real grab cycle (bench/scenarios/bridge_real_cycle.toml, the
nominal row of bench-control --real-cycle), over the offline path (lock-step, seeded: deterministic
on an idle and on a loaded machine): dig, transfer, discharge with the grab opening, empty return,
three times, with the load cell on CAN, the measured mass and the rope-angle sensor noise on."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cranebench import analysis, bench_control
from cranebench import scenario as runner
from sim_plant.params import SensorParams
from sim_plant.sensors import LOAD_CELL_DEFAULT, LoadCellParams, Sensor


@pytest.fixture(scope="module")
def nominal(tmp_path_factory, build):
    out = tmp_path_factory.mktemp("real_cycle")
    doc = bench_control.real_cycle_scenario("nominal")
    spec = runner.prepare(runner.validate(doc, "real cycle nominal", doc["name"]), out)
    rc, _, tels = runner.execute([spec], out, build, vcan=False)
    tr = dict(np.load(spec["trace"]))
    tel = tels[spec["name"]]
    return {"rc": rc, "spec": spec, "doc": doc, "tr": tr, "tel": tel,
            "metrics": bench_control.real_cycle_metrics(spec, tr, tel),
            "summary": analysis.run_summary(spec, build, offline_tel=tel)}


def _phases(run, name):
    return [p for p in run["spec"]["schedule"] if p["phase"] == name]


def test_the_cycle_ran_with_the_noise_on_and_the_grab_working(nominal):
    """The targets below mean something only if the run is the real cycle: three complete cycles,
    no stop, the rope-angle noise on, the grab opening at the hopper and digging at the vessel."""
    tr, doc = nominal["tr"], nominal["doc"]
    assert nominal["rc"] == 0
    assert nominal["summary"]["final_phase"] == "WAIT_HANDOVER" and nominal["summary"]["cause"] == "none"
    assert doc["plant"]["sensors"]["rope_angle"]["noise_std"] > 0.0
    empty = doc["plant"]["grab"]["empty_mass"]
    rated = doc["plant"]["grab"]["dig"]["fill_max"]
    assert len(_phases(nominal, "return")) == 3
    for d in _phases(nominal, "discharge"):
        i0, i1 = d["start"], d["end"]
        assert tr["payload_mass"][i0] > 2.0 * empty and tr["payload_mass"][i1] == empty
        assert tr["rope_force"][i1] < 0.5 * tr["rope_force"][i0]          # the rope force dropped
    for t in _phases(nominal, "transfer")[1:]:
        assert tr["payload_mass"][t["start"]] > 2.0 * empty                # dug again at the vessel
    assert rated == 1.0


def test_mass_estimate_within_2_percent_at_every_handover(nominal):
    hand = nominal["metrics"]["handovers"]
    assert [h["phase"] for h in hand] == ["transfer", "return"] * 3
    for h in hand:
        assert abs(h["error"]) < bench_control.MASS_TARGET, h


def test_empty_return_sway_and_horizontal_error_at_its_end_and_5_s_later(nominal):
    tr, T = nominal["tr"], nominal["spec"]["period"]
    n5 = int(round(5.0 / T))
    for r in _phases(nominal, "return"):
        for i in (r["end"], r["end"] + n5):
            assert i < len(tr["t"])
            sway = math.degrees(math.hypot(tr["psi"][i], tr["psi_rate"][i] / math.sqrt(analysis.G / tr["rope_length"][i])))
            assert sway < bench_control.SWAY_TARGET_DEG, (r["cycle"], i, sway)
            assert abs(tr["payload_x"][i] - r["target"][0]) < bench_control.HORIZONTAL_TARGET_M, (r["cycle"], i)
    assert all(nominal["metrics"]["targets"].values())


def test_discharge_sway_while_the_grab_opens(nominal):
    """Over every scan of the dwell, not only at its end."""
    m = nominal["metrics"]
    assert m["discharge_max_sway_deg"] < bench_control.SWAY_TARGET_DEG


def test_load_cell_gain_scales_the_reading():
    """[sensors.load_cell] gain: the reading is gain x the true force (before noise and the quantum);
    gain 1 is the cell as before, bit for bit."""
    rng = np.random.Generator(np.random.PCG64(1))
    for gain in (0.95, 1.05):
        s = Sensor("load_cell", LoadCellParams(gain=gain), rng, 0.0)
        assert s.sample(0, 100000.0) == gain * 100000.0
    noisy = LOAD_CELL_DEFAULT
    a = Sensor("a", noisy, np.random.Generator(np.random.PCG64(3)), 1.0e5)
    b = Sensor("b", SensorParams(noisy.noise_std, noisy.quantum, noisy.latency), np.random.Generator(np.random.PCG64(3)), 1.0e5)
    assert [a.sample(k * 20_000_000, 1.2e5) for k in range(20)] == [b.sample(k * 20_000_000, 1.2e5) for k in range(20)]
    with pytest.raises(ValueError, match="gain"):
        Sensor("load_cell", LoadCellParams(gain=0.0), rng, 0.0)
