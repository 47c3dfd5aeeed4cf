"""The plain-float integrator (sim_plant/plant.py) against the numpy implementation it replaced
(reference_plant.py, the test oracle): 10 s trajectories with friction stick/slip, brakes, drive
lags and saturation, a watchdog trip and reset, an injected drive fault, a wind gust, both hoist
modes and noisy, quantised, delayed sensors must agree to 1e-12 relative, every cycle."""
from __future__ import annotations

import math

import numpy as np
import pytest

from reference_plant import ReferencePlant  # noqa: E402  (this directory: pytest's import path)
from sim_plant import Plant, Setpoint  # noqa: E402
from sim_plant.disturbances import DriveFault, Disturbances, Gust, Wind  # noqa: E402
from sim_plant.params import default_params  # noqa: E402

RTOL = 1e-12


def bridge_setpoints(k, t, plant):
    """Force ramps through the breakaway level both ways; brake (disable) 3-4 s; watchdog trip
    5-5.2 s (no frames), reset at 5.5 s; hoist follows a length, then speed mode, then holds."""
    sp = {}
    if not 5.0 <= t < 5.2:
        force = 6000.0 * math.sin(0.9 * t) + (3.0e5 if 7.0 <= t < 7.3 else 0.0)   # 3e5: saturates
        sp["trolley"] = Setpoint(force, enable=not 3.0 <= t < 4.0, fault_reset=5.5 <= t < 5.52)
        if t < 6.0:
            sp["hoist"] = Setpoint(17.0 - 0.8 * t, speed=-0.8, mode=1, fault_reset=5.5 <= t < 5.52)
        elif t < 8.5:
            sp["hoist"] = Setpoint(0.0, speed=0.5, mode=2)
        else:
            sp["hoist"] = Setpoint(0.0, mode=0)
    return sp


def harbour_setpoints(k, t, plant, static):
    """Holding torques with a slow modulation; jib brake 2-2.5 s; lever fault (scenario) 6-6.5 s."""
    sp = {"jib": Setpoint(static[0] * (1.0 + 0.002 * math.sin(1.3 * t)), enable=not 2.0 <= t < 2.5,
                          fault_reset=7.0 <= t < 7.02),
          "lever": Setpoint(static[1] * (1.0 - 0.003 * math.sin(0.7 * t)), fault_reset=7.0 <= t < 7.02),
          "hoist": Setpoint(28.0 - 0.5 * min(t, 6.0), speed=-0.5 if t < 6.0 else 0.0)}
    return sp


def run_pair(machine, cycles=1000):
    p = default_params(machine)
    p.seed = 11
    gust = Wind(mean=150.0, gusts=(Gust(start=1.5, duration=3.0, amplitude=2500.0),))
    faults = (DriveFault("lever", 6.0, 0.5),) if machine == "harbour" else ()
    # the reference integrates the physics, not the sensors: the load cell (on by default) is off here
    dist = Disturbances(wind=gust, drive_faults=faults, load_cell=None)
    fast, ref = Plant(p, dist), ReferencePlant(p, dist)
    static = ref.model.static_forces(ref.y[:ref.n], ref.y[2 * ref.n])
    ys_f, ys_r, rows_f, rows_r, fb_f, fb_r = [], [], [], [], [], []
    locked_seen, braking_seen = set(), set()
    for k in range(cycles):
        t = k * p.cycle
        sp = bridge_setpoints(k, t, ref) if machine == "bridge" else harbour_setpoints(k, t, ref, static)
        a, b = fast.step(sp), ref.step(sp)
        ys_f.append(fast.y.copy()); ys_r.append(ref.y.copy())
        rows_f.append(fast.true_state()); rows_r.append(ref.true_state())
        fb_f.append(a); fb_r.append(b)
        locked_seen |= {j for j in range(ref.k) if ref.locked[j]}
        braking_seen |= {n for n, dl in ref.drive_logic.items() if dl.braking}
        assert fast.locked == ref.locked, t
    return np.array(ys_f), np.array(ys_r), rows_f, rows_r, fb_f, fb_r, locked_seen, braking_seen


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_fast_integrator_reproduces_the_numpy_reference(machine):
    ys_f, ys_r, rows_f, rows_r, fb_f, fb_r, locked_seen, braking_seen = run_pair(machine)
    # the run exercised what it claims to: stick/slip or brakes, and drives braking
    assert locked_seen and braking_seen >= ({"trolley", "hoist"} if machine == "bridge" else {"jib", "lever"})
    scale = np.maximum(np.max(np.abs(ys_r), axis=0), 1e-300)   # per state, the trajectory's size
    err = np.max(np.abs(ys_f - ys_r), axis=0) / scale
    assert np.all(err <= RTOL), err
    assert np.ptp(ys_r[:, 0]) > 0.01          # the machine moved
    for a, b in zip(rows_f, rows_r):
        assert a.keys() == b.keys()
        for key in a:
            assert a[key] == pytest.approx(b[key], rel=RTOL, abs=RTOL * max(1.0, abs(b[key]))), key
    for a, b in zip(fb_f, fb_r):
        assert (a.cycle, a.t) == (b.cycle, b.t)
        assert {n: d.status for n, d in a.drives.items()} == {n: d.status for n, d in b.drives.items()}
        for n in a.drives:
            assert a.drives[n].actual == pytest.approx(b.drives[n].actual, rel=RTOL, abs=1e-9)
            assert a.drives[n].speed == pytest.approx(b.drives[n].speed, rel=RTOL, abs=1e-12)
        assert a.sensors.keys() == b.sensors.keys()
        for n in a.sensors:   # noise from the same generators, then quantised: equal unless at a step edge
            assert a.sensors[n] == pytest.approx(b.sensors[n], rel=RTOL, abs=1e-12), n


def test_public_derivative_matches_the_reference():
    """solve_ivp and the tests call Plant.derivative with arrays: same values as the reference."""
    p = default_params("harbour")
    fast, ref = Plant(p), ReferencePlant(p)
    rng = np.random.default_rng(3)
    for _ in range(50):
        y = ref.y + rng.normal(scale=1e-2, size=ref.y.size)
        np.testing.assert_allclose(fast.derivative(0.3, y), ref.derivative(0.3, y), rtol=RTOL, atol=1e-9)


def test_sensor_quantisation_equals_numpy_round_in_every_bit():
    """The reference plant shares sim_plant's Sensor, so the round() rewrite is checked here:
    against quantum * np.round(v / quantum), ties (half-to-even), signs of zero, large values."""
    from sim_plant.params import SensorParams
    from sim_plant.sensors import Sensor
    q = 1e-3
    rng = np.random.default_rng(7)
    values = list(rng.normal(scale=5.0, size=2000)) + [k * q / 2 for k in range(-41, 42)] + \
        [-0.0, 0.0, -1e-4, 1e-4, 0.4999 * q, -0.4999 * q, 1e12, -1e12]
    s = Sensor("x", SensorParams(0.0, q, 0.0), np.random.default_rng(0), 0.0)
    for k, v in enumerate(values):
        got = s.sample(k, float(v))
        want = q * float(np.round(v / q))
        assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want), v
