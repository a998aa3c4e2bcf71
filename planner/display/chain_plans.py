"""Every chain of a display planned from its curve (docs/plan-file.md "Roles").

``plan_chains`` plans each curve extended straight down, counts its curve
particles K_j, folds K* = max K_j (over the chains that fit) in every chain with
roles curve / tail / spare, and marks chains with K_j > N as overflow.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely

from chainfold.planner import limits
from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_memo import MEMO
from chainfold.planner.display.fidelity import chain_fidelity, fidelity_warning
from chainfold.planner.display.strips import seen_region, strip_curve
from chainfold.planner.errors import InputError, PlanningError
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.lattice.walk import CurvePlan, curve_cells, plan_curve
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings, SourceInfo

__all__ = [
    "DEFAULT_PLANNER",
    "PLANNERS",
    "ChainCurve",
    "Progress",
    "chain_plan",
    "curve_particle_counts",
    "display_warnings",
    "parse_planner",
    "plan_chains",
    "report",
]

#: The planners (docs/planning.md): "paper" walks the chain's curve by the seed paper's
#: rule; "strip" walks the boundary of its region made plannable (planner.display.strips),
#: so features thinner than a particle show as strips instead of being erased.
PLANNERS = ("strip", "paper")
DEFAULT_PLANNER = "strip"

#: progress(fraction 0..1, stage): told how far a plan is, at least once per chain of
#: every stage that takes more than a few ms (sectioning, the budget search's probes,
#: the walks, the figures). It may raise to stop the plan there: that is how a stale
#: dry run is cancelled (planner.display.fix_check); nothing is cached half-made.
Progress = Callable[[float, str], None]

#: Share of the progress bar taken by slicing and by building the curves; planning takes the rest.
SLICE_END, CURVES_END = 0.15, 0.6


@dataclass(frozen=True)
class ChainCurve:
    """One chain's target curve (M, 2) float in (u, v), the warnings that came with it, and
    its region R (shapely Polygon: the wall-connected part the curve bounds; None for a
    curve that was edited or given, which has no region).

    ``section`` (M', 2) float: the chain's true section curve when ``curve`` and ``region``
    are its seen region's (the section with everything between it and the wall filled,
    fill relief), which the budget fit plans a chain on when its full outline overflows
    (docs/frames.md "Fit"); the chain's curve miss is then measured against ``section``.
    """

    index: int
    x: float
    curve: np.ndarray
    warnings: tuple[str, ...] = ()
    region: object = None
    section: np.ndarray | None = None


def plan_chains(
    curves: Sequence[ChainCurve | np.ndarray],
    settings: DisplaySettings,
    *,
    source: SourceInfo | None = None,
    extra: Mapping | None = None,
    progress: Progress | None = None,
    planner: str = DEFAULT_PLANNER,
) -> DisplayPlan:
    """Plan every chain's curve into a display plan (docs/plan-file.md "Roles").

    ``curves`` holds one ChainCurve or (M, 2) array per chain, in chain order.
    Re-planning from edited curves needs no slicing: pass the edited arrays.
    ``planner`` is one of PLANNERS; every chain's "curve" and figures stay its true curve's.
    """
    planner = parse_planner(planner)
    if len(curves) != settings.chains:
        raise InputError(
            f"a display of {settings.chains} chains needs as many curves, got {len(curves)}"
        )
    xs = settings.chain_x()
    items = [
        c if isinstance(c, ChainCurve) else ChainCurve(j, float(xs[j]), np.asarray(c, float))
        for j, c in enumerate(curves)
    ]
    _check_cost(items, settings)
    extended, seen = [], []
    share = (1 - CURVES_END) / (2 * len(items))  # each chain's walk, then its figures
    for j, item in enumerate(items):
        report(progress, CURVES_END + share * j, "planning")
        seen.append(_seen(item, settings.edge_length))
        extended.append(_extended_plan(item, settings, planner, seen[-1]))
    n = settings.particles_per_chain
    k_star = max((k for _, k, _ in extended if k <= n), default=0)
    chains = []
    for j, (item, (plan, k, notes), shown) in enumerate(zip(items, extended, seen, strict=True)):
        report(progress, CURVES_END + share * (len(items) + j), "planning")
        chains.append(_chain_plan(item, plan, k, k_star, settings, notes, shown))
    chains = tuple(chains)
    report(progress, 1.0, "done")
    notes = {"warnings": list(display_warnings(settings)), "planner": planner, **(extra or {})}
    return DisplayPlan(
        edge_length=settings.edge_length,
        chains=chains,
        display=settings,
        source=source,
        extra=notes,
    )


def curve_particle_counts(
    curves: Sequence[ChainCurve | np.ndarray],
    settings: DisplaySettings,
    planner: str = DEFAULT_PLANNER,
) -> list[int]:
    """K_j of every chain, as ``plan_chains`` counts them, without building the plan or
    its fidelity figures: what a search for the size at which every chain fits needs.
    The strip planner's gap-closed region is memoised as ``plan_chains`` memoises it, so
    a chain the search planned is not closed again when the plan is made."""
    planner = parse_planner(planner)
    xs = settings.chain_x()
    counts = []
    for j, c in enumerate(curves):
        item = c if isinstance(c, ChainCurve) else ChainCurve(j, float(xs[j]), np.asarray(c, float))
        seen = _seen(item, settings.edge_length) if planner != "paper" else None
        counts.append(_extended_plan(item, settings, planner, seen)[1])
    return counts


def display_warnings(settings: DisplaySettings) -> tuple[str, ...]:
    """Warnings about the display itself (not about one chain)."""
    s, l = settings.bracket_standoff, settings.edge_length
    if s < l / 2:
        return (
            Notice(
                "standoff",
                "standoff {s:g} mm is less than l/2 = {half:g} mm: "
                "particles of a straight descent reach behind the wall",
                s=s,
                half=l / 2,
            ),
        )
    return ()


def _check_cost(items: Sequence[ChainCurve], settings: DisplaySettings) -> None:
    """Refuse curves whose walks would exceed the cell limits (docs/limits.md), before any."""
    total = 0.0
    for item in items:
        cells = curve_cells(item.curve, settings.edge_length) + settings.extension_cells()
        limits.CURVE_CELLS.check(cells, f"chain {item.index}'s curve")
        total += cells
    limits.DISPLAY_CELLS.check(total, f"the {len(items)} chains' curves")


def parse_planner(value) -> str:
    """A planner's name from PLANNERS; another value gets an error naming the choices."""
    if value not in PLANNERS:
        raise InputError(f"unknown planner {value!r}; choose one of {', '.join(PLANNERS)}")
    return str(value)


