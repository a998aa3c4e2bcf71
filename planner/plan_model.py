"""The data of a fold plan: display settings, chains, particles and schedule.

Thin frozen holders; the computation lives in functions elsewhere in planner/.
Lengths in mm, masses in g (docs/frames.md "The display frame"). Reading and writing
these as the plan file (JSON) lives in ``planner.files``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

import numpy as np

from chainfold.planner import limits, ranges
from chainfold.planner import tolerances as tol
from chainfold.planner.errors import InputError
from chainfold.planner.plan_figures import ChainFidelity, PlanFit, Relief


class Fold(StrEnum):
    """A particle's state: folded to the left or right, or straight (docs/planning.md)."""

    L = "L"
    R = "R"
    S = "S"


class Role(StrEnum):
    """What a particle is for (docs/plan-file.md "Roles")."""

    CURVE = "curve"
    TAIL = "tail"
    SPARE = "spare"


class ChainStatus(StrEnum):
    """Whether a chain's curve fits its N particles."""

    OK = "ok"
    OVERFLOW = "overflow"


FOLDS = tuple(f.value for f in Fold)
ROLES = tuple(r.value for r in Role)
STATUSES = tuple(s.value for s in ChainStatus)

#: Lattice cells a straight descent crosses per l: two cells per row of height l*sqrt(3)/2.
CELLS_PER_DESCENT = 4 / np.sqrt(3)


@dataclass(frozen=True)
class DisplaySettings:
    """The physical display: C chains at a pitch, N particles of edge l each.

    ``standoff`` None means the default s = l/2 (docs/frames.md "The display frame").
    """

    chains: int = 24
    pitch: float = 20.0
    edge_length: float = 10.0
    particles_per_chain: int = 160
    height: float = 300.0
    standoff: float | None = None
    particle_mass_g: float = 4.5

    def __post_init__(self) -> None:
        if not (isinstance(self.chains, int | np.integer) and self.chains >= 1):
            raise InputError(f"chains must be a whole number >= 1, got {self.chains!r}")
        if not (
            isinstance(self.particles_per_chain, int | np.integer) and self.particles_per_chain >= 1
        ):
            raise InputError(
                f"particles per chain must be a whole number >= 1, got {self.particles_per_chain!r}"
            )
        # physical ranges first (planner/ranges.py), then the work they cause (limits)
        ranges.PITCH.check(self.pitch)
        ranges.EDGE_LENGTH.check(self.edge_length)
        ranges.HEIGHT.check(self.height)
        ranges.PARTICLE_MASS.check(self.particle_mass_g)
        if self.standoff is not None:
            ranges.STANDOFF.check(self.standoff)
        self._check_cost()

    def _check_cost(self) -> None:
        """Refuse a display whose planning would exceed a limit (docs/limits.md)."""
        c, n = int(self.chains), int(self.particles_per_chain)
        for name in ("pitch", "edge_length", "height", "standoff"):
            value = getattr(self, name)
            if value is not None:
                limits.COORDINATE.check(value, name.replace("_", " "), verb="is")
        limits.COORDINATE.check(c * self.pitch, "the display's width C x pitch", verb="is")
        limits.CHAINS.check(c, "the display")
        limits.PARTICLES.check(n, "each chain")
        limits.DISPLAY_PARTICLES.check(c * n, f"{c} chains x {n} particles")
        cells = self.cells_per_chain()
        shape = f"a chain {self.height:g} mm high with edge length {self.edge_length:g} mm"
        limits.CURVE_CELLS.check(cells, shape)
        limits.DISPLAY_CELLS.check(cells * c, f"{c} chains, each {shape},")

    def cells_per_chain(self) -> float:
        """Lattice cells the walk crosses for a chain going straight down the height H and
        on for its extension (docs/limits.md; the least any chain of this display costs)."""
        return float(self.height / self.edge_length * CELLS_PER_DESCENT) + self.extension_cells()

    def extension_cells(self) -> float:
        """Lattice cells of the straight extension every chain's curve is planned with
        (docs/plan-file.md "Roles"): (N + 2) * EXTENSION_PER_PARTICLE * l straight down."""
        return float(
            (self.particles_per_chain + 2) * tol.EXTENSION_PER_PARTICLE * CELLS_PER_DESCENT
        )

    @property
    def bracket_standoff(self) -> float:
        """s in mm: the explicit standoff, or l/2."""
        return self.edge_length / 2 if self.standoff is None else float(self.standoff)

    @property
    def start_point(self) -> np.ndarray:
        """S0 = (s + l/2, 0), where every chain's curve starts, (2,) float in (u, v)."""
        return np.array([self.bracket_standoff + self.edge_length / 2, 0.0])

    @property
    def width(self) -> float:
        """Width of the display along X in mm: C * pitch."""
        return self.chains * self.pitch

    def chain_x(self) -> np.ndarray:
        """x_j = (j - (C-1)/2) * pitch for every chain, (C,) float."""
        return (np.arange(self.chains) - (self.chains - 1) / 2) * self.pitch

    def with_(self, **changes) -> DisplaySettings:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


