"""The grab's cargo: discharge at the hopper, digging at the vessel (issue 15, plant side).

Off unless the scenario has a ``[grab]`` section (then ``Disturbances.grab`` is a ``GrabConfig``);
without it the payload mass is the constant ``PlantParams.mass`` and the plant is bit-identical to
the constant-mass plant.

Mass profile (one transfer of cargo, opening or closing, duration T, from m_a to m_b)::

    s(tau)  = tau / T - sin(2 pi tau / T) / (2 pi)          0 <= tau <= T   (0 before, 1 after)
    s'(tau) = (1 - cos(2 pi tau / T)) / T                   (raised-cosine flow rate)
    m(t)    = m_a + (m_b - m_a) s(t - t0),   m'(t) = (m_b - m_a) s'(t - t0)

s is monotone (s' >= 0), s(0) = 0, s(T) = 1, the flow rate s' is zero at both ends and so is its
derivative s'' = 2 pi sin(2 pi tau / T) / T^2: the mass, its rate and the rate's slope are
continuous, so the rope force has neither a step nor a kink (a bulk outflow through the opening
jaws starts and ends gradually; peak rate 2 (m_b - m_a) / T at mid-opening).

Physics of the discharge (the derivation is in ``models.py``): the cargo leaves the grab at the
grab's own velocity (it falls out of the opening jaws, no thrust on the grab).  Then the remaining
body obeys m(t) a = F (rope force + gravity + wind) with its instantaneous mass, i.e. the
equations of motion M(q, l; m(t)) q'' = f(q, q', l, l', l''; m(t)) with m evaluated at t and no
m' term.  Momentum: an element -dm leaving at v carries -dm v away, so
(m + dm)(v + dv) + (-dm) v = m v + F dt, i.e. m dv = F dt: the velocity of the remaining body is
continuous and the momentum of remaining body + outflow is conserved (changed by F only).  Energy:
dE/dt = drive power + m' (|v_P|^2 / 2 + g z_P), the outflow carries its kinetic and potential
energy away.

Digging (``[grab.dig]``): the grab closes on the cargo in the handover at the vessel (phase
WAIT_HANDOVER or HANDBACK with the grab empty and the payload within ``reach`` of O horizontally)
over ``closing_time`` with the same profile, to empty_mass + fill_k * rated_cargo, rated cargo =
crane.ini m - empty_mass.  The fills f_k (and the dig-point offsets) are drawn uniformly from their
ranges by a generator of their own, seeded by the scenario's seed (``dig_sequence``): the same
seed gives the same sequence, and the sensors' noise does not depend on it.  Draw 0 is the first
transfer's fill (the run starts in the handover with the grab just closed); draw k the k-th dig.
The cargo enters from the pile, at rest: m a = F - m' v_P (an inelastic capture; zero while the
grab hangs at rest, as it does in the handover).

Dig point (``settle = true``): while digging the grab rests on the cargo and the rope is slack, so
the pendulum has no state of its own; when the grab has closed it is lifted off from rest where it
dug.  The plant therefore re-initialises the pendulum when the closing ends: payload at rest
(relative to the suspension point, the crane is held in the handover) at the dig point
O + (dx_k, dz_k): rope angle and true rope length from the geometry, their rates zero.  The crane
coordinates are not touched.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# Runtime cycle phases as the Command frame's Phase field carries them
# (runtime/include/craneruntime/program.h, crane_phase_t).
PHASE_WAIT_HANDOVER = 0
PHASE_DISCHARGE = 2
PHASE_HANDBACK = 4

FULL, OPENING, EMPTY, CLOSING = 0, 1, 2, 3    # grab states (trace column grab_state)
STATE_NAMES = ("FULL", "OPENING", "EMPTY", "CLOSING")


def transfer_fraction(tau: float, T: float) -> tuple[float, float]:
    """(s, s') of the smooth cargo transfer at tau after its start (see the module doc)."""
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= T:
        return 1.0, 0.0
    w = 2.0 * math.pi / T
    return tau / T - math.sin(w * tau) / (2.0 * math.pi), (1.0 - math.cos(w * tau)) / T


@dataclass(frozen=True)
class DigConfig:
    fill_min: float = 0.7          # fill of the rated cargo, lower end of the uniform draw [-]
    fill_max: float = 1.1          # upper end [-]
    closing_time: float = 3.0      # [s]
    at: tuple[float, ...] = ()     # scheduled dig times (plant-only tests) [s]
    reach: float = 2.0             # phase-driven dig only within this horizontal distance of O [m]
    settle: bool = False           # re-initialise the pendulum at rest at the dig point
    x_min: float = 0.0             # dig-point offset envelope relative to O [m]
    x_max: float = 0.0
    z_min: float = 0.0
    z_max: float = 0.0


@dataclass(frozen=True)
class GrabConfig:
    empty_mass: float              # grab without cargo [kg] (runtime.ini [cycle] empty_grab_mass)
    opening_time: float = 3.0      # [s]
    discharge_at: tuple[float, ...] = ()   # scheduled discharge times (plant-only tests) [s]
    dig: DigConfig | None = None


def dig_draws(seed: int, dig: DigConfig):
    """The (fill, dx, dz) of every dig of a run with this seed, in order: three uniform draws per
    dig from a generator of the grab's own ([seed, 0x6AB] seed sequence)."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x6AB])))
    while True:
        f, x, z = (float(v) for v in rng.random(3))
        yield (dig.fill_min + (dig.fill_max - dig.fill_min) * f, dig.x_min + (dig.x_max - dig.x_min) * x,
               dig.z_min + (dig.z_max - dig.z_min) * z)


def dig_sequence(seed: int, dig: DigConfig, n: int) -> list[tuple[float, float, float]]:
    """The first n draws of ``dig_draws`` (draw 0: the first transfer's fill)."""
    draws = dig_draws(seed, dig)
    return [next(draws) for _ in range(n)]


def _due(times: list, t: float, t_next: float):
    """Pop the scheduled times before t_next; the first of them (not before t), or None."""
    first = None
    while times and times[0] < t_next:
        v = max(times.pop(0), t)
        first = v if first is None else first
    return first


@dataclass
class Transfer:
    """One opening or closing: m(t) from m_a to m_b over [t0, t0 + T]."""
    t0: float
    T: float
    m_a: float
    m_b: float

    def mass(self, t: float) -> tuple[float, float]:
        s, sd = transfer_fraction(t - self.t0, self.T)
        if s >= 1.0:
            return self.m_b, 0.0
        return self.m_a + (self.m_b - self.m_a) * s, (self.m_b - self.m_a) * sd


@dataclass
class GrabCycle:
    """The grab's state over a run: mass as a function of time, the events that change it."""
    cfg: GrabConfig
    rated_cargo: float
    mass0: float
    seed: int
    state: int = FULL
    transfer: Transfer | None = None
    digs: int = 0                  # draws used (draw 0: the initial fill)
    dig_point: tuple[float, float] | None = None   # pending settle target (dx, dz)
    cargo_discharged: float = 0.0  # total cargo that left the grab [kg]
    fills: list = field(default_factory=list)      # (t, fill, mass) of every closing, for reports
    _draws: object = None
    _pending_discharge: list = field(default_factory=list)
    _pending_dig: list = field(default_factory=list)

    @classmethod
    def create(cls, cfg: GrabConfig, plan_mass: float, mass: float, seed: int) -> "GrabCycle":
        """plan_mass: crane.ini m (rated grab + cargo); mass: the payload mass without a dig."""
        g = cls(cfg, plan_mass - cfg.empty_mass, mass, seed)
        g._pending_discharge = sorted(cfg.discharge_at)
        if cfg.dig is not None:
            g._draws = dig_draws(seed, cfg.dig)
            g._pending_dig = sorted(cfg.dig.at)
            fill, _, _ = g._draw()
            g.mass0 = cfg.empty_mass + fill * g.rated_cargo
            g.fills.append((0.0, fill, g.mass0))
        g.state = FULL if g.mass0 > cfg.empty_mass else EMPTY
        return g

    def _draw(self):
        self.digs += 1
        return next(self._draws)

    def mass(self, t: float) -> tuple[float, float]:
        """(m, m') at time t (inside the current cycle)."""
        if self.transfer is None:
            return self.mass0, 0.0
        return self.transfer.mass(t)

    def begin_cycle(self, t: float, t_next: float, phase: int | None, payload_x: float):
        """Events of the cycle [t, t_next): the end of a running transfer, then a new one.
        Returns "settle" when a closing has just ended and the pendulum is to be re-initialised."""
        out = None
        tr = self.transfer
        if tr is not None and t >= tr.t0 + tr.T:
            self.mass0, self.transfer = tr.m_b, None
            if self.state == OPENING:
                self.state = EMPTY
            else:
                self.state = FULL
                if self.dig_point is not None:
                    out = "settle"
        if self.transfer is not None:
            return out
        # scheduled times falling in this cycle are used up whatever the state (a time at which the
        # grab cannot open / close is dropped, not deferred); the phase wins over the schedule
        opens = _due(self._pending_discharge, t, t_next)
        closes = _due(self._pending_dig, t, t_next)
        if self.state == FULL:
            if phase == PHASE_DISCHARGE:
                self._open(t)
            elif opens is not None:
                self._open(opens)
        elif self.state == EMPTY and self.cfg.dig is not None:
            if phase in (PHASE_WAIT_HANDOVER, PHASE_HANDBACK) and abs(payload_x) <= self.cfg.dig.reach:
                self._close(t)
            elif closes is not None:
                self._close(closes)
        return out

    def _open(self, t0: float):
        m_b = self.cfg.empty_mass
        self.cargo_discharged += self.mass0 - m_b
        self.transfer = Transfer(t0, self.cfg.opening_time, self.mass0, m_b)
        self.state = OPENING

    def _close(self, t0: float):
        fill, dx, dz = self._draw()
        m_b = self.cfg.empty_mass + fill * self.rated_cargo
        self.transfer = Transfer(t0, self.cfg.dig.closing_time, self.mass0, m_b)
        self.state = CLOSING
        self.dig_point = (dx, dz) if self.cfg.dig.settle else None
        self.fills.append((t0, fill, m_b))