class _Shapes:
    """The first ChainCurve met of every shape: its curve, region and section (by content).

    The per-chain work of ``plan_chains`` (the closed region, the walked curve, the walk,
    the figures) depends on a chain's shape and the display's settings alone, never on
    its index or x, so chains of the same shape share it: the chains beside a model (the
    wall curve alone) are planned once per display, and again not at all when a change of
    pitch moves them. Bounded: the least recently met shapes are forgotten first.
    """

    def __init__(self, size: int = 1024) -> None:
        self._first: OrderedDict[bytes, ChainCurve] = OrderedDict()
        self._met: OrderedDict[int, tuple[ChainCurve, ChainCurve]] = OrderedDict()
        self._size = size
        self._lock = threading.Lock()

    def of(self, item: ChainCurve) -> ChainCurve:
        """The first ChainCurve met with ``item``'s shape (``item`` itself when it is new)."""
        with self._lock:  # an item met before is not digested again
            met = self._met.get(id(item))
            if met is not None and met[0] is item:
                self._met.move_to_end(id(item))
                return met[1]
        key = _shape_key(item)
        with self._lock:
            first = self._first.setdefault(key, item)
            self._first.move_to_end(key)
            self._met[id(item)] = (item, first)
            for table in (self._first, self._met):
                while len(table) > self._size:
                    table.popitem(last=False)
            return first


