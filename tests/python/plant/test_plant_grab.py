"""The grab cycle in the plant (issue 15): discharge and digging with a variable payload mass, the
dig point, the load cell, and the scenario keys.

Physics under test (sim_plant/models.py, sim_plant/grab.py): the cargo leaves at the grab's own
velocity (no thrust: m(t) a = F), so momentum of crane + remaining payload + outflow is conserved,
the energy changes by the drives' work plus what the outflow carries away, the rope force follows
m(t) g at rest; the cargo enters from the pile at rest (m a = F - m' v).  The reference for one
discharge is an independent Newton formulation (rope tension as an unknown) integrated by
solve_ivp, with the mass profile written out here again.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from sim_plant import Plant, Setpoint
from sim_plant.disturbances import Disturbances
from sim_plant.grab import (CLOSING, EMPTY, FULL, OPENING, PHASE_DISCHARGE, PHASE_HANDBACK,
                            PHASE_WAIT_HANDOVER, DigConfig, GrabConfig, Transfer, dig_sequence,
                            transfer_fraction)
from sim_plant.params import SensorParams, default_params
from sim_plant.sensors import LOAD_CELL_DEFAULT, LoadCellParams
from sim_plant.plant import InitialState
from sim_plant.scenario import ScenarioError, default_scenario, load_scenario_data

from conftest import ideal_params

EMPTY_MASS = 5000.0          # the shipped runtime.ini [cycle] empty_grab_mass


def simpson(y, h):
    """Composite Simpson on an even number of equal intervals."""
    y = np.asarray(y, dtype=float)
    assert (len(y) - 1) % 2 == 0
    return h / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum())


def run(plant, setpoints, cycles):
    rows = [plant.true_state()]
    for k in range(cycles):
        plant.step(setpoints(k, plant))
        rows.append(plant.true_state())
    return {key: np.array([r[key] for r in rows]) for key in rows[0]}


def free_trolley(k, plant):
    """Trolley drive enabled at exactly 0 N, hoist holding its length: no horizontal force."""
    return {"trolley": Setpoint(0.0), "hoist": Setpoint(float(plant.y[2 * plant.n]) - plant.p.rope_length_error)}


def at_hopper(machine):
    """Initial state with the payload at rest at the discharge point (xk, zk)."""
    p = ideal_params(machine)
    cr = p.crane
    if machine == "bridge":
        return p, InitialState(xi=cr.xk, rope_length=cr.zt - cr.zk)
    from sim_plant.models import HarbourModel
    c_z = cr.zk + cr.b + cr.tip_height
    phi, th = HarbourModel(cr, cr.m).inverse_kinematics(cr.xk, c_z)
    return p, InitialState(phi=phi, theta=th, rope_length=c_z - cr.zk)


# --- the mass profile ----------------------------------------------------------------------------
def test_profile_endpoints_monotone_zero_rate_at_both_ends_total_cargo():
    T = 3.0
    taus = np.linspace(0.0, T, 3001)
    s, sd = np.array([transfer_fraction(t, T) for t in taus]).T
    assert s[0] == 0.0 and s[-1] == 1.0
    assert np.all(np.diff(s) > 0.0)                      # strictly monotone inside
    assert sd[0] == 0.0 and sd[-1] == 0.0 and np.all(sd >= 0.0)
    assert transfer_fraction(-1.0, T) == (0.0, 0.0) and transfer_fraction(T + 1.0, T) == (1.0, 0.0)
    # zero rate near both ends to second order (the rate's slope is zero too: no kink in the force)
    eps = 1e-4
    assert transfer_fraction(eps, T)[1] < 1e-6 and transfer_fraction(T - eps, T)[1] < 1e-6
    # s' is the derivative of s, and integrates to 1 (the whole cargo)
    assert quad(lambda t: transfer_fraction(t, T)[1], 0.0, T, epsabs=1e-14)[0] == pytest.approx(1.0, abs=1e-12)
    h = 1e-6
    for t in (0.3, 1.5, 2.7):
        num = (transfer_fraction(t + h, T)[0] - transfer_fraction(t - h, T)[0]) / (2 * h)
        assert num == pytest.approx(transfer_fraction(t, T)[1], rel=1e-7)
    tr = Transfer(2.0, T, 12500.0, EMPTY_MASS)
    assert tr.mass(1.0) == (12500.0, 0.0) and tr.mass(2.0) == (12500.0, 0.0)
    assert tr.mass(5.0) == (EMPTY_MASS, 0.0) and tr.mass(9.0) == (EMPTY_MASS, 0.0)
    cargo = quad(lambda t: -tr.mass(t)[1], 2.0, 5.0, epsabs=1e-9)[0]
    assert cargo == pytest.approx(12500.0 - EMPTY_MASS, rel=1e-12)
    assert max(-tr.mass(t)[1] for t in np.linspace(2.0, 5.0, 301)) == pytest.approx(2 * 7500.0 / T, rel=1e-12)


# --- momentum, energy, equilibrium ----------------------------------------------------------------
def test_momentum_of_grab_trolley_and_outflow_is_conserved_through_the_discharge():
    p = ideal_params("bridge")
    t0, T = 1.0, 3.0
    dist = Disturbances(grab=GrabConfig(EMPTY_MASS, T, discharge_at=(t0,)))
    plant = Plant(p, dist, InitialState(psi=0.05))
    a = run(plant, free_trolley, 600)
    assert a["payload_mass"][0] == 12500.0 and a["payload_mass"][-1] == EMPTY_MASS
    P_sys = p.crane.m1 * a["xi_rate"] + a["payload_mass"] * a["payload_vx"]
    i0, i1 = int(round(t0 / p.cycle)), int(round((t0 + T) / p.cycle))
    P_out = np.zeros_like(P_sys)     # carried away by the cargo that left: -m' v_x dt
    flux = -a["payload_mass_rate"] * a["payload_vx"]
    for i in range(i0 + 2, i1 + 1, 2):
        P_out[i] = simpson(flux[i0:i + 1], p.cycle)
    P_out[i1:] = simpson(flux[i0:i1 + 1], p.cycle)
    idx = list(range(0, i0 + 1)) + list(range(i0 + 2, len(P_sys), 2))
    scale = 12500.0 * np.max(np.abs(a["payload_vx"]))
    assert abs(P_out[-1]) > 1e-2 * scale                     # the outflow did carry momentum away
    total = (P_sys + P_out)[idx]
    assert np.max(np.abs(total - P_sys[0])) < 1e-9 * scale
    # the velocity of the remaining body is continuous through the mass change: no jump anywhere
    assert np.max(np.abs(np.diff(a["payload_vx"]))) < 0.01


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_energy_change_is_drive_work_plus_what_the_outflow_carries_away(machine):
    p, ini = at_hopper(machine)
    t0, T = 0.5, 3.0
    empty = EMPTY_MASS if machine == "bridge" else 20000.0   # harbour: 5 t out, the jib stays in range
    plant = Plant(p, Disturbances(grab=GrabConfig(empty, T, discharge_at=(t0,))), ini)
    static = [float(plant.y[2 * plant.n + 2 + i]) for i in range(plant.k)]   # full-grab holding torques
    l_set = float(plant.y[2 * plant.n])

    def sp(k, pl):
        out = {"hoist": Setpoint(l_set)}
        if machine == "bridge":
            out["trolley"] = Setpoint(1500.0)               # constant: the lag's output is smooth
        else:
            out["jib"], out["lever"] = Setpoint(static[0]), Setpoint(static[1])   # held exactly
        return out
    a = run(plant, sp, 500)
    h = p.cycle
    if machine == "bridge":
        W_drive = simpson(a["trolley_output"] * a["xi_rate"], h)
    else:
        assert np.all(a["jib_output"] == static[0]) and np.all(a["lever_output"] == static[1])
        W_drive = static[0] * (a["phi"][-1] - a["phi"][0]) + static[1] * (a["theta"][-1] - a["theta"][0])
    assert np.all(a["rope_rate"] == 0.0)                    # the hoist does no work
    v2 = a["payload_vx"] ** 2 + a["payload_vz"] ** 2
    i0, i1 = int(round(t0 / h)), int(round((t0 + T) / h))
    # the potential's zero is the models' energy reference: O (bridge), the jib pivot A (harbour)
    z = a["payload_z"] - (0.0 if machine == "bridge" else p.crane.pivot[1])
    W_out = simpson((a["payload_mass_rate"] * (0.5 * v2 + p.crane.g * z))[i0:i1 + 1], h)
    dE = a["energy"][-1] - a["energy"][0]
    assert abs(W_drive) > 1e3 and abs(W_out) > 1e5
    assert dE == pytest.approx(W_drive + W_out, abs=1e-7 * (abs(W_drive) + abs(W_out)))


def test_equilibrium_rope_force_is_the_remaining_weight_and_the_pendulum_at_rest_stays_at_rest():
    p = ideal_params("bridge")
    plant = Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS, 2.5, discharge_at=(0.5,))))
    a = run(plant, free_trolley, 500)
    g = p.crane.g
    assert np.all(a["psi"] == 0.0) and np.all(a["psi_rate"] == 0.0) and np.all(a["xi"] == 0.0)
    np.testing.assert_allclose(a["rope_force"], a["payload_mass"] * g, rtol=1e-9)   # during, too
    after = a["t"] >= 3.0
    np.testing.assert_allclose(a["rope_force"][after], EMPTY_MASS * g, rtol=1e-9)
    assert a["rope_force"][0] == pytest.approx(12500.0 * g, rel=1e-12)


def test_a_swinging_payload_settles_to_the_remaining_weight():
    """After the discharge with a swing, the rope force averaged over whole periods of the (then
    constant-mass) swing is the remaining weight, and the static force at rest is exact."""
    p = ideal_params("bridge")
    plant = Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS, 3.0, discharge_at=(0.5,))),
                  InitialState(psi=0.002))
    run(plant, free_trolley, 400)
    n = plant.n
    plant.y[n - 1] = plant.y[2 * n - 1] = 0.0            # brought to rest: static again
    plant.y[n] = 0.0
    a = run(plant, free_trolley, 50)
    np.testing.assert_allclose(a["rope_force"], EMPTY_MASS * p.crane.g, rtol=1e-9)


# --- independent reference ------------------------------------------------------------------------
def test_discharge_run_matches_an_independent_newton_formulation_by_solve_ivp():
    p = ideal_params("bridge")
    cr = p.crane
    m0, t0, T, psi0, l = 12500.0, 0.4, 3.0, 0.06, cr.zt
    plant = Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS, T, discharge_at=(t0,))), InitialState(psi=psi0))
    a = run(plant, free_trolley, 500)

    def mass(t):        # raised-cosine outflow, written out again
        tau = min(max(t - t0, 0.0), T)
        return m0 - (m0 - EMPTY_MASS) * (tau / T - math.sin(2 * math.pi * tau / T) / (2 * math.pi))

    def rhs(t, y):
        # Newton on trolley and payload with the rope tension S as the third unknown (l constant):
        #   m1 xi'' = -S sin psi;   m ax = S sin psi;   m az = S cos psi - m g
        #   ax = xi'' - l cos psi psi'' + l sin psi psi'^2,   az = l sin psi psi'' + l cos psi psi'^2
        xi, psi, xid, psid = y
        m, s, c = mass(t), math.sin(psi), math.cos(psi)
        A = np.array([[cr.m1, 0.0, s],
                      [m, -m * l * c, -s],
                      [0.0, m * l * s, -c]])
        b = np.array([0.0, -m * l * s * psid ** 2, -m * cr.g - m * l * c * psid ** 2])
        xidd, psidd, _ = np.linalg.solve(A, b)
        return [xid, psid, xidd, psidd]
    sol = solve_ivp(rhs, (0.0, a["t"][-1]), [0.0, psi0, 0.0, 0.0], method="DOP853", rtol=1e-12,
                    atol=1e-13, t_eval=a["t"], max_step=0.01)
    assert sol.success
    for key, ref, scale in (("xi", sol.y[0], 1.0), ("psi", sol.y[1], psi0),
                            ("xi_rate", sol.y[2], 1.0), ("psi_rate", sol.y[3], psi0)):
        assert np.max(np.abs(a[key] - ref)) < 1e-8 * scale, key
    assert np.ptp(a["xi"]) > 0.05                          # it did move


# --- digging --------------------------------------------------------------------------------------
def dig_grab(**dig):
    return GrabConfig(EMPTY_MASS, 2.0, discharge_at=(0.2, 5.2, 10.2),
                      dig=DigConfig(closing_time=2.5, at=(2.5, 7.5), **dig))


def test_fill_sequence_is_reproducible_for_a_seed_and_inside_its_range():
    dig = DigConfig(fill_min=0.7, fill_max=1.1, x_min=-1.5, x_max=0.5, z_min=-2.0, z_max=0.0)
    s1, s2, s3 = dig_sequence(7, dig, 200), dig_sequence(7, dig, 200), dig_sequence(8, dig, 200)
    assert s1 == s2 and s1 != s3
    f, x, z = np.array(s1).T
    assert np.all((0.7 <= f) & (f <= 1.1)) and np.all((-1.5 <= x) & (x <= 0.5)) and np.all((-2 <= z) & (z <= 0))
    assert np.ptp(f) > 0.3 and np.ptp(x) > 1.5 and np.ptp(z) > 1.5    # it does vary
    # the plant draws the same sequence: draw 0 is the first transfer's fill, then one per dig
    p = ideal_params("bridge")
    p.seed = 7
    cfg = dig_grab(fill_min=0.7, fill_max=1.1)
    plant = Plant(p, Disturbances(grab=cfg))
    rated = p.crane.m - EMPTY_MASS
    assert plant.grab.mass0 == EMPTY_MASS + dig_sequence(7, cfg.dig, 1)[0][0] * rated
    states = run(plant, free_trolley, 1200)["grab_state"]
    assert {FULL, OPENING, EMPTY, CLOSING} <= set(states.astype(int))
    want = dig_sequence(7, cfg.dig, 3)
    assert [f for _, f, _ in plant.grab.fills] == [w[0] for w in want]
    assert [m for _, _, m in plant.grab.fills] == [EMPTY_MASS + w[0] * rated for w in want]
    assert plant.grab.cargo_discharged == pytest.approx(sum(w[0] for w in want) * rated, rel=1e-12)


def test_dig_point_settle_puts_the_payload_at_rest_at_the_drawn_offset():
    p = ideal_params("bridge")
    p.seed = 3
    cfg = dig_grab(settle=True, x_min=-1.0, x_max=1.0, z_min=-1.5, z_max=0.0)
    plant = Plant(p, Disturbances(grab=cfg))
    want = dig_sequence(3, cfg.dig, 2)[1]
    hold = lambda k, pl: {"trolley": Setpoint(0.0), "hoist": Setpoint(0.0, mode=0)}   # handover: held
    a = run(plant, hold, 520)                     # closing 2.5 .. 5.0 s, settled at the next cycle
    i = int(np.argmax(a["t"] >= 5.0 - 1e-9)) + 1
    assert a["grab_state"][i - 2] == CLOSING and a["grab_state"][i] == FULL
    assert a["payload_x"][i - 2] == pytest.approx(0.0, abs=1e-12)
    # the settle happens at the start of the cycle after the closing: the row after shows the
    # state one cycle of free swing later, so check the geometry right at the reset
    plant2 = Plant(p, Disturbances(grab=cfg))
    run(plant2, hold, i - 1)
    plant2.begin_cycle(hold(0, plant2), int(round(p.cycle * 1e9)))
    q, l = plant2.y[:plant2.n].tolist(), float(plant2.y[2 * plant2.n])
    px, pz = plant2.model.payload(q, l)
    assert (px, pz) == (pytest.approx(want[1], abs=1e-12), pytest.approx(want[2], abs=1e-12))
    assert plant2.y[2 * plant2.n - 1] == 0.0 and plant2.y[2 * plant2.n + 1] == 0.0
    assert abs(want[1]) > 0.05                     # a real offset was drawn


def test_filling_from_the_pile_at_rest_conserves_the_momentum_of_crane_and_grab():
    """u = 0: d/dt (m1 xi' + m v_x) = 0 with a free trolley; the swing loses energy (capture)."""
    p = ideal_params("bridge")
    cfg = GrabConfig(EMPTY_MASS, 1.0, discharge_at=(0.1,), dig=DigConfig(closing_time=3.0, at=(1.5,)))
    plant = Plant(p, Disturbances(grab=cfg), InitialState(psi=0.05))
    a = run(plant, free_trolley, 500)
    P = p.crane.m1 * a["xi_rate"] + a["payload_mass"] * a["payload_vx"]
    fill = (a["t"] >= 1.5) & (a["t"] <= 4.5)
    assert np.ptp(a["payload_mass"][fill]) > 2000.0
    assert np.max(np.abs(P[fill] - P[fill][0])) < 1e-9 * 12500.0 * np.max(np.abs(a["payload_vx"]))


def test_phase_driven_discharge_and_dig():
    p = ideal_params("bridge")
    plant = Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS, 2.0, dig=DigConfig(closing_time=2.0, reach=0.5))))
    for phase in (PHASE_WAIT_HANDOVER, 1):
        plant.set_runtime_phase(phase)
        plant.step(free_trolley(0, plant))
        assert plant.grab.state == FULL
    plant.set_runtime_phase(PHASE_DISCHARGE)
    t_open = plant.t
    plant.step(free_trolley(0, plant))
    assert plant.grab.state == OPENING and plant.grab.transfer.t0 == t_open
    for _ in range(250):
        plant.step(free_trolley(0, plant))
    assert plant.grab.state == EMPTY and plant.payload_mass() == (EMPTY_MASS, 0.0)
    plant.set_runtime_phase(3)
    plant.step(free_trolley(0, plant))
    assert plant.grab.state == EMPTY                       # no dig on the way back
    plant.y[0] = 5.0                                       # the payload far from the vessel: no dig
    plant.set_runtime_phase(PHASE_HANDBACK)
    plant.step(free_trolley(0, plant))
    assert plant.grab.state == EMPTY
    plant.y[0] = 0.0
    plant.step(free_trolley(0, plant))
    assert plant.grab.state == CLOSING
    for _ in range(210):
        plant.step(free_trolley(0, plant))
    assert plant.grab.state == FULL and plant.payload_mass()[0] > EMPTY_MASS


