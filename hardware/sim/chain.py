"""Electrics, heat and mechanics of one simulated chain: straps, particles, thread.

A chain of N particles has N + 1 rungs (rung 0 the bracket), each with a DS2413
node. Particle p hangs between rung p (above) and rung p + 1 (below); its strap
pair sits between node X_p (rung p's lower half-bridge, PIOB) and node Y_p (rung
p+1's upper one, PIOA). The circuit (docs/hardware.md "The strap circuit", after
"Force-Guiding Particle Chains for Shape-Shifting Displays", Lasagni & Römer) is
modelled wire by wire from each DS2413's own latches, never from a host's flag:

- a half-bridge is a CMOS inverter whose gate is its PIO pin, pulled up to its rail
  (the bus behind the rung's 5.6 V zener): latch 1 (power-up) leaves the gate high,
  the N-MOSFET ties the node to ground (LOW); latch 0 pulls the gate low, the P-MOSFET
  ties it to the rail (``node_high``). In data mode the rail (5 V - 5.6 V) is below
  ground: no node is HIGH.
- diode D_L conducts X -> Y through the left strap, D_R Y -> X through the right one
  (``strap_side``): X HIGH and Y LOW heat L, X LOW and Y HIGH heat R, equal heat nothing.
  Idle is every latch 1, the power-up state.
- both paths are alike (P-MOSFET, one diode, the strap, N-MOSFET): a strap's current
  follows from its own resistance (planner.mechanics.electrics), given per strap.

Heat follows the profile's thermal model (planner.mechanics.thermal) with each strap's
actual current: a strap unlocks its hinge at h >= 1 and relocks once it cools below
``strap_relock_fraction``; ``heat_peak`` keeps each particle's highest heat since the
start. The fault ``reset-rung`` returns that rung's latches to 1 at the start of every
power phase, so it can cancel a fold fed from its nodes but never start one.

While the motor winds, every chain's thread shortens by the same length (one spool);
a chain shares it equally among the particles the thread pulls: each one short of its
counts whose strap is unlocked, or whose progress has passed its hinge's dead centre
(``dead_centre_fraction`` of its counts: from there the thread folds it whatever its
strap's heat). A particle counts as folded only when its progress reaches its full
counts. A folded particle's soft end stop takes up at most END_SLACK more, and only
when no other particle can fold. With ``mechanics`` the chain also needs the thread
force its folders' swing takes (``sim.mechanics``): a strap cannot unlock an edge
beyond its limit, so such a fold takes up nothing. When a chain has nothing left to
take up, its thread is taut and the spool stalls for every chain.
"""

from __future__ import annotations

import math

import numpy as np

from chainfold.hardware.sim.bus import Ds2413Node
from chainfold.hardware.sim.mechanics import ChainMechanics
from chainfold.planner.mechanics.electrics import strap_current_ma
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.mechanics.thermal import heat_after, steady_heat

__all__ = ["Clock", "SimChain", "node_high", "strap_side", "SIDES", "END_SLACK"]

#: The two straps of a particle, in the column order of every (particles, 2) array.
SIDES = ("L", "R")
#: Counts beyond the nominal counts a folded particle still takes up (its soft end stop).
END_SLACK = 1.0
#: Heat fraction below which an unpowered strap counts as cold (saves the model's steps).
COLD = 1e-4
EPS = 1e-9


class Clock:
    """Simulated time (ms) that several chains share (``Spool``): one addition a step."""

    def __init__(self) -> None:
        self.now = 0.0


def node_high(pio_latch: int, powered: bool) -> bool:
    """Whether a half-bridge's node sits at its rail: PIO latch 0 (the pin pulled low,
    the P-MOSFET on) on a powered bus. Latch 1, or the data mode's rail below ground: LOW."""
    return powered and pio_latch == 0


def strap_side(x_high: bool, y_high: bool) -> str | None:
    """The strap the sign of X - Y drives through its diode: 'L' (X -> Y), 'R' (Y -> X),
    or None when the nodes are equal."""
    if x_high == y_high:
        return None
    return "L" if x_high else "R"