def _shape_key(item: ChainCurve) -> bytes:
    """A digest of what a chain's planning depends on besides the settings: its curve,
    region and section, exactly (shapes and bytes)."""
    digest = hashlib.blake2b(digest_size=20)
    for array in (item.curve, item.section):
        if array is None:
            digest.update(b"-")
        else:
            array = np.ascontiguousarray(array, dtype=np.float64)
            digest.update(repr(array.shape).encode() + array.tobytes())
    digest.update(b"-" if item.region is None else shapely.to_wkb(item.region))
    return digest.digest()


_SHAPES = _Shapes()


def _seen(item: ChainCurve, edge_length: float):
    """The chain's region with its gaps closed (strips.seen_region), or None without one."""
    if item.region is None or item.region.is_empty:
        return None
    shape = _SHAPES.of(item)
    return MEMO.get(shape, ("seen", edge_length), lambda: seen_region(shape.region, edge_length))


def _planned_curve(item: ChainCurve, settings: DisplaySettings, planner: str, seen=None):
    """(the curve the planner walks, warnings): the true curve for "paper", the boundary
    of the plannable region for "strip" (the true curve, with a warning, if that fails)."""
    if planner == "paper":
        return item.curve, ()
    shape = _SHAPES.of(item)
    key = ("walked", planner, settings.edge_length, settings.height, settings.bracket_standoff)
    curve, error = MEMO.get(shape, key, lambda: _strip_curve(shape, settings, seen))
    if error is None:
        return curve, ()
    return curve, (
        Notice(
            "strip_fallback",
            "chain {chain}: the strip planner could not regularise its region "
            "({error}); planned by the paper's walk",
            chain=item.index,
            error=error,
        ),
    )


def _strip_curve(item: ChainCurve, settings: DisplaySettings, seen):
    """(the strip planner's curve, None), or (the true curve, why the strip planner failed)."""
    try:
        return strip_curve(item.curve, item.region, settings, seen), None
    except (ValueError, shapely.errors.GEOSException) as error:
        return item.curve, str(error)


def _extended_plan(
    item: ChainCurve, settings: DisplaySettings, planner: str, seen=None
) -> tuple[CurvePlan, int, tuple[str, ...]]:
    """The plan of the planner's curve extended straight down, K_j (its curve particles)
    and the planner's warnings."""
    l, n = settings.edge_length, settings.particles_per_chain
    curve = item.curve
    if curve.ndim != 2 or curve.shape[1] != 2 or len(curve) < 1:
        raise InputError(f"chain {item.index}: a curve is (M, 2) points, got shape {curve.shape}")
    curve, notes = _planned_curve(item, settings, planner, seen)
    key = ("extended", planner, l, settings.height, settings.bracket_standoff, n)
    try:
        plan, k = MEMO.get(_SHAPES.of(item), key, lambda: _walk_extended(curve, l, n))
    except PlanningError as error:
        raise PlanningError(f"chain {item.index}: {error}") from None
    return plan, k, notes


def _walk_extended(curve: np.ndarray, l: float, n: int) -> tuple[CurvePlan, int]:
    """(the plan of ``curve`` extended straight down far enough for n particles, K)."""
    length = (n + 2) * tol.EXTENSION_PER_PARTICLE * l
    for _ in range(4):
        points = np.vstack([curve, curve[-1] + (0.0, -length)])
        plan = plan_curve(points, l)
        end_param = len(plan.points) - 2  # E, the curve's last point, in the cleaned points
        entered = plan.entry_param[: len(plan.folds)]
        k = int(np.count_nonzero(entered < end_param - tol.CROSSING_MERGE))
        if len(plan.folds) >= max(n, k):
            return plan, k
        length *= 2
    raise PlanningError(f"the extended plan stays shorter than {n} particles")


def _chain_plan(
    item: ChainCurve,
    plan: CurvePlan,
    k: int,
    k_star: int,
    settings: DisplaySettings,
    notes: tuple[str, ...] = (),
    seen=None,
) -> ChainPlan:
    """ChainPlan of one chain of a display (``chain_plan``), its pose and figures shared by
    the chains of its shape (planner.display.chain_memo)."""
    shape = _SHAPES.of(item)
    return chain_plan(
        item,
        plan,
        k,
        k_star,
        settings.particles_per_chain,
        settings.start_point,
        notes=notes,
        seen=seen,
        cached=lambda key, make: MEMO.get(shape, key, make),
    )