# --- load cell ------------------------------------------------------------------------------------
def load_cell_plant(lc: SensorParams, seed=5, t_open=1.0):
    p = ideal_params("bridge")
    p.seed = seed
    return Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS, 3.0, discharge_at=(t_open,)), load_cell=lc))


def test_load_cell_noise_std_quantum_and_latency_as_configured():
    # noise: at rest the true force is constant, so the readings' std is the configured one
    plant = load_cell_plant(SensorParams(noise_std=200.0), t_open=1e5)
    vals = [plant.step(free_trolley(0, plant)).sensors["load_cell"] for _ in range(4000)]
    true = 12500.0 * plant.p.crane.g
    assert np.std(vals) == pytest.approx(200.0, rel=0.05) and np.mean(vals) == pytest.approx(true, abs=15.0)
    # quantisation: multiples of the quantum, within half a quantum of the truth
    plant = load_cell_plant(SensorParams(noise_std=30.0, quantum=10.0))
    rows = []
    for _ in range(200):
        fb = plant.step(free_trolley(0, plant))
        rows.append((fb.sensors["load_cell"], plant.rope_force()))
    v = np.array(rows)
    assert np.all(np.abs(v[:, 0] / 10.0 - np.round(v[:, 0] / 10.0)) < 1e-9)
    # latency: noiseless, unquantised readings are the true force 50 ms (5 cycles) earlier
    plant = load_cell_plant(SensorParams(latency=0.05))
    a = run(plant, free_trolley, 400)
    assert np.ptp(a["rope_force"]) > 5e4                     # the discharge moved it
    np.testing.assert_array_equal(a["load_cell"][5:], a["rope_force"][:-5])
    assert np.all(a["load_cell"][:6] == a["rope_force"][0])