@dataclass(frozen=True)
class SourceInfo:
    """Where a display plan came from: the model file and how it was placed."""

    name: str
    sha256: str
    transform: np.ndarray  # (4, 4) float, model file units -> display frame mm
    extra: dict = field(default_factory=dict)  # more keys written under "source"


@dataclass(frozen=True)
class ChainPlan:
    """One chain's plan: its target curve and its particles, top to bottom.

    ``vertices[k]`` is (3, 2) for 'L'/'R' and (4, 2) for 'S', in the order of
    docs/plan-file.md. ``curve_particles`` is K_j (docs/plan-file.md "Roles"); for a single
    planned curve it equals len(folds). ``fidelity`` holds the chain's fidelity figures
    (planner.plan_figures.ChainFidelity, docs/plan-file.md "Fidelity"), or None when they
    were not measured.
    ``follows``: "section", or "seen_region" for a chain planned on its section with
    everything between it and the wall filled because its full outline overflows
    (docs/frames.md "Fit"); ``curve`` is then that region's curve and the curve miss
    is still the true section's.
    """

    index: int
    x: float
    status: str
    curve: np.ndarray  # (M, 2) float in (u, v)
    folds: tuple[str, ...]
    roles: tuple[str, ...]
    vertices: tuple[np.ndarray, ...]
    error_mm: float
    warnings: tuple[str, ...] = ()
    curve_particles: int | None = None
    fidelity: ChainFidelity | None = None
    follows: str = "section"  # or "seen_region": planned on what is seen from the front

    @property
    def fits(self) -> bool:
        """Whether the chain's curve fits its particles (status "ok"; it takes part in K*)."""
        return self.status == ChainStatus.OK

    @property
    def folded_count(self) -> int:
        """How many particles of this chain are folded ('L' or 'R')."""
        return sum(1 for f in self.folds if f != "S")


@dataclass(frozen=True)
class MotorRun:
    """One motor run: the (chain index, particle index) pairs it folds."""

    particles: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class DisplayPlan:
    """A whole plan file: edge length, display, chains, optional source and schedule.

    ``display`` is None for a plan of a single curve (``chainfold plan-curve``).
    ``fit``: how the model was scaled and what binds (written among the source's keys, so
    only with a ``source``); ``relief``: how far the display stands out from the wall
    (planner.plan_figures; None when not recorded: a plan of no model placed, an older
    file). ``extra`` holds the other top-level keys ("warnings", "planner", and keys this
    version does not interpret, written back unchanged).
    """

    edge_length: float
    chains: tuple[ChainPlan, ...]
    display: DisplaySettings | None = None
    source: SourceInfo | None = None
    schedule: tuple[MotorRun, ...] | None = None
    extra: dict = field(default_factory=dict)
    fit: PlanFit | None = None
    relief: Relief | None = None

    def __post_init__(self) -> None:
        if self.fit is not None and self.source is None:
            raise ValueError("a plan's fit is recorded with its source: the plan has none")

    @property
    def folded_per_chain(self) -> int:
        """K*: the particles every chain that fits folds (0 without chains)."""
        counts = [c.folded_count for c in self.chains if c.fits]
        return max(counts, default=0)

    def default_schedule(self) -> tuple[MotorRun, ...]:
        """The paper's order: run r folds particle K*-1-r of every ok chain."""
        k_star = self.folded_per_chain
        ok = [c.index for c in self.chains if c.fits]
        return tuple(MotorRun(tuple((j, k_star - 1 - r) for j in ok)) for r in range(k_star))

    def effective_schedule(self) -> tuple[MotorRun, ...]:
        """The plan's own schedule, or the default order without one."""
        return self.schedule if self.schedule is not None else self.default_schedule()