#: cached(key, make) -> make()'s value, made once per key (``chain_plan``'s memo).
Cached = Callable[[tuple, Callable[[], object]], object]


def _afresh(key: tuple, make: Callable[[], object]) -> object:
    return make()


def chain_plan(
    item: ChainCurve,
    plan: CurvePlan,
    k: int,
    k_star: int,
    n: int,
    start,
    *,
    notes: tuple[str, ...] = (),
    seen=None,
    cached: Cached = _afresh,
) -> ChainPlan:
    """The ChainPlan of one chain: a display's (``plan_chains``) or one curve's
    (``chainfold plan-curve``, planner.display.single_chain).

    ``plan``: the walk of the chain's curve (extended straight down for a display), K_j =
    ``k`` of its particles on the curve, ``k_star`` = K* the particles every chain folds,
    ``n`` = N the chain's particles, ``start`` (2,) S0. K_j > N: "overflow", the first N
    particles all curve; else "ok", curve / tail / spare particles (docs/plan-file.md
    "Roles"). ``seen``: the chain's region with its gaps closed, if known. ``cached``: a
    memo for the pose and the figures (a display shares them by shape).

    The figures are measured against the true curve (``item.curve``; ``item.section`` for
    a chain planned on its seen region) over the curve particles (planner.display.
    fidelity). ``error_mm`` is their curve miss, the one error figure of every plan: the
    directed Hausdorff distance from the curve, sampled every ERROR_SAMPLE * l, to the
    curve particles, each sample measured exactly to the cells; it is what docs/plan-file.md
    "Fidelity" defines, and is measured once with the other figures.
    """
    l = plan.edge_length
    warnings = [*item.warnings, *notes]
    if k > n:
        status = "overflow"
        folds = tuple(plan.folds[:n])
        roles = ("curve",) * n
        covered = plan.cells[:n]
    else:
        status = "ok"
        folds = tuple(plan.folds[:k_star]) + ("S",) * (n - k_star)
        roles = ("curve",) * k + ("tail",) * (k_star - k) + ("spare",) * (n - k_star)
        covered = plan.cells[:k]
    vertices = cached(  # chains of one shape and fold count have one pose
        ("vertices", l, float(start[0]), float(start[1]), folds),
        lambda: tuple(forward(folds, l, start).contract_vertices()),
    )
    key = ("figures", l, tuple(plan.lattice.origin), covered.tobytes())
    figures = cached(
        key, lambda: chain_fidelity(item.curve, covered, plan.lattice, item.region, seen)
    )
    follows = "section"
    if item.section is not None:  # planned on its seen region: the miss of the true section
        follows = "seen_region"
        true = cached(
            key + ("section",), lambda: chain_fidelity(item.section, covered, plan.lattice)
        )
        figures = replace(figures, curve_miss_mm=true.curve_miss_mm, worst_point=true.worst_point)
    if status == "overflow":
        # the budget is why it misses: the overflow warning says by how much
        warnings.append(
            Notice(
                "overflow",
                "chain {chain}: overflow: its curve needs {k} particles, the chain has {n}"
                " (it misses its section by {mm:.1f} mm = {ls:.1f} l)",
                chain=item.index,
                k=k,
                n=n,
                mm=figures.worst_mm,
                ls=figures.worst_mm / l,
            )
        )
    elif (warning := fidelity_warning(item.index, figures, l)) is not None:
        warnings.append(warning)
    return ChainPlan(
        index=item.index,
        x=item.x,
        status=status,
        curve=item.curve,
        folds=folds,
        roles=roles,
        vertices=vertices,
        error_mm=figures.curve_miss_mm,
        warnings=tuple(warnings),
        curve_particles=k,
        fidelity=figures,
        follows=follows,
    )


def report(progress: Progress | None, fraction: float, message: str) -> None:
    """Tell ``progress`` (if any) how far the work is, clamped to 0..1."""
    if progress is not None:
        progress(float(min(max(fraction, 0.0), 1.0)), message)