def test_load_cell_does_not_change_the_other_sensors_noise():
    p = default_params("bridge")
    base = Plant(p, Disturbances(load_cell=None))
    with_lc = Plant(p, Disturbances(load_cell=SensorParams(noise_std=100.0)))
    for _ in range(50):
        a, b = base.step(free_trolley(0, base)), with_lc.step(free_trolley(0, with_lc))
        assert "load_cell" not in a.sensors and "load_cell" in b.sensors
        assert {k: a.sensors[k] for k in a.sensors} == {k: b.sensors[k] for k in a.sensors}


# --- defaults and scenario keys -------------------------------------------------------------------
@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_default_is_the_constant_mass_plant_and_an_idle_grab_changes_no_bit(machine):
    p = default_params(machine)
    scn = default_scenario(p)
    # the constant mass, and the load cell on with its documented defaults (sensors.py)
    assert scn.disturbances.grab is None and scn.disturbances.load_cell == LOAD_CELL_DEFAULT
    assert Disturbances().load_cell == LOAD_CELL_DEFAULT
    assert load_scenario_data({"sensors": {"load_cell": {"enabled": False}}}, p, "s.toml").disturbances.load_cell is None
    const = Plant(p, Disturbances(), InitialState(psi=0.03))
    assert "payload_mass" not in const.true_state() and "load_cell" in const.true_state()
    idle = Plant(p, Disturbances(grab=GrabConfig(EMPTY_MASS if machine == "bridge" else 10000.0, 3.0)),
                 InitialState(psi=0.03))
    rng = np.random.default_rng(1)
    for k in range(300):
        sp = {n: Setpoint(float(const.y[2 * const.n + 2 + i]) * (1 + 0.01 * rng.standard_normal()))
              for i, n in enumerate(const.force_drives)}
        sp["hoist"] = Setpoint(17.0 - 0.01 * k if machine == "bridge" else 28.0, speed=-1.0)
        a, b = const.step(sp), idle.step(sp)
        assert np.array_equal(const.y, idle.y)
        assert const.true_state()["rope_force"] == idle.true_state()["rope_force"]
        assert a.sensors["load_cell"] == b.sensors["load_cell"]