class SimChain:
    """Ground truth of one chain; ``nodes`` are its rungs top to bottom.

    ``strap_ma``: (N, 2) current of each strap (left, right) while it heats (default:
    the profile's nominal strap at its bus voltage). ``resets``: rungs of the
    reset-rung fault. Public state: ``states`` ('S', 'L', 'R' per particle: folded
    only at its full counts), ``progress`` (N,) counts of thread each took up, ``heat``
    (N, 2) each strap's heat fraction, ``unlocked`` (N, 2), ``heat_peak`` (N,) each
    particle's highest heat so far, ``heat_side`` (N,) the side each particle folds to
    ('' while no strap has unlocked it).
    """

    def __init__(
        self,
        nodes: list[Ds2413Node],
        counts_per_particle,
        profile: HardwareProfile,
        strap_ma=None,
        stuck: frozenset[int] = frozenset(),
        mechanics: ChainMechanics | None = None,
        partial_unfold: bool = False,
        resets: frozenset[int] = frozenset(),
    ) -> None:
        self.nodes = nodes
        self.count = len(nodes) - 1
        self.profile = profile
        # counts each particle takes: a number, or (N,) per particle (encoder scatter)
        self.cpp = np.broadcast_to(np.asarray(counts_per_particle, dtype=float), (self.count,))
        self.dead_centre = profile.dead_centre_fraction * self.cpp
        if strap_ma is None:
            strap_ma = strap_current_ma(profile)
        self.strap_ma = np.broadcast_to(np.asarray(strap_ma, dtype=float), (self.count, 2))
        self.states = ["S"] * self.count
        self.progress = np.zeros(self.count)  # thread taken up by each particle, counts
        # The heat model runs lazily, strap by strap: each strap's heat _h_ref holds at
        # time _t_ref with a current that has not changed since, so only the straps
        # whose current changes are brought forward at a phase switch; a read brings
        # every strap to now in one exact step (heat_after is exact for any step).
        self.clock = Clock()  # this chain's time; a Spool shares one among its chains
        self._h_ref = np.zeros((self.count, 2))
        self._t_ref = np.zeros((self.count, 2))
        self._heat = np.zeros((self.count, 2))
        self._unlocked = np.zeros((self.count, 2), dtype=bool)
        self._heat_peak = np.zeros(self.count)
        self._heat_side = np.full(self.count, "", dtype="<U1")
        self._read_at = -1.0  # the time _heat and _unlocked were last brought to
        self.powered = False
        self._flowing = np.zeros((self.count, 2))  # mA through each strap in this phase
        self._flows: list[tuple[int, int]] = []  # the straps with current in this phase
        self._drawn = 0.0  # their current, mA
        self._rung_of = {id(node): i for i, node in enumerate(nodes)}
        self._steady_per_ma2 = float(steady_heat(profile, 1.0))  # h_inf per mA squared
        self._hot: set = set()  # nodes with a latch 0 (only their particles can heat)
        for node in nodes:
            node.watch = self._hot
            if node.pioa_latch == 0 or node.piob_latch == 0:
                self._hot.add(node)
        self._stuck = np.isin(np.arange(self.count), sorted(stuck))
        self._fold_order: list[int] = []  # particles in the order they took up thread
        self.mechanics = mechanics
        self.partial_unfold = partial_unfold and mechanics is not None
        self._tables: dict[tuple, np.ndarray] = {}
        self._resets = sorted(resets)

    # -- the circuit ----------------------------------------------------------------------
    def heating(self, powered: bool = True) -> dict[int, str]:
        """Particle -> the strap ('L' or 'R') its nodes drive from the rungs' latches now,
        on a powered bus (``powered`` False: data mode, nothing); idle particles left out."""
        out = {}
        if not powered:
            return out
        # a particle both of whose nodes are LOW (latch 1) heats nothing: only the
        # particles next to a node with a latch 0 are looked at
        rungs = sorted(self._rung_of[id(n)] for n in self._hot)
        for p in sorted({p for r in rungs for p in (r - 1, r) if 0 <= p < self.count}):
            x = node_high(self.nodes[p].piob_latch, powered)
            y = node_high(self.nodes[p + 1].pioa_latch, powered)
            side = strap_side(x, y)
            if side is not None:
                out[p] = side
        return out

    def currents_ma(self, powered: bool = True) -> np.ndarray:
        """(N, 2) current of each strap from the latches now (0 where it does not heat)."""
        out = np.zeros((self.count, 2))
        for p, side in self.heating(powered).items():
            k = SIDES.index(side)
            out[p, k] = self.strap_ma[p, k]
        return out

    def drawn_ma(self) -> float:
        """The chain's current now: every strap heating in this power phase (0 unpowered)."""
        return self._drawn if self.powered else 0.0

    def heat_for(self, dt_ms: float, powered: bool) -> None:
        """``dt_ms`` pass with the bus powered or in data mode. A power phase starts with
        the reset-rung fault's resets; its currents hold while it lasts (no 1-Wire
        traffic can reach a latch on a powered bus)."""
        if powered != self.powered:
            self._settle_flows()  # the heating straps' time so far, at the old currents
            if powered:
                for i in self._resets:
                    self.nodes[i].power_up()
                self._start_flows(self.currents_ma(True))
            else:
                self._flowing = np.zeros((self.count, 2))
            self.powered = powered
        self.clock.now += dt_ms

    def _evaluate(self, p: int, k: int) -> None:
        """Bring strap (p, k) to now: its heat, peak and unlock there, from its reference
        (heat monotonic at constant current: the peak is at an end, and it is unlocked
        iff h >= 1, or it was at its reference and h >= the relock fraction)."""
        # heat_after for one strap, in floats (the same formula, no arrays)
        now, profile = self.clock.now, self.profile
        h_inf = self._steady_per_ma2 * self._flowing.item(p, k) ** 2
        decay = math.exp((self._t_ref.item(p, k) - now) / profile.strap_tau_ms)
        h = h_inf + (self._h_ref.item(p, k) - h_inf) * decay
        was = self._unlocked.item(p, k)
        unlocked = (h >= 1.0 - EPS or (was and h >= profile.strap_relock_fraction)) and not (
            self._stuck.item(p)
        )
        if unlocked != was:
            self._unlocked[p, k] = unlocked
        self._h_ref[p, k] = h
        self._t_ref[p, k] = now
        if h > self._heat_peak.item(p):
            self._heat_peak[p] = h
        if (unlocked or self._unlocked.item(p, 1 - k)) and self.progress.item(p) <= EPS:
            self._heat[p, k] = h
            self._heat_side[p] = self._unlocked_side(p)

    def _start_flows(self, flowing: np.ndarray) -> None:
        """A power phase begins: the straps that will carry current are brought to now
        (they cooled until now), then carry ``flowing``."""
        flows = [(int(p), int(k)) for p, k in zip(*np.nonzero(flowing), strict=True)]
        for p, k in flows:
            self._evaluate(p, k)
        self._flowing, self._flows = flowing, flows
        self._drawn = float(sum(flowing[p, k] for p, k in flows))
        self._read_at = -1.0

    def _settle_flows(self) -> None:
        """A power phase ends: each strap that carried current is brought to now."""
        for p, k in self._flows:
            self._evaluate(p, k)
        self._flows = []
        self._read_at = -1.0

    def _apply_heat(self) -> None:
        """Every strap brought to now in one exact step (``heat_after``), as ``_evaluate``
        does for one."""
        if self._read_at == self.clock.now:
            return
        h = heat_after(self._h_ref, self._flowing, self.clock.now - self._t_ref, self.profile)
        relock = self.profile.strap_relock_fraction
        unlocked = (h >= 1.0 - EPS) | (self._unlocked & (h >= relock))
        unlocked[self._stuck] = False
        self._heat, self._unlocked = h, unlocked
        self._h_ref, self._t_ref = h.copy(), np.full_like(h, self.clock.now)
        np.maximum(self._heat_peak, h.max(axis=1), out=self._heat_peak)
        fresh = (self.progress <= EPS) & unlocked.any(axis=1)
        for p in np.flatnonzero(fresh):
            self._heat_side[p] = self._unlocked_side(p)
        self._read_at = self.clock.now

    @property
    def heat(self) -> np.ndarray:
        """(N, 2) each strap's heat fraction now (1.0 = unlocks)."""
        self._apply_heat()
        return self._heat

    @property
    def unlocked(self) -> np.ndarray:
        """(N, 2) which straps hold their hinge unlocked now."""
        self._apply_heat()
        return self._unlocked

    @property
    def heat_peak(self) -> np.ndarray:
        """(N,) each particle's highest strap heat since the start."""
        self._apply_heat()
        return self._heat_peak

    @property
    def heat_side(self) -> np.ndarray:
        """(N,) the side each particle folds to ('' while no strap has unlocked it)."""
        self._apply_heat()
        return self._heat_side

    def _unlocked_side(self, p: int) -> str:
        """The side of particle ``p``'s unlocked strap (the hotter one if both are)."""
        left, right = self._unlocked[p]
        if left and right:
            return SIDES[int(np.argmax(self._heat[p]))]
        return "L" if left else "R" if right else ""

    def _held_closed(self, p: int) -> bool:
        """With partial unfolding, a folded particle that neither gravity (with the tail)
        nor its rubber bands pull open stays folded when the thread is let out."""
        if not self.partial_unfold or self.states[p] == "S":
            return False
        return not self.mechanics.opens(self.states, p)

    # -- the thread -----------------------------------------------------------------------
    def _takers(self) -> list[int]:
        """The particles the thread pulls: every one short of its counts whose strap is
        unlocked or whose hinge is past dead centre (together); only when none is left,
        the lowest such one still in its soft end stop."""
        unlocked = self.unlocked.any(axis=1) & ~self._stuck
        past_dead_centre = (self.progress > EPS) & (self.progress >= self.dead_centre - EPS)
        pulled = unlocked | past_dead_centre
        folding = np.flatnonzero(pulled & (self.progress < self.cpp - EPS))
        if len(folding):
            return [int(p) for p in folding]
        slack = np.flatnonzero(pulled & (self.progress < self.cpp + END_SLACK))
        return [int(slack[-1])] if len(slack) else []

    def _loads(self):
        """(folders, each one's tension table, the shape's hold, each one's spool factor)
        of the particles folding now (None without mechanics or folders); cached per
        state (sim.mechanics)."""
        folding = [p for p in self._takers() if self.progress[p] < self.cpp[p]]
        if self.mechanics is None or not folding:
            return None
        before = tuple("S" if p in folding else s for p, s in enumerate(self.states))
        folders = {p: str(self.heat_side[p]) for p in folding}
        key = (before, tuple(sorted(folders.items())))
        if key not in self._tables:
            m = self.mechanics
            factors = np.array([m.spool_factor(before, p) for p in sorted(folders)])
            self._tables[key] = (m.folder_tables(before, folders), m.hold_n(before), factors)
        tables, hold, factors = self._tables[key]
        return sorted(folders), tables, hold, factors

    def tension_n(self) -> float:
        """The thread tension at the spool the folding particles need now (0 without
        mechanics): the hardest folder's need at its angle, at least the shape's hold,
        times the capstan friction of the folded particles above it."""
        loads = self._loads()
        if loads is None:
            return 0.0
        folders, tables, hold, factors = loads
        local = [
            max(self.mechanics.tension_at(row, self.progress[p] / self.cpp[p]), hold)
            for p, row in zip(folders, tables, strict=True)
        ]
        return float(max(np.array(local) * factors))

    def unlock_tension_n(self) -> float:
        """The thread tension on the straps of the particles starting to fold now (at
        0 degrees, not yet taken up any thread): their need there and the shape's hold,
        the largest (0: none starts, or no mechanics)."""
        loads = self._loads()
        if loads is None:
            return 0.0
        folders, tables, hold, _ = loads
        starting = [
            row[0] for p, row in zip(folders, tables, strict=True) if self.progress[p] <= EPS
        ]
        return max(max(starting), hold) if starting else 0.0

    def can_take_up(self) -> bool:
        """The thread can be taken up: a particle to pull, the straps of those starting
        unlock against the tension then (docs/mechanics.md "The verdict at unlock"), and
        the thread holds the tension its folders need at the spool."""
        if not self._takers():
            return False
        if self.mechanics is None:
            return True
        slack = 1 + 1e-9
        if self.unlock_tension_n() > self.mechanics.limit * slack:
            return False  # the edge stays locked
        return self.tension_n() <= self.mechanics.strength * slack

    def take_up(self, amount: float) -> bool:
        """Shorten the thread by ``amount`` counts, shared by the particles that take it;
        True when one of them reached its full counts (folded)."""
        takers = self._takers()
        folded = False
        for p in takers:
            if p not in self._fold_order:
                self._fold_order.append(p)
            share = amount / len(takers)
            self.progress[p] = min(self.progress[p] + share, self.cpp[p] + END_SLACK)
            if self.states[p] == "S" and self.progress[p] >= self.cpp[p] - EPS:
                self.states[p] = str(self.heat_side[p])
                folded = True
        return folded

    def release_to(self, consumed: float) -> bool:
        """Let the thread out until it holds ``consumed`` counts; True when a particle
        unfolded (a fold opens as soon as its thread holds less than its counts)."""
        changed = False
        excess = float(self.progress.sum()) - max(consumed, 0.0)
        while excess > EPS and self._fold_order:
            p = self._fold_order[-1]
            if self._held_closed(p):  # gravity keeps it folded: its thread just goes slack
                excess -= self.progress[p]
                self._let_go(p)
                continue
            give = min(excess, self.progress[p])
            self.progress[p] -= give
            excess -= give
            if self.states[p] != "S" and self.progress[p] < self.cpp[p] - EPS:
                self.states[p] = "S"
                changed = True
            if self.progress[p] <= EPS:
                self._let_go(p)
        return self._settle() or changed

    def _let_go(self, p: int) -> None:
        """Particle ``p``'s thread is all out: it starts afresh (its side from its strap)."""
        self.progress[p] = 0.0
        self._fold_order.pop()
        self._apply_heat()
        self._heat_side[p] = self._unlocked_side(p)

    def _settle(self) -> bool:
        """Folds left with a slack thread open once what holds them closed has opened:
        repeat until none changes. True when one opened."""
        if not self.partial_unfold:
            return False
        opened = False
        slack = [
            p for p in range(self.count) if self.states[p] != "S" and p not in self._fold_order
        ]
        while True:
            now = [p for p in slack if self.states[p] != "S" and not self._held_closed(p)]
            if not now:
                return opened
            for p in now:
                self.states[p] = "S"
            opened = True
