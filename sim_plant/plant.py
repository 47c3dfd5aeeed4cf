"""The deterministic plant core: ``Plant.step(setpoints, dt_cycle) -> Feedback``.

No I/O, no clock: the CAN adapter (``can_io.py``) or a test calls ``step`` once per cycle.

State vector y = [q (n), q' (n), l, l', act (k)]:
  bridge : q = (xi, psi),          act = (F_d,)
  harbour: q = (phi, theta, psi),  act = (M_A, M_B)
l is the TRUE rope length; the hoist encoder reads l - rope_length_error.

Per cycle: drive logic (watchdog, faults, brakes) -> ``substeps`` fixed RK4 steps with the setpoints
held (zero-order hold) -> sensors -> feedback.  Inside the ODE:
  act'  = (sat(command) - act) / tau          (0 target while faulted/disabled; STO at the trip)
  l''   = (v_cmd - l') / tau_h,  v_cmd = sat(v_ff + kp (l_set - (l - rope_length_error)), v_max)
          (v_cmd = 0 while the hoist holds)
  M(q, l) q'' = f(q, q', l, l', l'', Q),  Q = drive + friction + brake (+ wind on the payload)

Coulomb friction and brakes are stick/slip elements on the drive coordinates (trolley xi; jib phi,
lever theta): capacity C = Coulomb level (+ brake when applied).  At each substep start a stuck
coordinate stays stuck while the force needed to hold it is <= C (else it breaks away towards the
net force); a sliding one gets the kinetic force -C sign(q') for the whole substep, and sticks
(q' := 0) at the end of the substep in which q' reaches or crosses zero.  So the ODE is smooth
inside every substep and RK4 keeps its order there; the stick event costs at most one substep.
A sliding coordinate that the resistance left over from holding it (C - |hold|) stops within the
coming substep (|q'| M_jj <= (C - |hold|) h) is stuck at the substep's start instead: applying the
full kinetic force for the whole substep would reverse it, and with a brake's large C on a nearly
stopped jib that reversal is a jolt through the rest of the machine (a payload swing from nothing).

Grab cycle (``Disturbances.grab``, off by default; physics in ``models.py`` and ``grab.py``): the
payload mass m(t) is evaluated at every RK4 stage time (a smooth function of t, so RK4 keeps its
order; a transfer starts at a cycle start when the runtime's phase triggers it, at its scheduled
time otherwise).  The runtime's phase comes from the Command frame (``set_runtime_phase``); the
grab's events are decided once per cycle in ``begin_cycle`` (discharge in DISCHARGE; dig in
WAIT_HANDOVER / HANDBACK near O; optional "settled at the dig point" reset of the pendulum when the
closing ends).  Friction and brake capacities use the payload mass at the cycle start (wheel
load).  Load cell (``Disturbances.load_cell``, on by default): the rope force through a
``Sensor`` (noise, quantisation, latency), ``Feedback.sensors["load_cell"]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .disturbances import Disturbances
from .drives import DriveLogic, Setpoint, to_ns
from .grab import GrabCycle
from .models import make_model
from .params import PlantParams
from .sensors import Sensor, load_cell_rng


@dataclass
class DriveFeedback:
    status: int
    actual: float      # force [N] / torque [N m] at the drive output; hoist: rope speed [m/s]
    speed: float       # coordinate speed: xi' [m/s], phi'/theta' [rad/s], hoist l' [m/s]


@dataclass
class Feedback:
    cycle: int
    t: float
    drives: dict[str, DriveFeedback]
    sensors: dict[str, float]


def rk4_step(f, t, y, h):
    """One classical fourth-order Runge-Kutta step on a list of floats.

    Lists, not numpy arrays: the state has 6-9 entries, where numpy's per-operation overhead is
    ~10x the arithmetic (the plant runs inside a TCG VM).  Same operation order as the array form
    y + h/6 (k1 + 2 k2 + 2 k3 + k4), so the result is the same in every bit."""
    hh = 0.5 * h
    k1 = f(t, y)
    k2 = f(t + 0.5 * h, [a + hh * b for a, b in zip(y, k1)])
    k3 = f(t + 0.5 * h, [a + hh * b for a, b in zip(y, k2)])
    k4 = f(t + h, [a + h * b for a, b in zip(y, k3)])
    h6 = h / 6.0
    return [a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]


def _small_solve(M, f):
    """M x = f for the 1x1 / 2x2 / 3x3 mass matrices (rows of floats, symmetric positive definite):
    Cramer's rule in plain floats, ~10x cheaper than numpy.linalg.solve's per-call overhead (the
    plant's hot path); larger systems and (near-)singular ones go to numpy."""
    n = len(f)
    if n == 1:
        return [f[0] / M[0][0]]
    if n == 2:
        (a, b), (c, d) = M
        det = a * d - b * c
        if det != 0.0 and abs(det) > 1e-12 * (abs(a * d) + abs(b * c)):
            f0, f1 = f
            return [(d * f0 - b * f1) / det, (a * f1 - c * f0) / det]
    elif n == 3:
        (a, b, c), (d, e, g), (h, i, j) = M
        A, B, C = e * j - g * i, g * h - d * j, d * i - e * h
        det = a * A + b * B + c * C
        if det != 0.0 and abs(det) > 1e-12 * (abs(a * A) + abs(b * B) + abs(c * C)):
            f0, f1, f2 = f
            return [(A * f0 + (c * i - b * j) * f1 + (b * g - c * e) * f2) / det,
                    (B * f0 + (a * j - c * h) * f1 + (c * d - a * g) * f2) / det,
                    (C * f0 + (b * h - a * i) * f1 + (a * e - b * d) * f2) / det]
    return [float(x) for x in np.linalg.solve(np.array(M, dtype=float), np.array(f, dtype=float))]


@dataclass
class InitialState:
    """Initial pose; None entries take the default (payload at rest at O, rope vertical)."""
    xi: float | None = None       # bridge trolley position [m]
    phi: float | None = None      # harbour jib angle [rad]
    theta: float | None = None    # harbour lever angle [rad]
    psi: float = 0.0              # rope angle [rad]
    psi_rate: float = 0.0         # [rad/s]
    rope_length: float | None = None  # rope length as the hoist encoder reads it [m]


class Plant:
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
        self.runtime_phase: int | None = None
        self.grab = (None if self.dist.grab is None else
                     GrabCycle.create(self.dist.grab, cr.m, params.mass, params.seed))
        self._m_cycle = None if self.grab is None else self.grab.mass0   # mass at the cycle start
        static = self.model.static_forces(np.array(q0), l_true, self._m_cycle)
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
        self._freeze_drives()
        self._decide_modes(0.0, self.y.tolist())
        self.load_cell = None
        if self.dist.load_cell is not None:
            self.load_cell = Sensor("load_cell", self.dist.load_cell, load_cell_rng(params.seed),
                                    self.rope_force())
        self.last_feedback: Feedback | None = None

    # ------------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.t_ns * 1e-9

    def _unpack(self, y):
        n = self.n
        return y[:n], y[n:2 * n], y[2 * n], y[2 * n + 1], y[2 * n + 2:]

    def _mass_now(self) -> float:
        return self.p.mass if self._m_cycle is None else self._m_cycle

    def _coulomb_level(self, j: int) -> float:
        p = self.p
        if self.machine == "bridge":
            return p.friction.coulomb_coeff * (p.crane.m1 + self._mass_now()) * p.crane.g
        return 0.0

    def _brake_capacity(self, j: int) -> float:
        p, name = self.p, self.force_drives[j]
        if self.machine == "bridge":
            return p.drives[name].brake_decel * (p.crane.m1 + self._mass_now())
        return p.drives[name].brake_factor * p.drive_limit(name)

    def set_runtime_phase(self, phase: int | None):
        """The runtime's cycle phase (Command frame, field Phase; crane_phase_t), applied to the
        grab at the next cycle start.  Without a grab cycle it is only recorded."""
        self.runtime_phase = None if phase is None else int(phase)

    def payload_mass(self, t: float | None = None) -> tuple[float, float]:
        """(m, m') of the payload at time t (default: now)."""
        if self.grab is None:
            return self.p.mass, 0.0
        return self.grab.mass(self.t if t is None else t)

    def _capture_force(self, q, qd, l, ld, mdot):
        """Force on the payload of cargo entering from the pile at rest: -m' v_P (models.py)."""
        vx, vz = self.model.payload_velocity(q, qd, l, ld)
        return -mdot * vx, -mdot * vz

    def _update_capacity(self):
        for j, name in enumerate(self.force_drives):
            c = self._coulomb_level(j)
            if self.drive_logic[name].braking:
                c += self._brake_capacity(j)
            self.capacity[j] = c

    def _freeze_drives(self):
        """Snapshot what the ODE reads from the drive logic; it changes only in begin_cycle, and
        property look-ups per derivative evaluation were a large part of the plant's cost."""
        hl = self.drive_logic["hoist"]
        self._act_targets = tuple((0.0 if self.drive_logic[name].braking
                                   else self.drive_logic[name].saturated_command(), self.p.drives[name].tau)
                                  for name in self.force_drives)
        self._hoist = (hl.braking, hl.limit, hl.mode == 2, hl.speed, hl.command, self.p.hoist.kp,
                       self.p.rope_length_error, self.p.hoist.tau)
        self._bridge = self.machine == "bridge"
        self._viscous = self.p.friction.viscous

    def _hoist_v(self, l):
        """Unsaturated hoist speed command: mode 1 length loop + feed-forward, mode 2 speed."""
        hl = self.drive_logic["hoist"]
        if hl.mode == 2:
            return hl.speed
        return hl.speed + self.p.hoist.kp * (hl.command - (l - self.p.rope_length_error))

    def _solve(self, M, f):
        """q'' with the locked coordinates held (their rows dropped)."""
        if not any(self.locked):
            return _small_solve(M, f)
        n = self.n
        free = [i for i in range(n) if i >= self.k or not self.locked[i]]
        qdd = [0.0] * n
        for i, x in zip(free, _small_solve([[M[r][c] for c in free] for r in free], [f[r] for r in free])):
            qdd[i] = x
        return qdd

    def _accel(self, t, y, hold=False):
        """(q'', l'') and, with hold, also the generalised forces the locks supply (0 on free
        coordinates): only the stick/slip decision needs them, so the ODE does not pay for them."""
        n, k = self.n, self.k
        q, qd, l, ld = y[:n], y[n:2 * n], y[2 * n], y[2 * n + 1]
        # hoist: l'' = (sat(v_cmd) - l') / tau_h (v_cmd = 0 while it holds)
        braking, lim, speed_mode, speed, command, kp, rle, tau = self._hoist
        if braking:
            v_cmd = 0.0
        else:
            v = speed if speed_mode else speed + kp * (command - (l - rle))
            v_cmd = max(-lim, min(lim, v))
        ldd = (v_cmd - ld) / tau
        # generalised forces: drives, viscous trolley friction, kinetic Coulomb (+ brake) when sliding
        Q = y[2 * n + 2:] + [0.0] * (n - k)
        if self._bridge:
            Q[0] -= self._viscous * qd[0]
        locked, capacity, slip_dir = self.locked, self.capacity, self.slip_dir
        for j in range(k):
            if not locked[j]:
                Q[j] += -capacity[j] * slip_dir[j]
        if self.grab is None:
            M = self.model.mass_rows(q, l)
            f = self.model.force_list(q, qd, l, ld, ldd, Q, self.dist.wind.force(t))
        else:
            m, mdot = self.grab.mass(t)
            M = self.model.mass_rows(q, l, m)
            f = self.model.force_list(q, qd, l, ld, ldd, Q, self.dist.wind.force(t), m)
            if mdot > 0.0:
                fc = self.model.payload_force(q, l, *self._capture_force(q, qd, l, ld, mdot))
                f = [a + b for a, b in zip(f, fc)]
        qdd = self._solve(M, f)
        if not hold:
            return qdd, ldd
        return qdd, ldd, [sum(M[r][c] * qdd[c] for c in range(n)) - f[r] for r in range(n)]

    def _derivative(self, t, y):
        n = self.n
        qdd, ldd = self._accel(t, y)
        dy = y[n:2 * n] + qdd
        for j in range(self.k):
            if self.locked[j]:
                dy[j] = 0.0
                dy[n + j] = 0.0
        dy.append(y[2 * n + 1])
        dy.append(ldd)
        for i, (target, tau) in enumerate(self._act_targets):
            dy.append((target - y[2 * n + 2 + i]) / tau)
        return dy

    def derivative(self, t, y):
        """dy/dt with the current cycle's drive commands and the current stick/slip modes."""
        self._freeze_drives()
        return np.array(self._derivative(t, [float(v) for v in y]))

    def _decide_modes(self, t, y, h=0.0):
        """Stick/slip decision at a substep start (see module doc); h: the substep (0: no early stop)."""
        n = self.n
        early = {}          # coordinates tried as stuck because they would stop within the substep
        for j in range(self.k):
            if not self.locked[j]:
                v = y[n + j]
                if v != 0.0 and h > 0.0 and self.capacity[j] > 0.0:
                    mjj = self.model.mass_rows(y[:n], y[2 * n], None if self.grab is None
                                               else self.grab.mass(t)[0])[j][j]
                    if abs(v) * mjj <= self.capacity[j] * h:
                        early[j] = (v, mjj)
                        y[n + j] = 0.0
                        self.locked[j] = True
                        continue
                if v != 0.0:
                    self.slip_dir[j] = math.copysign(1.0, v)
                elif self.capacity[j] > 0.0:
                    self.locked[j] = True
        for _ in range(self.k + 1):
            if not any(self.locked):
                break
            _, _, hold = self._accel(t, y, hold=True)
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
            # keep the early stop only where the resistance left over from holding removes the
            # momentum within the substep; else it slides on as it was
            if not self.locked[j] or abs(v) * mjj > (self.capacity[j] - abs(self.hold[j])) * h:
                self.locked[j] = False
                y[n + j] = v
                self.slip_dir[j] = math.copysign(1.0, v)
        for j in range(self.k):
            if not self.locked[j]:
                self.hold[j] = 0.0

    def _after_substep(self, y):
        n = self.n
        for j in range(self.k):
            if not self.locked[j] and self.capacity[j] > 0.0:
                if y[n + j] * self.slip_dir[j] <= 0.0:
                    y[n + j] = 0.0
                    self.locked[j] = True

    # ------------------------------------------------------------------------------------------
    def begin_cycle(self, setpoints: Mapping[str, Setpoint | None], dt_ns: int):
        """Drive logic for the cycle that starts now (watchdog, faults, brakes)."""
        t = self.t
        n = self.n
        if self.grab is not None:
            self._grab_events(t, dt_ns)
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
            self.limit_active["hoist"] = abs(self._hoist_v(float(self.y[2 * n]))) > hl.limit
        else:
            self.limit_active["hoist"] = False
        self._update_capacity()
        self._freeze_drives()

    def _grab_events(self, t: float, dt_ns: int):
        q, l = self.y[:self.n].tolist(), float(self.y[2 * self.n])
        px = self.model.payload(q, l)[0]
        if self.grab.begin_cycle(t, (self.t_ns + dt_ns) * 1e-9, self.runtime_phase, px) == "settle":
            self.settle_at(*self.grab.dig_point)
        self._m_cycle = self.grab.mass(t)[0]

    def settle_at(self, dx: float, dz: float):
        """Payload at rest at O + (dx, dz), relative to the suspension point (which stays): rope
        angle and true rope length from the geometry, their rates 0 (grab.py: dig point)."""
        n = self.n
        q, l = self.y[:n].tolist(), float(self.y[2 * n])
        sx, sz = self.model.suspension(q, l)
        ex, ez = sx - dx, sz - dz
        l_new, psi = math.hypot(ex, ez), math.atan2(ex, ez)
        if l_new < 0.5 or abs(psi) > 1.0:
            raise ValueError(f"dig point ({dx}, {dz}) m: rope length {l_new:.3f} m (>= 0.5) / rope "
                             f"angle {psi:.3f} rad (|psi| <= 1.0) from the suspension point "
                             f"({sx:.3f}, {sz:.3f}) m")
        self.y[n - 1], self.y[2 * n - 1], self.y[2 * n], self.y[2 * n + 1] = psi, 0.0, l_new, 0.0

    def advance(self, dt_ns: int):
        """Integrate one cycle of dt_ns with the commands set by begin_cycle."""
        steps = self.p.substeps
        h_ns = dt_ns / steps
        h = h_ns * 1e-9
        t0 = self.t_ns
        self._freeze_drives()
        y = self.y.tolist()       # plain floats inside the cycle (see rk4_step); y stays an array
        for s in range(steps):
            ts = (t0 + s * h_ns) * 1e-9
            self._decide_modes(ts, y, h)
            y = rk4_step(self._derivative, ts, y, h)
            self._after_substep(y)
        self.y[:] = y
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
    def _true_sensor(self, name: str, y=None) -> float:
        q, qd, l, ld, act = self._unpack(self.y.tolist() if y is None else y)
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
        y = self.y.tolist()
        q, qd, l, ld, act = self._unpack(y)
        drives = {}
        for i, name in enumerate(self.force_drives):
            drives[name] = DriveFeedback(self.drive_logic[name].status(self.limit_active[name]),
                                         float(act[i]), float(qd[i]))
        drives["hoist"] = DriveFeedback(self.drive_logic["hoist"].status(self.limit_active["hoist"]),
                                        float(ld), float(ld))
        sensors = {nm: s.sample(self.t_ns, self._true_sensor(nm, y)) for nm, s in self.sensors.items()}
        if self.load_cell is not None:
            sensors["load_cell"] = self.load_cell.sample(self.t_ns, self.rope_force())
        return Feedback(self.cycle, self.t, drives, sensors)

    def _rope_force(self, y, qdd, ldd, m, mdot):
        """Rope tension [N] from the payload's balance along the rope (e_rope = (sin psi, cos psi)):
        m a_P = F e_rope + (0, -m g) + (F_w, 0) (+ the capture force while digging)."""
        q, qd, l, ld, _ = self._unpack(y)
        ax, az = self.model.payload_acceleration(q, qd, qdd, l, ld, ldd)
        fw, g, psi = self.dist.wind.force(self.t), self.p.crane.g, q[-1]
        if mdot > 0.0:
            fcx, fcz = self._capture_force(q, qd, l, ld, mdot)
            return (m * ax - fw - fcx) * math.sin(psi) + (m * (az + g) - fcz) * math.cos(psi)
        return m * ((ax - fw / m) * math.sin(psi) + (az + g) * math.cos(psi))

    def rope_force(self) -> float:
        """The true rope tension now [N] (what the load cell measures)."""
        y = self.y.tolist()
        qdd, ldd = self._accel(self.t, y)
        for j in range(self.k):
            if self.locked[j]:
                qdd[j] = 0.0
        return self._rope_force(y, qdd, ldd, *self.payload_mass())

    def true_state(self) -> dict[str, float]:
        """The true state at the current time, flat (one trace row)."""
        y = self.y.tolist()
        q, qd, l, ld, act = self._unpack(y)
        qdd, ldd = self._accel(self.t, y)
        for j in range(self.k):
            if self.locked[j]:
                qdd[j] = 0.0
        px, pz = self.model.payload(q, l)
        vx, vz = self.model.payload_velocity(q, qd, l, ld)
        ax, az = self.model.payload_acceleration(q, qd, qdd, l, ld, ldd)
        fw = self.dist.wind.force(self.t)
        m, mdot = self.payload_mass()
        rope_force = self._rope_force(y, qdd, ldd, m, mdot)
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
        if self.grab is None:
            row["energy"] = self.model.energy(q, qd, l, ld)
        else:
            row["energy"] = self.model.energy(q, qd, l, ld, m)
            row.update(payload_mass=m, payload_mass_rate=mdot, grab_state=self.grab.state,
                       cargo_discharged=self.grab.cargo_discharged,
                       runtime_phase=-1 if self.runtime_phase is None else self.runtime_phase)
        if self.load_cell is not None:
            fb = self.last_feedback
            row["load_cell"] = fb.sensors["load_cell"] if fb is not None else self.load_cell.hist[0][1]
        return row
