"""RK4 sub-stepping against scipy, energy, pendulum periods, static equilibrium, inverse dynamics."""
from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim_plant import Plant, Setpoint, InitialState
from sim_plant.drives import to_ns
from sim_plant.models import BridgeModel, HarbourModel


def bridge_sp(k, l0):
    return {"trolley": Setpoint(3.0e4 * math.sin(0.05 * k) + 1.0e4),
            "hoist": Setpoint(l0 - 0.004 * k, speed=-0.4)}


def harbour_sp(k, plant, static, l0):
    return {"jib": Setpoint(static[0] * (1.0 + 0.02 * math.sin(0.03 * k))),
            "lever": Setpoint(static[1] * (1.0 - 0.03 * math.cos(0.04 * k))),
            "hoist": Setpoint(l0 - 0.003 * k, speed=-0.3)}


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_rk4_substeps_match_solve_ivp(machine, bridge, harbour):
    """Cycle by cycle (setpoints held per cycle, so the reference restarts at every cycle edge)."""
    p = bridge if machine == "bridge" else harbour
    plant = Plant(p, initial=InitialState(psi=0.05, psi_rate=-0.02))
    static = plant.model.static_forces(plant.y[:plant.n], plant.y[2 * plant.n])
    l0 = plant.y[2 * plant.n]
    y_ref = plant.y.copy()
    dt_ns = to_ns(p.cycle)
    ymax = np.abs(y_ref)
    diff = np.zeros_like(y_ref)
    for k in range(200):   # 2 s
        sp = bridge_sp(k, l0) if machine == "bridge" else harbour_sp(k, plant, static, l0)
        plant.begin_cycle(sp, dt_ns)
        t0 = plant.t
        sol = solve_ivp(plant.derivative, (t0, t0 + p.cycle), y_ref, method="DOP853",
                        rtol=1e-10, atol=1e-12)
        assert sol.success
        y_ref = sol.y[:, -1]
        plant.advance(dt_ns)
        ymax = np.maximum(ymax, np.abs(y_ref))
        diff = np.maximum(diff, np.abs(plant.y - y_ref))
    # error of each state relative to its own range over the run (forces ~1e4 N, angles ~0.1 rad)
    worst = float(np.max(diff / np.maximum(ymax, 1e-3)))
    assert not any(plant.locked)           # the comparison ran in the smooth (sliding) regime
    assert abs(plant.y[plant.n - 1]) > 1e-3  # the payload really swings
    assert worst < 1e-8, worst
    print(f"{machine}: max relative state difference RK4(1 ms) vs DOP853: {worst:.2e}")


def _oscillation_energy(model, plant):
    q, qd, l, ld, _ = plant._unpack(plant.y)
    return model.energy(q, qd, l, ld)


def _bridge_free_run(p, psi0, cycle, substeps, duration):
    p.cycle, p.substeps = cycle, substeps
    plant = Plant(p, initial=InitialState(psi=psi0))
    l0 = plant.y[4]
    sp = {"trolley": Setpoint(0.0), "hoist": Setpoint(l0)}
    E = [_oscillation_energy(plant.model, plant)]
    for _ in range(int(round(duration / cycle))):
        plant.step(sp)
        E.append(_oscillation_energy(plant.model, plant))
    E = np.array(E)
    cr = p.crane
    E_min = p.mass * cr.g * (cr.zt - l0)   # hanging at rest
    assert plant.y[5] == 0.0               # hoist held: l' = 0 exactly, no work by the hoist
    return E, E_min, plant


def test_energy_conserved_without_input_or_friction(bridge):
    """Bridge, free trolley, no friction, hoist at rest, 60 s at 1 ms substeps.

    Bound: RK4 on an oscillation of frequency w loses |R(iwh)|^2 - 1 = -(wh)^6/72 + O((wh)^8) of its
    energy per step; w = sqrt(g/l (m1+m)/m1) ~ 1 rad/s gives 2e-20 per step, 1e-15 over 60000 steps,
    so the drift is rounding: ~ sqrt(N) eps ~ 1e-13.  1e-11 leaves a margin of 100."""
    E, E_min, _ = _bridge_free_run(bridge, 0.3, 0.01, 10, 60.0)
    drift = np.max(np.abs(E - E[0])) / (E[0] - E_min)
    print(f"bridge energy drift over 60 s (1 ms): {drift:.2e}")
    assert drift < 1e-11


