"""Motor, spool, encoder and bus power of the virtual chain: the one mechanics driver.

Both controllers move the world through a ``Spool``: the Python virtual controller
(hardware/sim/device.py) from its commands (``set_power``, ``set_drive``, ``advance``),
the firmware
in simavr (hardware/sim/cosim.py) from its pins (``step``). The rules
(docs/hardware.md): the straps heat while their bus carries power and their nodes
drive them (hardware/sim/chain.py); the motor winds at ``duty`` of its nominal speed
(counts_per_particle per t_motor_nominal_ms) and only when every chain can take up
thread (one spool) and their tensions together stay within the motor's pull at the
spool (the motor's state is the Spool's alone: its driver input ``drive``/``duty``, set
by the Python controller's commands or the firmware's pins); it unwinds at the
unfolding speed until every thread is out, where the end-stop switch closes; the
encoder misses ``encoder-slip`` cycles at the start of every winding run.
``current_ma`` is each bus's current sense, for both controllers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from chainfold.hardware.protocol import BusMode, MotorMode
from chainfold.hardware.sim.chain import Clock, SimChain
from chainfold.hardware.sim.config import SimConfig
from chainfold.planner.mechanics.profile import THREADS_PER_CHAIN

__all__ = ["Spool", "powered_from_pins"]

EPS = 1e-9


def powered_from_pins(pins: int, buses: int) -> list[bool]:
    """Per bus j whether the commutator's outputs ``pins`` (bit k = output k) power it:
    bit 2j is bus j's power switch (bit 2j+1, its data-line disconnect, carries no power)."""
    return [bool(pins >> (2 * j) & 1) for j in range(buses)]


class Spool:
    """Ground truth of the motor side and the buses' power; ``chains`` one per bus.

    Public state: ``thread`` (counts of thread wound), ``encoder`` (cycles the encoder
    registered, relative: the firmware zeroes it at the end stop, the Python
    controller calls ``zero_encoder``), ``motor`` (MotorMode), ``powered`` (per bus).
    """

    def __init__(self, config: SimConfig, chains: list[SimChain]) -> None:
        self.config = config
        self.chains = chains
        self.clock = Clock()
        for chain in chains:
            self.clock.now = max(self.clock.now, chain.clock.now)
            chain.clock = self.clock
        profile = config.profile
        self.rate = profile.counts_per_particle / profile.t_motor_nominal_ms  # counts/ms at 100 %
        per_particle = profile.t_unfold_ms / profile.unfold_particles
        self.unwind_rate = profile.counts_per_particle / per_particle
        self.thread = 0.0
        self.encoder = 0.0
        self.motor = MotorMode.OFF  # what the motor does (off while the duty is 0)
        self.drive = MotorMode.OFF  # the motor driver's input: direction ...
        self.duty = 0.0  # ... and duty (0..1 of the nominal speed)
        self.powered = [False] * len(chains)
        self.slip_left = 0.0  # encoder cycles still to miss in this winding run
        self._current_rng = np.random.default_rng([config.seed, 2])

    @property
    def bus(self) -> BusMode:
        """Power while any bus carries it, else data."""
        return BusMode.POWER if any(self.powered) else BusMode.DATA

    def set_power(self, powered: Sequence[bool]) -> None:
        """The commutator: bus j carries power iff ``powered[j]`` (from now on)."""
        self.powered = [bool(p) for p in powered]
        for chain, on in zip(self.chains, self.powered, strict=True):
            chain.heat_for(0.0, on)

    def set_drive(self, mode: MotorMode, duty: float = 0.0) -> bool:
        """The motor driver's input from now on: ``mode`` at ``duty`` (0..1); a new winding
        run starts its encoder slip at once. True when a particle changed."""
        self.drive, self.duty = mode, duty
        return self.advance(0.0)

    def advance(self, dt_ms: float) -> bool:
        """Let ``dt_ms`` pass with the motor as driven (``set_drive``); the straps heat as
        the buses' power says. True when a particle changed."""
        self.clock.now += dt_ms  # every chain's clock; the power does not change here
        duty, mode = self.duty, self.drive
        if duty <= 0:
            mode = MotorMode.OFF
        if mode is MotorMode.FOLD and self.motor is not MotorMode.FOLD:
            self.slip_left = float(self.config.faults.encoder_slip)  # a new winding run
        self.motor = mode
        if mode is MotorMode.FOLD:
            return self._wind(self.rate * duty * dt_ms)
        if mode is MotorMode.RELEASE:
            return self._unwind(self.unwind_rate * duty * dt_ms)
        return False

    def step(self, dt_ms: float, duty: float, winding: bool, pins: int) -> bool:
        """The firmware's slice: the commutator outputs ``pins`` (``powered_from_pins``),
        the motor at ``duty`` (0..1) winding or unwinding. True when a particle changed."""
        self.set_power(powered_from_pins(pins, len(self.chains)))
        self.drive, self.duty = (MotorMode.FOLD if winding else MotorMode.RELEASE), duty
        return self.advance(dt_ms)

    def can_wind(self) -> bool:
        """Every chain can take up thread and the motor can pull their tensions together
        (when the profile gives its torque limit and the chains their mechanics)."""
        if not all(chain.can_take_up() for chain in self.chains):
            return False
        limit = self.config.profile.motor_max_force_n
        if limit is None or not self.config.mechanics:
            return True
        load = THREADS_PER_CHAIN * sum(chain.tension_n() for chain in self.chains)
        return load <= limit * (1 + 1e-9)

    def _wind(self, amount: float) -> bool:
        if not self.can_wind():
            return False  # a taut thread: the spool stalls for every chain
        folded = [chain.take_up(amount) for chain in self.chains]
        self.thread += amount
        missed = min(self.slip_left, amount)
        self.slip_left -= missed
        self.encoder += amount - missed
        return any(folded)

    def _unwind(self, amount: float) -> bool:
        given = min(amount, self.thread)
        self.thread -= given
        self.encoder -= given
        if self.thread <= EPS:
            self.thread = 0.0
        return any([chain.release_to(self.thread) for chain in self.chains])

    def zero_encoder(self) -> None:
        """At the end stop the controller zeroes its count."""
        self.encoder = 0.0

    @property
    def end_stop(self) -> bool:
        """The end-stop switch: closed when every thread is out."""
        return self.thread <= EPS

    def encoder_steps(self) -> int:
        """The encoder's quadrature position (4 steps per cycle)."""
        return math.floor(self.encoder * 4 + EPS)

    def current_ma(self) -> list[float]:
        """Each bus's current sense: the straps heating on it (0 in data mode), plus
        |N(0, current_noise_ma)| noise."""
        noise = self._current_rng.normal(0.0, self.config.current_noise_ma, len(self.chains))
        pairs = zip(self.chains, noise, strict=True)
        return [chain.drawn_ma() + abs(float(n)) for chain, n in pairs]
