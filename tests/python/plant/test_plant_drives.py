"""Drive lag, saturation, watchdog, brake/hold, status word; sensors; determinism."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim_plant import Plant, Setpoint, InitialState
from sim_plant.disturbances import Disturbances, DriveFault
from sim_plant.drives import ST_BRAKE, ST_ENABLED, ST_FAULT, ST_INJECTED, ST_LIMIT, ST_WATCHDOG
from sim_plant.params import SensorParams
from sim_plant.scenario import load_scenario_data


def test_force_lag_is_first_order(bridge):
    """Step of F_set: F(t) = F_set (1 - exp(-t/tau)) (exact solution of the lag ODE), to RK4
    accuracy; and exactly the RK4 stability polynomial R(-h/tau)^N of the substeps."""
    plant = Plant(bridge)
    tau = bridge.drives["trolley"].tau
    z = -(bridge.cycle / bridge.substeps) / tau
    R = 1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24
    F = 2.0e4
    l0 = plant.y[4]
    for k in range(1, 11):
        fb = plant.step({"trolley": Setpoint(F), "hoist": Setpoint(l0)})
        assert fb.drives["trolley"].actual == pytest.approx(F * (1.0 - math.exp(-plant.t / tau)), rel=1e-7)
        assert fb.drives["trolley"].actual == pytest.approx(F * (1.0 - R ** (k * bridge.substeps)), rel=1e-12)


def test_force_saturates_at_crane_ini_limit(bridge):
    plant = Plant(bridge)
    lim = bridge.crane.limits.drive_force
    l0 = plant.y[4]
    for _ in range(100):
        fb = plant.step({"trolley": Setpoint(3.0 * lim), "hoist": Setpoint(l0)})
    assert fb.drives["trolley"].actual == pytest.approx(lim, rel=1e-9)
    assert fb.drives["trolley"].status & ST_LIMIT
    fb = plant.step({"trolley": Setpoint(0.5 * lim), "hoist": Setpoint(l0)})
    assert not fb.drives["trolley"].status & ST_LIMIT


def test_hoist_speed_saturates_at_crane_ini_limit(bridge):
    plant = Plant(bridge)
    vmax = bridge.crane.limits.hoist_speed
    for _ in range(300):
        fb = plant.step({"trolley": Setpoint(0.0), "hoist": Setpoint(2.0)})   # far below: raise
    assert fb.drives["hoist"].speed == pytest.approx(-vmax, rel=1e-6)
    assert fb.drives["hoist"].status & ST_LIMIT


@pytest.mark.parametrize("cycle,timeout,n_ok", [(0.01, 0.05, 4), (0.001, 0.05, 49), (0.01, 0.03, 2)])
def test_watchdog_trips_after_exactly_timeout(bridge, cycle, timeout, n_ok):
    bridge.cycle = cycle
    bridge.drives["trolley"].watchdog = timeout
    plant = Plant(bridge)
    l0 = plant.y[4]
    for _ in range(int(round(0.2 / cycle))):  # running: trolley moving under 20 kN
        fb = plant.step({"trolley": Setpoint(2.0e4), "hoist": Setpoint(l0)})
    assert fb.drives["trolley"].status & ST_ENABLED
    for i in range(n_ok):                     # missing for < timeout: last setpoint held
        fb = plant.step({"hoist": Setpoint(l0)})
        assert not fb.drives["trolley"].status & ST_FAULT, i
        assert fb.drives["trolley"].actual > 1.9e4
    fb = plant.step({"trolley": Setpoint(2.0e4, valid=False), "hoist": Setpoint(l0)})  # invalid counts
    st = fb.drives["trolley"].status
    assert st & ST_FAULT and st & ST_WATCHDOG and st & ST_BRAKE and not st & ST_ENABLED
    assert fb.drives["trolley"].actual == 0.0              # torque off
    assert not fb.drives["hoist"].status & ST_FAULT         # other drives unaffected


def test_watchdog_brake_stops_trolley_and_valid_setpoint_does_not_clear_fault(bridge):
    plant = Plant(bridge)
    l0 = plant.y[4]
    for _ in range(300):
        plant.step({"trolley": Setpoint(5.0e3), "hoist": Setpoint(l0)})
    v0 = plant.y[2]
    assert v0 > 0.4
    # after the stop the payload swings with ~ v0 / w of rope travel: psi ~ 0.04 rad, so the
    # rope pulls the trolley with ~ m g 0.04 = 5 kN < brake 27.5 kN: it must stay stuck.  (A hard
    # stop from a 0.36 rad swing does slide the braked trolley - physically right, not tested.)
    for _ in range(5):
        plant.step({"hoist": Setpoint(l0)})
    for _ in range(500):                                     # brake decel ~ 1 m/s^2: stops in ~ v0 s
        fb = plant.step({"trolley": Setpoint(3.0e4), "hoist": Setpoint(l0)})
    assert fb.drives["trolley"].status & ST_FAULT           # latched until a fault reset
    assert plant.locked[0] and plant.y[2] == 0.0
    fb = plant.step({"trolley": Setpoint(0.0, fault_reset=True), "hoist": Setpoint(l0)})
    assert not fb.drives["trolley"].status & ST_FAULT and fb.drives["trolley"].status & ST_ENABLED


def test_hoist_watchdog_holds_rope(bridge):
    plant = Plant(bridge)
    for _ in range(200):
        plant.step({"trolley": Setpoint(0.0), "hoist": Setpoint(5.0)})
    assert plant.y[5] < -1.0                                 # hoisting
    for _ in range(5):
        fb = plant.step({"trolley": Setpoint(0.0)})
    assert fb.drives["hoist"].status & ST_WATCHDOG
    for _ in range(200):
        fb = plant.step({"trolley": Setpoint(0.0), "hoist": Setpoint(5.0)})
    assert abs(plant.y[5]) < 1e-6                            # held: rope speed decayed to 0
    l_held = plant.y[4]
    plant.step({"trolley": Setpoint(0.0), "hoist": Setpoint(5.0)})
    assert plant.y[4] == pytest.approx(l_held, abs=1e-8)


def test_injected_drive_fault_and_harbour_brake_holds(harbour):
    dist = Disturbances(drive_faults=(DriveFault("jib", at=0.1),))
    plant = Plant(harbour, dist)
    st = plant.model.static_forces(plant.y[:3], plant.y[6])
    sp = {"jib": Setpoint(st[0]), "lever": Setpoint(st[1]), "hoist": Setpoint(plant.y[6])}
    for _ in range(10):
        fb = plant.step(sp)
    assert not fb.drives["jib"].status & ST_FAULT
    fb = plant.step(sp)
    assert fb.drives["jib"].status & ST_INJECTED and fb.drives["jib"].status & ST_FAULT
    phi = plant.y[0]
    for _ in range(100):
        fb = plant.step(dict(sp, jib=Setpoint(st[0], fault_reset=True)))   # active: reset refused
    assert fb.drives["jib"].status & ST_FAULT
    assert plant.locked[0] and plant.y[0] == phi              # brake holds the jib


def test_coulomb_friction_sticks_below_and_slides_above(bridge):
    bridge.friction.coulomb_coeff = 0.006
    Fc = 0.006 * (bridge.crane.m1 + bridge.mass) * bridge.crane.g
    plant = Plant(bridge)
    l0 = plant.y[4]
    for _ in range(200):
        plant.step({"trolley": Setpoint(0.9 * Fc), "hoist": Setpoint(l0)})
    assert plant.y[0] == 0.0 and plant.locked[0]
    t_step = plant.t
    for _ in range(100):
        plant.step({"trolley": Setpoint(2.0 * Fc), "hoist": Setpoint(l0)})
    assert plant.y[2] > 0.0 and not plant.locked[0]
    # momentum of trolley + payload = impulse of (F_d - Fc) while sliding.  F_d rises from 0.9 Fc
    # to 2 Fc with the lag tau: F = 2Fc - 1.1 Fc exp(-t/tau); sliding from t0 = tau ln 1.1.
    tau, T = bridge.drives["trolley"].tau, plant.t - t_step
    t0 = tau * math.log(1.1)
    impulse = Fc * (T - t0) - Fc * tau * (1.0 - 1.1 * math.exp(-T / tau))
    row = plant.true_state()
    momentum = bridge.crane.m1 * row["xi_rate"] + bridge.mass * row["payload_vx"]
    assert momentum == pytest.approx(impulse, rel=1e-3)


def test_sensor_quantisation_and_latency(bridge):
    bridge.sensors["trolley_position"] = SensorParams(quantum=0.01)
    bridge.sensors["rope_angle"] = SensorParams(latency=0.05)
    plant = Plant(bridge, initial=InitialState(psi=0.05))
    l0 = plant.y[4]
    hist = [plant.y[1]]
    for _ in range(100):
        fb = plant.step({"trolley": Setpoint(1.5e4), "hoist": Setpoint(l0)})
        hist.append(plant.y[1])
        x = fb.sensors["trolley_position"]
        assert abs(x / 0.01 - round(x / 0.01)) < 1e-9          # on the grid
        assert abs(x - plant.y[0]) <= 0.005 + 1e-12            # nearest grid point
        k = max(len(hist) - 1 - 5, 0)                          # 50 ms = 5 cycles old
        assert fb.sensors["rope_angle"] == hist[k]
    assert plant.y[0] > 0.05


def test_sensor_noise_statistics(bridge):
    sd = 1e-3
    bridge.sensors["rope_angle"] = SensorParams(noise_std=sd)
    plant = Plant(bridge)
    l0 = plant.y[4]
    vals = np.array([plant.step({"trolley": Setpoint(0.0), "hoist": Setpoint(l0)}).sensors["rope_angle"]
                     for _ in range(4000)])
    assert abs(vals.mean()) < 4 * sd / math.sqrt(len(vals))
    assert vals.std() == pytest.approx(sd, rel=0.05)


def _noisy_run(machine, seed):
    from sim_plant.params import default_params
    p = default_params(machine)
    p.seed = seed
    scn = load_scenario_data({"wind": {"gust": [{"start": 0.2, "duration": 0.5, "amplitude": 2000.0}]},
                              "payload": {"mass": 9000.0}}, p)
    plant = Plant(scn.params, scn.disturbances)
    rows = []
    l0 = plant.y[2 * plant.n]
    for k in range(100):
        if machine == "bridge":
            sp = {"trolley": Setpoint(1e4 * math.sin(k / 10)), "hoist": Setpoint(l0 - 0.01 * k)}
        else:
            sp = {"jib": Setpoint(8e6), "lever": Setpoint(1.9e6), "hoist": Setpoint(l0 - 0.01 * k)}
        fb = plant.step(sp)
        rows.append(np.array(list(plant.true_state().values()) + list(fb.sensors.values())))
    return np.array(rows)


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_two_identical_runs_are_bit_identical(machine):
    a, b = _noisy_run(machine, 42), _noisy_run(machine, 42)
    assert a.tobytes() == b.tobytes()
    c = _noisy_run(machine, 43)                  # and the seed matters (noise is on)
    assert a.tobytes() != c.tobytes()


def test_brake_on_a_nearly_stopped_jib_does_not_jolt_the_payload(harbour):
    """A jib creeping at 1e-4 rad/s braked with its torque removed: the brake stops it within one
    substep, so it is stuck at once; the payload, at rest, must stay at rest. (Before the early
    stop, the brake's kinetic torque over a whole substep reversed the jib and the jolt left
    ~1.8 deg of sway at a 30 m rope.)"""
    plant = Plant(harbour)
    st = plant.model.static_forces(plant.y[:3], plant.y[6])
    sp = {"jib": Setpoint(st[0]), "lever": Setpoint(st[1]), "hoist": Setpoint(plant.y[6])}
    for _ in range(50):
        plant.step(sp)
    plant.y[3] = 1.0e-4                        # phi' : the servo's last tracking lag
    plant.locked[0] = False
    plant.slip_dir[0] = 1.0
    l = plant.y[6]
    w = math.sqrt(harbour.crane.g / l)
    for _ in range(150):                       # 3 s: brakes in, torque off (BrakeRelease = 0)
        plant.step({"jib": Setpoint(0.0, mode=0), "lever": Setpoint(0.0, mode=0), "hoist": Setpoint(l, mode=0)})
    assert plant.locked[0] and plant.locked[1]
    amp = math.hypot(plant.y[2], plant.y[5] / w)
    assert math.degrees(amp) < 0.01
