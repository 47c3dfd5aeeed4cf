"""Test oracle: the straightforward numpy implementation of the plant core, as it was before the
plain-float rewrite of sim_plant/plant.py (commit 453d92a), kept verbatim apart from the imports
and the removed duplicate dataclasses.  test_plant_fast_path.py checks that the optimised
integrator reproduces it; bench/plant_speed.py times the two.  Not used by the plant itself.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from sim_plant.disturbances import Disturbances
from sim_plant.drives import DriveLogic, Setpoint, to_ns
from sim_plant.params import PlantParams
from sim_plant.plant import DriveFeedback, Feedback, InitialState
from sim_plant.sensors import Sensor
from sim_plant.models import make_model


def rk4_step(f, t, y, h):
    """One classical fourth-order Runge-Kutta step."""
    k1 = f(t, y)
    k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
    k4 = f(t + h, y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _small_solve(M, f):
    """M x = f for the 1x1 / 2x2 / 3x3 mass matrices (symmetric positive definite): Cramer's rule in
    plain floats, ~10x cheaper than numpy.linalg.solve's per-call overhead (the plant's hot path);
    larger systems and (near-)singular ones go to numpy."""
    n = len(f)
    if n == 1:
        return np.array([f[0] / M[0, 0]])
    if n == 2:
        a, b, c, d = float(M[0, 0]), float(M[0, 1]), float(M[1, 0]), float(M[1, 1])
        det = a * d - b * c
        if det != 0.0 and abs(det) > 1e-12 * (abs(a * d) + abs(b * c)):
            f0, f1 = float(f[0]), float(f[1])
            return np.array([(d * f0 - b * f1) / det, (a * f1 - c * f0) / det])
    elif n == 3:
        (a, b, c), (d, e, g), (h, i, j) = M.tolist()
        A, B, C = e * j - g * i, g * h - d * j, d * i - e * h
        det = a * A + b * B + c * C
        if det != 0.0 and abs(det) > 1e-12 * (abs(a * A) + abs(b * B) + abs(c * C)):
            f0, f1, f2 = float(f[0]), float(f[1]), float(f[2])
            return np.array([(A * f0 + (c * i - b * j) * f1 + (b * g - c * e) * f2) / det,
                             (B * f0 + (a * j - c * h) * f1 + (c * d - a * g) * f2) / det,
                             (C * f0 + (b * h - a * i) * f1 + (a * e - b * d) * f2) / det])
    return np.linalg.solve(M, f)


class ReferencePlant:
    def __init__(self, params: PlantParams, disturbances: Disturbances | None = None,
                 initial: InitialState | None = None):
        self.p = params
        self.dist = disturbances or Disturbances()
        self.model = make_model(params)
        self.n = n = self.model.n_q
        self.machine = params.machine
        self.force_drives = tuple(params.drives)           # ('trolley',) or ('jib', 'lever')
        self.k = len(self.force_drives)
        self.friction_coords = tuple(range(self.k))        # drive j acts on coordinate j
        ini = initial or InitialState()
        cr = params.crane
        if self.machine == "bridge":
            l_enc = cr.zt if ini.rope_length is None else ini.rope_length
            q0 = [0.0 if ini.xi is None else ini.xi, ini.psi]
        else:
            c_z = cr.zk + cr.b + cr.tip_height
            l_enc = c_z if ini.rope_length is None else ini.rope_length
            if ini.phi is None or ini.theta is None:
                phi, th = self.model.inverse_kinematics(0.0, c_z)
            else:
                phi, th = ini.phi, ini.theta
            q0 = [phi, th, ini.psi]
        l_true = l_enc + params.rope_length_error
        if l_true <= 0.0:
            raise ValueError(f"true rope length {l_true} m must be > 0")
        y = np.zeros(2 * n + 2 + self.k)
        y[:n] = q0
        y[n + n - 1] = ini.psi_rate
        y[2 * n] = l_true
        static = self.model.static_forces(np.array(q0), l_true)
        # The drives start holding the load (the manual part of the cycle left the crane at rest),
        # within their limits: a limit below the static torque is a real deficit, not hidden here.
        for i, name in enumerate(params.drives):
            lim = params.drive_limit(name)
            y[2 * n + 2 + i] = max(-lim, min(lim, static[i]))
        self.y = y
        self.t_ns = 0
        self.cycle = 0
        self.drive_logic = {name: DriveLogic(name, params.drive_limit(name), params.drives[name].watchdog,
                                             initial_command=float(static[i]))
                            for i, name in enumerate(self.force_drives)}
        self.drive_logic["hoist"] = DriveLogic("hoist", params.drive_limit("hoist"), params.hoist.watchdog,
                                               initial_command=l_enc)
        self.locked = [False] * self.k
        self.slip_dir = [0.0] * self.k
        self.hold = [0.0] * self.k
        self.capacity = [0.0] * self.k
        self.limit_active = {name: False for name in self.drive_logic}
        ss = np.random.SeedSequence(params.seed)
        names = sorted(params.sensors)
        rngs = [np.random.Generator(np.random.PCG64(s)) for s in ss.spawn(len(names))]
        self.sensors = {nm: Sensor(nm, params.sensors[nm], r, self._true_sensor(nm))
                        for nm, r in zip(names, rngs)}
        self._update_capacity()
        self._decide_modes(0.0)
        self.last_feedback: Feedback | None = None

    # ------------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.t_ns * 1e-9

    def _unpack(self, y):
        n = self.n
        return y[:n], y[n:2 * n], y[2 * n], y[2 * n + 1], y[2 * n + 2:]

    def _coulomb_level(self, j: int) -> float:
        p = self.p
        if self.machine == "bridge":
            return p.friction.coulomb_coeff * (p.crane.m1 + p.mass) * p.crane.g
        return 0.0

    def _brake_capacity(self, j: int) -> float:
        p, name = self.p, self.force_drives[j]
        if self.machine == "bridge":
            return p.drives[name].brake_decel * (p.crane.m1 + p.mass)
        return p.drives[name].brake_factor * p.drive_limit(name)

    def _update_capacity(self):
        for j, name in enumerate(self.force_drives):
            c = self._coulomb_level(j)
            if self.drive_logic[name].braking:
                c += self._brake_capacity(j)
            self.capacity[j] = c

    def _hoist_ldd(self, l, ld):
        hl = self.drive_logic["hoist"]
        if hl.braking:
            v_cmd = 0.0
        else:
            v_cmd = max(-hl.limit, min(hl.limit, self._hoist_v(l)))
        return (v_cmd - ld) / self.p.hoist.tau

    def _hoist_v(self, l):
        """Unsaturated hoist speed command: mode 1 length loop + feed-forward, mode 2 speed."""
        hl = self.drive_logic["hoist"]
        if hl.mode == 2:
            return hl.speed
        return hl.speed + self.p.hoist.kp * (hl.command - (l - self.p.rope_length_error))

    def _gen_forces(self, q, qd, act, kinetic):
        Q = np.zeros(self.n)
        Q[: self.k] = act
        if self.machine == "bridge":
            Q[0] -= self.p.friction.viscous * qd[0]
        for j in range(self.k):
            if not self.locked[j]:
                Q[j] += kinetic[j]
        return Q

    def _solve(self, M, f):
        """q'' with the locked coordinates held; returns (q'', hold forces)."""
        free = [i for i in range(self.n) if i >= self.k or not self.locked[i]]
        qdd = np.zeros(self.n)
        if len(free) == self.n:
            qdd = _small_solve(M, f)
        else:
            qdd[free] = _small_solve(M[np.ix_(free, free)], f[free])
        hold = M @ qdd - f     # generalised force the locks supply (0 on free coordinates)
        return qdd, hold

    def _accel(self, t, y):
        q, qd, l, ld, act = self._unpack(y)
        ldd = self._hoist_ldd(l, ld)
        kinetic = [-self.capacity[j] * self.slip_dir[j] for j in range(self.k)]
        Q = self._gen_forces(q, qd, act, kinetic)
        M = self.model.mass_matrix(q, l)
        f = self.model.forces(q, qd, l, ld, ldd, Q, self.dist.wind.force(t))
        qdd, hold = self._solve(M, f)
        return qdd, ldd, hold

    def derivative(self, t, y):
        """dy/dt with the current cycle's drive commands and the current stick/slip modes."""
        n = self.n
        _, qd, _, ld, act = self._unpack(y)
        qdd, ldd, _ = self._accel(t, y)
        dy = np.empty_like(y)
        dy[:n] = qd
        dy[n:2 * n] = qdd
        for j in range(self.k):
            if self.locked[j]:
                dy[j] = 0.0
                dy[n + j] = 0.0
        dy[2 * n] = ld
        dy[2 * n + 1] = ldd
        for i, name in enumerate(self.force_drives):
            dl = self.drive_logic[name]
            target = 0.0 if dl.braking else dl.saturated_command()
            dy[2 * n + 2 + i] = (target - act[i]) / self.p.drives[name].tau
        return dy

    def _decide_modes(self, t, h=0.0):
        """Stick/slip decision at a substep start (see module doc), with the early stop of a
        coordinate the left-over resistance stops within the substep (sim_plant/plant.py)."""
        n = self.n
        early = {}
        for j in range(self.k):
            if not self.locked[j]:
                v = self.y[n + j]
                if v != 0.0 and h > 0.0 and self.capacity[j] > 0.0:
                    mjj = float(self.model.mass_matrix(self.y[:n], self.y[2 * n])[j, j])
                    if abs(v) * mjj <= self.capacity[j] * h:
                        early[j] = (v, mjj)
                        self.y[n + j] = 0.0
                        self.locked[j] = True
                        continue
                if v != 0.0:
                    self.slip_dir[j] = math.copysign(1.0, v)
                elif self.capacity[j] > 0.0:
                    self.locked[j] = True
        for _ in range(self.k + 1):
            if not any(self.locked):
                break
            _, _, hold = self._accel(t, self.y)
            worst, ratio = None, 1.0
            for j in range(self.k):
                if self.locked[j]:
                    self.hold[j] = hold[j]
                    cap = self.capacity[j]
                    r = math.inf if cap <= 0.0 else abs(hold[j]) / cap
                    if r > ratio or (cap <= 0.0 and hold[j] != 0.0):
                        worst, ratio = j, r
            if worst is None:
                break
            self.locked[worst] = False
            self.slip_dir[worst] = -math.copysign(1.0, self.hold[worst])
        for j, (v, mjj) in early.items():
            if not self.locked[j] or abs(v) * mjj > (self.capacity[j] - abs(self.hold[j])) * h:
                self.locked[j] = False
                self.y[n + j] = v
                self.slip_dir[j] = math.copysign(1.0, v)
        for j in range(self.k):
            if not self.locked[j]:
                self.hold[j] = 0.0

    def _after_substep(self):
        n = self.n
        for j in range(self.k):
            if not self.locked[j] and self.capacity[j] > 0.0:
                if self.y[n + j] * self.slip_dir[j] <= 0.0:
                    self.y[n + j] = 0.0
                    self.locked[j] = True

    # ------------------------------------------------------------------------------------------
    def begin_cycle(self, setpoints: Mapping[str, Setpoint | None], dt_ns: int):
        """Drive logic for the cycle that starts now (watchdog, faults, brakes)."""
        t = self.t
        n = self.n
        for name, dl in self.drive_logic.items():
            was_braking = dl.braking
            dl.just_tripped = False
            for fault in self.dist.drive_faults:
                if fault.drive == name:
                    dl.inject_fault(fault.active(t))
            dl.update(setpoints.get(name), dt_ns)
            if name in self.force_drives:
                i = self.force_drives.index(name)
                if dl.just_tripped:
                    self.y[2 * n + 2 + i] = 0.0       # STO: torque off at once, brake falls in
                elif was_braking and not dl.braking:
                    # torque proving: the drive takes over the load the brake held
                    self.y[2 * n + 2 + i] = max(-dl.limit, min(dl.limit, self.hold[i]
                                                                if self.locked[i] else 0.0))
                self.limit_active[name] = (not dl.braking) and abs(dl.command) > dl.limit
        hl = self.drive_logic["hoist"]
        if not hl.braking:
            _, _, l, _, _ = self._unpack(self.y)
            self.limit_active["hoist"] = abs(self._hoist_v(l)) > hl.limit
        else:
            self.limit_active["hoist"] = False
        self._update_capacity()

    def advance(self, dt_ns: int):
        """Integrate one cycle of dt_ns with the commands set by begin_cycle."""
        steps = self.p.substeps
        h_ns = dt_ns / steps
        h = h_ns * 1e-9
        t0 = self.t_ns
        for s in range(steps):
            ts = (t0 + s * h_ns) * 1e-9
            self._decide_modes(ts, h)
            self.y = rk4_step(self.derivative, ts, self.y, h)
            self._after_substep()
        self.t_ns = t0 + dt_ns
        self.cycle += 1

    def step(self, setpoints: Mapping[str, Setpoint | None], dt_cycle: float | None = None) -> Feedback:
        """Advance exactly one cycle and return the feedback at its end."""
        dt_ns = to_ns(self.p.cycle if dt_cycle is None else dt_cycle)
        if dt_ns <= 0:
            raise ValueError(f"dt_cycle = {dt_cycle} s must be > 0")
        self.begin_cycle(setpoints, dt_ns)
        self.advance(dt_ns)
        self.last_feedback = self.feedback()
        return self.last_feedback

    # ------------------------------------------------------------------------------------------
    def _true_sensor(self, name: str) -> float:
        q, qd, l, ld, act = self._unpack(self.y)
        if name == "rope_length":
            return l - self.p.rope_length_error
        if name == "rope_angle":
            return q[-1]
        if name == "trolley_position":
            return q[0]
        if name == "jib_angle":
            return q[0]
        if name == "lever_angle":
            return q[1]
        raise KeyError(f"unknown sensor {name!r}")

    def feedback(self) -> Feedback:
        q, qd, l, ld, act = self._unpack(self.y)
        drives = {}
        for i, name in enumerate(self.force_drives):
            drives[name] = DriveFeedback(self.drive_logic[name].status(self.limit_active[name]),
                                         float(act[i]), float(qd[i]))
        drives["hoist"] = DriveFeedback(self.drive_logic["hoist"].status(self.limit_active["hoist"]),
                                        float(ld), float(ld))
        sensors = {nm: s.sample(self.t_ns, self._true_sensor(nm)) for nm, s in self.sensors.items()}
        return Feedback(self.cycle, self.t, drives, sensors)

    def true_state(self) -> dict[str, float]:
        """The true state at the current time, flat (one trace row)."""
        q, qd, l, ld, act = self._unpack(self.y)
        qdd, ldd, _ = self._accel(self.t, self.y)
        for j in range(self.k):
            if self.locked[j]:
                qdd[j] = 0.0
        px, pz = self.model.payload(q, l)
        vx, vz = self.model.payload_velocity(q, qd, l, ld)
        ax, az = self.model.payload_acceleration(q, qd, qdd, l, ld, ldd)
        fw = self.dist.wind.force(self.t)
        m, g, psi = self.p.mass, self.p.crane.g, q[-1]
        rope_force = m * ((ax - fw / m) * math.sin(psi) + (az + g) * math.cos(psi))
        row = {"t": self.t}
        for i, c in enumerate(self.model.coords):
            row[c] = float(q[i])
            row[c + "_rate"] = float(qd[i])
        row.update(rope_length=float(l), rope_rate=float(ld), rope_accel=float(ldd))
        for i, name in enumerate(self.force_drives):
            row[name + "_output"] = float(act[i])
            row[name + "_command"] = self.drive_logic[name].command
        row["hoist_command"] = self.drive_logic["hoist"].command
        for name, dl in self.drive_logic.items():
            row[name + "_status"] = dl.status(self.limit_active[name])
        row.update(payload_x=px, payload_z=pz, payload_vx=vx, payload_vz=vz,
                   payload_ax=ax, payload_az=az, rope_force=rope_force, wind=fw)
        row["energy"] = self.model.energy(q, qd, l, ld)
        return row