def test_energy_drift_follows_rk4_theory_at_coarse_steps(bridge):
    """At h = 0.1 s and 0.2 s the RK4 energy loss must match the amplification factor
    |R(iwh)|^2 = 1 - x^6/72 + x^8/576 (x = wh) of the linearised free-trolley mode.  This is what
    makes the 1 ms bound above meaningful (and it fails if the integrator is not RK4)."""
    cr = bridge.crane
    w = math.sqrt(cr.g / cr.zt * (cr.m1 + bridge.mass) / cr.m1)
    for h in (0.1, 0.2):
        E, E_min, _ = _bridge_free_run(bridge, 0.01, h, 1, 400.0)
        N = int(round(400.0 / h))
        x = w * h
        predicted = 1.0 - (1.0 - x ** 6 / 72 + x ** 8 / 576) ** N
        measured = (E[0] - E[-1]) / (E[0] - E_min)
        print(f"h={h}: energy loss measured {measured:.4e}, RK4 theory {predicted:.4e}")
        assert measured == pytest.approx(predicted, rel=0.03)


def _harbour_drift(harbour, substeps):
    harbour.substeps = substeps
    plant = Plant(harbour, initial=InitialState(psi=0.2))
    n = plant.n
    plant.y[2 * n + 2:] = 0.0
    l0 = plant.y[2 * n]
    sp = {"jib": Setpoint(0.0), "lever": Setpoint(0.0), "hoist": Setpoint(l0)}
    E0 = _oscillation_energy(plant.model, plant)
    cr = harbour.crane
    span = (cr.m1 * cr.lc1 + (cr.m2 + harbour.mass) * cr.l1) * cr.g
    drift = 0.0
    for _ in range(1000):
        plant.step(sp)
        drift = max(drift, abs(_oscillation_energy(plant.model, plant) - E0) / span)
    assert np.max(np.abs(plant.y[n:2 * n])) > 0.1     # it really moved (fell through large angles)
    return drift


def test_harbour_energy_conserved_with_zero_torques(harbour):
    """Harbour crane, M_A = M_B = 0 (a three-link pendulum falling from the start pose, rates up
    to ~1 rad/s), hoist at rest, 10 s.  Normalised by the jib potential span (m1 lc1 + (m2+m) l1) g.
    The drift must be RK4 truncation: halving the step must cut it by >= 2^4 (within 25 %); a
    non-conservative term in the equations would give an h-independent drift instead."""
    d1 = _harbour_drift(harbour, 10)    # 1 ms
    d2 = _harbour_drift(harbour, 5)     # 2 ms
    print(f"harbour energy drift over 10 s: {d1:.2e} (1 ms), {d2:.2e} (2 ms), ratio {d2 / d1:.1f}")
    assert d2 / d1 > 12.0
    assert d1 < 2e-9


def _zero_crossing_period(ts, xs):
    ts, xs = np.asarray(ts), np.asarray(xs)
    idx = np.nonzero((xs[:-1] < 0) & (xs[1:] >= 0))[0]
    tc = ts[idx] - xs[idx] * (ts[idx + 1] - ts[idx]) / (xs[idx + 1] - xs[idx])
    return (tc[-1] - tc[0]) / (len(tc) - 1)


def _exact_period(l, g, amp):
    """Period of the non-linear pendulum: 4 sqrt(l/g) K(sin^2(amp/2))."""
    return float(4 * mp.sqrt(l / g) * mp.ellipk(mp.sin(amp / 2) ** 2))