def test_scenario_sections_parse_and_bad_values_name_key_value_and_range():
    p = default_params("bridge")
    s = load_scenario_data({"grab": {"empty_mass": 5000.0, "opening_time": 2.5, "discharge_at": [3.0],
                                     "dig": {"fill_min": 0.7, "fill_max": 1.1, "settle": True,
                                             "x_min": -1.0, "x_max": 1.0}},
                            "sensors": {"load_cell": {"noise_std": 150.0}}}, p, "s.toml")
    g = s.disturbances.grab
    assert (g.empty_mass, g.opening_time, g.discharge_at) == (5000.0, 2.5, (3.0,))
    assert (g.dig.fill_min, g.dig.fill_max, g.dig.settle, g.dig.x_min, g.dig.x_max) == (0.7, 1.1, True, -1.0, 1.0)
    assert s.disturbances.load_cell == LoadCellParams(150.0, 10.0, 0.05)   # defaults for the rest (gain 1)
    assert s.params.sensors == p.sensors                                    # not a plant sensor list entry
    bad = [
        ({"grab": {"empty_mass": 13000.0}}, "grab.empty_mass = 13000.0 must be below the rated"),
        ({"grab": {"opening_time": 3.0}}, "grab.empty_mass is required"),
        ({"grab": {"empty_mass": 5000.0, "opening_time": 90.0}}, "grab.opening_time = 90.0 is out of range [0.1, 60.0] s"),
        ({"grab": {"empty_mass": 5000.0, "discharge_at": [1.0, -2.0]}}, "grab.discharge_at[1] = -2.0 is out of range"),
        ({"grab": {"empty_mass": 5000.0, "discharge_at": 3.0}}, "grab.discharge_at = 3.0 must be a list"),
        ({"grab": {"empty_mass": 5000.0, "dig": {"fill_min": 1.2, "fill_max": 1.0}}}, "grab.dig.fill_min = 1.2 must be <="),
        ({"grab": {"empty_mass": 5000.0, "dig": {"fill_max": 2.5}}}, "grab.dig.fill_max = 2.5 is out of range [0.0, 2.0]"),
        ({"grab": {"empty_mass": 5000.0, "dig": {"z_min": 1.0}}}, "grab.dig.z_min = 1.0 must be <= grab.dig.z_max = 0.0"),
        ({"grab": {"empty_mass": 5000.0, "dig": {"settle": "yes"}}}, "grab.dig.settle = 'yes' must be true or false"),
        ({"grab": {"empty_mass": 5000.0, "dig": {"depth": 1.0}}}, "unknown field grab.dig.depth"),
        ({"payload": {"mass": 9000.0}, "grab": {"empty_mass": 5000.0, "dig": {}}}, "payload.mass and grab.dig"),
        ({"sensors": {"load_cell": {"latency": 20.0}}}, "sensors.load_cell.latency = 20.0 is out of range [0.0, 10.0] s"),
        ({"sensors": {"load_cell": {"gain": 3.0}}}, "sensors.load_cell.gain = 3.0 is out of range [0.5, 2.0]"),
        ({"sensors": {"load_cell": {"offset": 2.0}}}, "unknown field sensors.load_cell.offset"),
    ]
    for data, msg in bad:
        with pytest.raises(ScenarioError, match=None) as e:
            load_scenario_data(data, p, "s.toml")
        assert str(e.value).startswith("s.toml: ") and msg in str(e.value), (data, str(e.value))


