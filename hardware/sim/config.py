"""Settings of the virtual chain: size, seed, speed, faults and the physical constants."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from urllib.parse import parse_qs, urlsplit

import numpy as np

from chainfold.hardware.protocol import CURRENT_SAMPLE_MS, HOST_QUIET_MS
from chainfold.hardware.sim.faults import Faults, parse_faults
from chainfold.planner.errors import InputError
from chainfold.planner.mechanics.electrics import strap_current_ma
from chainfold.planner.mechanics.profile import HardwareProfile

__all__ = ["BusModel", "SimConfig", "config_from_url", "URL_SCHEME"]

#: pyserial URL scheme of the in-process virtual chain: chainfoldsim://?chains=2&particles=6
URL_SCHEME = "chainfoldsim"

MAX_CHAINS = 64
MAX_PARTICLES = 400


class BusModel(StrEnum):
    """How the virtual chain computes its 1-Wire buses; both show the same wire."""

    TRANSACTIONS = "transactions"  # hardware/sim/fast_bus.py: a phase and a range of ROMs
    BITS = "bits"  # hardware/sim/bus.py: every node's programme, slot by slot


@dataclass(frozen=True)
class SimConfig:
    """One virtual display. Times in ms of simulated time unless named ``_s`` (real seconds).

    ``speed`` is simulated ms per real ms; ``math.inf`` (the default, ``max``) runs
    without waiting, as fast as the host asks. ``bus_model``: the transaction-level
    1-Wire buses (default) or the bit-level ones. ``access``: the controller offers the
    ``OW_ACCESS`` extension (docs/protocol.md); False plays a controller without it.
    ``direct``: at speed max the in-process port hands the host's commands over as
    objects (hardware/sim/protocol_chainfoldsim.py); False sends bytes as a pty does.
    The physical constants come from ``profile`` (the seed paper's by default):
    reset times, t_config (charged per 1-Wire byte as t_config / 15: one switch
    is a reset pulse and the 14 bytes of a Match-ROM PIO write), the straps' current
    and thermal model, motor speed and counts. ``strap_spread``: every strap's
    resistance is drawn (with the seed) within the profile's tolerance instead of the
    nominal one. ``host_quiet_ms``: real ms without a host byte after which a powered
    bus or a running motor is cut (protocol 3).
    """

    chains: int = 1
    particles: int = 3
    seed: int = 0
    speed: float = math.inf
    faults: Faults = field(default_factory=Faults)
    profile: HardwareProfile = field(default_factory=HardwareProfile)
    edge_mm: float = 10.0  # the particles' edge l: a particle takes up l of thread
    mechanics: bool = True  # folds need their thread force within the straps' limit
    scatter_counts: float = 0.0  # +- counts by which each particle's count is scattered
    partial_unfold: bool = False  # released particles that gravity keeps closed stay folded
    strap_current_ma: float | None = None  # None: from the profile (planner.mechanics.electrics)
    strap_spread: bool = False  # each strap's resistance drawn within the profile's tolerance
    current_noise_ma: float = 3.0
    current_sample_ms: float = CURRENT_SAMPLE_MS
    switch_ms: float = 0.0
    stall_ms: float = 100.0
    keepalive_s: float = 0.05
    host_quiet_ms: float = float(HOST_QUIET_MS)
    bus_model: BusModel = BusModel.TRANSACTIONS
    access: bool = True
    direct: bool = True  # the in-process port hands commands over as objects (speed max)

    def __post_init__(self) -> None:
        if not (isinstance(self.chains, int) and 1 <= self.chains <= MAX_CHAINS):
            raise InputError(f"chains must be a whole number 1..{MAX_CHAINS}, got {self.chains!r}")
        if not (isinstance(self.particles, int) and 1 <= self.particles <= MAX_PARTICLES):
            raise InputError(
                f"particles must be a whole number 1..{MAX_PARTICLES}, got {self.particles!r}"
            )
        if not (self.edge_mm > 0 and math.isfinite(self.edge_mm)):
            raise InputError(f"edge must be a positive length in mm, got {self.edge_mm!r}")
        if not (0 <= self.scatter_counts < 1e6):
            raise InputError(f"scatter must be a count >= 0, got {self.scatter_counts!r}")
        if not (self.speed > 0 and not math.isnan(self.speed)):
            raise InputError(f"speed must be a positive number, got {self.speed!r}")
        for chain, index in self.faults.dead_nodes:
            if chain >= self.chains or index > self.particles:
                raise InputError(f"dead-node {chain}.{index} is not a rung of this display")
        for chain, index in self.faults.reset_rungs:
            if chain >= self.chains or index > self.particles:
                raise InputError(f"reset-rung {chain}.{index} is not a rung of this display")
        for chain, index in self.faults.stuck_straps:
            if chain >= self.chains or index >= self.particles:
                raise InputError(f"stuck-strap {chain}.{index} is not a particle of this display")

    @property
    def strap_ma(self) -> float:
        """Current of one heating strap of nominal resistance (either side: the same path,
        docs/hardware.md "The strap circuit"): the setting, or the profile's at its voltage."""
        if self.strap_current_ma is not None:
            return self.strap_current_ma
        return strap_current_ma(self.profile)

    def strap_currents_ma(self, chain: int) -> np.ndarray:
        """(particles, 2) current of each strap (left, right) of ``chain`` while it heats:
        ``strap_ma``, or with ``strap_spread`` from a resistance drawn uniformly within the
        profile's tolerance (the same for a seed and chain)."""
        shape = (self.particles, 2)
        if self.strap_current_ma is not None or not self.strap_spread:
            return np.full(shape, self.strap_ma)
        profile = self.profile
        tol = profile.strap_resistance_tolerance
        rng = np.random.default_rng([self.seed, 4, chain])
        ohms = profile.strap_resistance_ohm * rng.uniform(1 - tol, 1 + tol, shape)
        flat = [strap_current_ma(profile, profile.sma_voltage_v, float(r)) for r in ohms.flat]
        return np.reshape(flat, shape)

    @property
    def byte_ms(self) -> float:
        """Simulated time of one 1-Wire byte or plain reset pulse (t_config / 15)."""
        return self.profile.t_config_ms / 15.0


def _number(name: str, text: str, kind=float):
    try:
        return kind(text)
    except ValueError:
        raise InputError(f"{URL_SCHEME}:// option {name} must be a number, got {text!r}") from None


def config_from_url(url: str) -> tuple[SimConfig, str | None]:
    """A SimConfig and the optional state-file path from ``chainfoldsim://?key=value&...``.

    Keys: chains, particles, seed, speed (a number or ``max``, the default), fault
    (repeatable, KIND:VALUE), state (a state-file path), edge, profile, scatter,
    partial-unfold, strap-spread (1: every strap's resistance drawn within the
    tolerance), bus (``transactions`` or ``bits``), access (0: no ``OW_ACCESS``),
    direct (0: commands go through bytes in process too, as over a pty).
    """
    parts = urlsplit(url)
    if parts.scheme != URL_SCHEME:
        raise InputError(f"expected a {URL_SCHEME}:// URL, got {url!r}")
    options = parse_qs(parts.query, keep_blank_values=True)
    known = {"chains", "particles", "seed", "speed", "fault", "state", "edge", "profile"}
    known |= {"scatter", "partial-unfold", "strap-spread", "bus", "access", "direct"}
    unknown = sorted(set(options) - known)
    if unknown:
        names = ", ".join(unknown)
        raise InputError(
            f"unknown {URL_SCHEME}:// option(s) {names}; known: {', '.join(sorted(known))}"
        )
    values: dict = {}
    for key in ("chains", "particles", "seed"):
        if key in options:
            values[key] = _number(key, options[key][-1], int)
    if "profile" in options:
        from chainfold.planner.files import read_profile

        values["profile"] = read_profile(options["profile"][-1])
    if "partial-unfold" in options:
        values["partial_unfold"] = options["partial-unfold"][-1] not in ("0", "false", "no")
    if "strap-spread" in options:
        values["strap_spread"] = options["strap-spread"][-1] not in ("0", "false", "no")
    if "bus" in options:
        try:
            values["bus_model"] = BusModel(options["bus"][-1])
        except ValueError:
            models = ", ".join(m.value for m in BusModel)
            raise InputError(f"{URL_SCHEME}:// option bus is one of {models}") from None
    for key in ("access", "direct"):
        if key in options:
            values[key] = options[key][-1] not in ("0", "false", "no")
    if "scatter" in options:
        values["scatter_counts"] = _number("scatter", options["scatter"][-1])
    if "edge" in options:
        values["edge_mm"] = _number("edge", options["edge"][-1])
    if "speed" in options:
        text = options["speed"][-1]
        values["speed"] = math.inf if text == "max" else _number("speed", text)
    values["faults"] = parse_faults(options.get("fault", []))
    state = options["state"][-1] if "state" in options else None
    return SimConfig(**values), state