@pytest.mark.parametrize("amp", [0.01, 0.2])
def test_bridge_pendulum_period_trolley_fixed(bridge, amp):
    bridge.cycle, bridge.substeps = 0.02, 10    # 2 ms steps: RK4 phase error (wh)^4/120 ~ 3e-14
    plant = Plant(bridge, initial=InitialState(psi=amp))
    l = plant.y[4]
    sp = {"trolley": Setpoint(0.0, enable=False), "hoist": Setpoint(l)}   # trolley braked
    ts, ps = [0.0], [amp]
    for _ in range(2500):
        plant.step(sp)
        ts.append(plant.t)
        ps.append(plant.y[1])
    assert plant.locked[0] and plant.y[0] == 0.0
    T = _zero_crossing_period(ts, ps)
    T0 = 2 * math.pi * math.sqrt(l / bridge.crane.g)
    print(f"amp {amp}: T = {T:.9f} s, 2 pi sqrt(l/g) = {T0:.9f}, rel diff {(T - T0) / T0:.2e}")
    assert T == pytest.approx(_exact_period(l, bridge.crane.g, amp), rel=1e-6)
    if amp <= 0.01:
        assert T == pytest.approx(T0, rel=1e-5)
    else:
        assert abs(T - T0) / T0 > 2e-3    # the model is really non-linear (0.25 % at 0.2 rad)


def test_bridge_pendulum_period_trolley_free(bridge):
    """Free trolley, no friction: the payload-trolley mode has w^2 = g/l (m1 + m)/m1 for small
    angles.  Exact period at amplitude a: momentum (m1+m) xi' = m l cos(psi) psi' is conserved (0),
    so the reduced inertia is I(psi) = m l^2 (1 - mu cos^2 psi), mu = m/(m1+m), and
    T = 4 int_0^a sqrt(I(psi) / (2 m g l (cos psi - cos a))) dpsi (mpmath quadrature)."""
    bridge.cycle, bridge.substeps = 0.02, 10
    amp = 0.01
    plant = Plant(bridge, initial=InitialState(psi=amp))
    l = plant.y[4]
    sp = {"trolley": Setpoint(0.0), "hoist": Setpoint(l)}
    ts, ps = [0.0], [0.01]
    for _ in range(2500):
        plant.step(sp)
        ts.append(plant.t)
        ps.append(plant.y[1])
    cr = bridge.crane
    m, g = bridge.mass, cr.g
    mu = m / (cr.m1 + m)

    def integrand(s):   # u = amp sin(s); cos u - cos a = 2 sin((a+u)/2) sin((a-u)/2), a - u = 2a w^2
        w = mp.sin(mp.pi / 4 - s / 2)
        u = amp * mp.sin(s)
        dcos = 2 * mp.sin((amp + u) / 2) * mp.sin(amp * w * w)
        return mp.sqrt(m * l * l * (1 - mu * mp.cos(u) ** 2) / (2 * m * g * l * dcos)) * amp * mp.cos(s)
    T_exact = float(4 * mp.quad(integrand, [0, mp.pi / 2]))
    T0 = 2 * math.pi * math.sqrt(l * cr.m1 / (g * (cr.m1 + m)))
    T = _zero_crossing_period(ts, ps)
    print(f"free trolley: T = {T:.9f}, exact {T_exact:.9f}, small-angle {T0:.9f}")
    assert T == pytest.approx(T_exact, rel=1e-6)
    assert T == pytest.approx(T0, rel=1e-4)


def test_harbour_payload_period_jib_and_lever_held(harbour):
    harbour.cycle, harbour.substeps = 0.02, 10
    plant = Plant(harbour, initial=InitialState(psi=0.01))
    n = plant.n
    l = plant.y[2 * n]
    q0 = plant.y[:2].copy()
    sp = {"jib": Setpoint(0.0, enable=False), "lever": Setpoint(0.0, enable=False),
          "hoist": Setpoint(l)}
    ts, ps = [0.0], [0.01]
    for _ in range(3000):
        plant.step(sp)
        ts.append(plant.t)
        ps.append(plant.y[2])
    assert all(plant.locked) and np.array_equal(plant.y[:2], q0)
    T = _zero_crossing_period(ts, ps)
    T0 = 2 * math.pi * math.sqrt(l / harbour.crane.g)
    print(f"harbour: T = {T:.9f} s vs {T0:.9f} s, rel {(T - T0) / T0:.2e}")
    assert T == pytest.approx(_exact_period(l, harbour.crane.g, 0.01), rel=1e-6)
    assert T == pytest.approx(T0, rel=1e-5)


def test_bridge_at_rest_stays_at_rest(bridge):
    plant = Plant(bridge)
    y0 = plant.y.copy()
    sp = {"trolley": Setpoint(0.0), "hoist": Setpoint(y0[4])}
    for _ in range(1000):
        plant.step(sp)
    assert np.max(np.abs(plant.y - y0)) <= 1e-12