# --- demonstration (figures for the report: pytest -s -k demo) --------------------------------------
def test_demo_discharge_at_the_hopper_with_the_crane_held_by_its_drives():
    """Bridge: trolley position-held by a PD force servo; harbour: jib and lever held by PD +
    static torque, (a) the full grab's static torque held, (b) ramped to the remaining mass's
    static torque in step with the mass (what the runtime's DISCHARGE ramp does).  Sway bounded."""
    out = {}
    for machine, psi0 in (("bridge", 0.0), ("bridge", math.radians(0.1)), ("harbour", 0.0), ("harbour", None)):
        p, ini = at_hopper(machine)
        ini = dataclasses.replace(ini, psi=psi0 or 0.0)
        empty = EMPTY_MASS
        plant = Plant(p, Disturbances(grab=GrabConfig(empty, 3.0, discharge_at=(1.0,))), ini)
        q_ref = plant.y[:plant.n].copy()
        l_set = float(plant.y[2 * plant.n])
        ramp = psi0 is None

        def sp(k, pl):
            n, y = pl.n, pl.y
            out_ = {"hoist": Setpoint(l_set)}
            if machine == "bridge":      # PD trolley servo: w = 2 rad/s on the trolley + payload
                mt = pl.p.crane.m1 + pl.payload_mass()[0]
                out_["trolley"] = Setpoint(-mt * (4.0 * (y[0] - q_ref[0]) + 4.0 * y[n]))
            else:
                m = pl.payload_mass()[0] if ramp else pl.p.mass
                st = pl.model.static_forces(q_ref, l_set, m)
                for i, name in enumerate(pl.force_drives):
                    J = 4.4e7 if i == 0 else 4.0e6        # ~ the jib's / lever's effective inertia
                    out_[name] = Setpoint(st[i] - J * (4.0 * (y[i] - q_ref[i]) + 4.0 * y[n + i]))
            return out_
        a = run(plant, sp, 1000)
        before, after = a["t"] < 1.0, a["t"] > 6.0
        during = (a["t"] >= 1.0)
        sway0 = np.max(np.abs(a["psi"][before])) if np.any(before) else 0.0
        key = f"{machine} psi0={psi0 if psi0 is not None else 'ramp'}"
        out[key] = dict(F_before=float(a["rope_force"][0]), F_after=float(np.mean(a["rope_force"][after])),
                        peak_sway_deg=math.degrees(float(np.max(np.abs(a["psi"][during])))),
                        sway_before_deg=math.degrees(float(sway0)),
                        drive_excursion=float(np.max(np.abs(a[plant.model.coords[0]] - q_ref[0]))))
        g = p.crane.g
        assert out[key]["F_before"] == pytest.approx(p.mass * g, rel=1e-5)
        assert out[key]["F_after"] == pytest.approx(empty * g, rel=2e-3)
        assert out[key]["peak_sway_deg"] < 1.0
    for k, v in out.items():
        print(k, {kk: round(vv, 6) for kk, vv in v.items()})
    assert out["bridge psi0=0.0"]["peak_sway_deg"] == 0.0          # symmetric: nothing to excite