def test_harbour_at_rest_with_static_torques_stays_at_rest(harbour):
    """M_A, M_B = static torques computed here from the potential energy (mpmath gradient of
    V(phi, theta) of the geometry), not from the plant."""
    plant = Plant(harbour)
    n = plant.n
    cr, m = harbour.crane, harbour.mass
    phi0, th0 = plant.y[0], plant.y[1]
    l = plant.y[2 * n]
    mp.mp.dps = 40

    def V(phi, th):
        zG1 = cr.lc1 * mp.sin(phi)
        zG2 = cr.l1 * mp.sin(phi) - cr.lc2 * mp.cos(th)
        zP = cr.l1 * mp.sin(phi) - cr.l2 * mp.cos(th) - l
        return cr.g * (cr.m1 * zG1 + cr.m2 * zG2 + m * zP)
    MA = float(mp.diff(lambda a: V(a, mp.mpf(th0)), mp.mpf(phi0)))
    MB = float(mp.diff(lambda b: V(mp.mpf(phi0), b), mp.mpf(th0)))
    plant.y[2 * n + 2:] = (MA, MB)     # the drives already deliver the static torques
    y0 = plant.y.copy()
    sp = {"jib": Setpoint(MA), "lever": Setpoint(MB), "hoist": Setpoint(l)}
    for _ in range(1000):
        plant.step(sp)
    assert np.max(np.abs(plant.y[:2 * n] - y0[:2 * n])) <= 1e-9
    # and it is a real equilibrium test: 1 % less jib torque makes it move
    plant2 = Plant(harbour)
    plant2.y[2 * n + 2:] = (0.99 * MA, MB)
    for _ in range(100):
        plant2.step({"jib": Setpoint(0.99 * MA), "lever": Setpoint(MB), "hoist": Setpoint(l)})
    assert abs(plant2.y[0] - phi0) > 1e-3


def test_bridge_feedforward_reproduces_planned_path(bridge):
    """Library inverse check: with F_d = m1 xi'' + m x'' and the rope length l(t) of the plan, the
    forward model (no friction) moves the payload along the planned path x(t), z(t)."""
    mp.mp.dps = 30
    cr = bridge.crane
    m, m1, g, zt, tc = bridge.mass, cr.m1, cr.g, cr.zt, cr.tc

    def s7(u):   # smooth step, derivatives 1..3 vanish at 0 and 1
        u = mp.mpf(u)
        if u <= 0:
            return mp.mpf(0)
        if u >= 1:
            return mp.mpf(1)
        return 35 * u ** 4 - 84 * u ** 5 + 70 * u ** 6 - 20 * u ** 7

    def x(t): return cr.xk * s7(t / tc)
    def z(t): return cr.zk * s7(t / tc)
    def psi(t): return mp.atan2(mp.diff(x, t, 2), mp.diff(z, t, 2) + g)
    def rope(t): return (zt - z(t)) / mp.cos(psi(t))
    def xi(t): return x(t) + (zt - z(t)) * mp.tan(psi(t))

    model = BridgeModel(cr, m)

    def rhs(t, y):
        tm = mp.mpf(t)
        l, ld, ldd = (float(mp.diff(rope, tm, k)) for k in range(3))
        Fd = m1 * float(mp.diff(xi, tm, 2)) + m * float(mp.diff(x, tm, 2))
        q, qd = y[:2], y[2:]
        qdd = np.linalg.solve(model.mass_matrix(q, l), model.forces(q, qd, l, ld, ldd, np.array([Fd, 0.0])))
        return np.concatenate([qd, qdd])

    t1 = 0.6 * tc
    sol = solve_ivp(rhs, (0.0, t1), [0.0, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=np.linspace(0, t1, 13))
    assert sol.success
    err = 0.0
    for t, yv in zip(sol.t, sol.y.T):
        l = float(rope(mp.mpf(t)))
        px, pz = model.payload(yv[:2], l)
        err = max(err, abs(px - float(x(t))), abs(pz - float(z(t))))
    print(f"bridge feed-forward path error {err:.2e} m")
    assert err < 1e-7
