"""How far a planned display stands out from the wall: its visible relief (docs/planning.md
"Visible relief").

A flat model placed face-on (a cut-out, a plate) sections into the wall band alone: every
chain hangs straight and every miss is 0, so the fidelity figures read as perfect while
nothing of the model shows. The relief says it: the display's *front* is, for every
chain and every height of the display, the frontmost point of the chain's particles there
(the triangles' and squares' true outline at that height, not their corners), its depth
measured from the wall plane u = 0. A chain hanging straight has its front at s + l (the
bracket rung's far end), so a display stands out of the background of straight chains by
its front depth less s + l; under two particle edges of that, nothing a viewer would call
a relief shows, and a model given gets a warning (``relief_warning``).

>>> import numpy as np
>>> square = np.array([[5.0, 0], [15, 0], [15, -10], [5, -10]])  # a straight particle
>>> r = display_relief([[square]], height=10.0, edge_length=10.0, standoff=5.0)
>>> r.front_mm, r.typical_mm, r.stands_out_mm
(15.0, 15.0, 0.0)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from chainfold.planner.notices import Notice
from chainfold.planner.plan_figures import LOW_RELIEF_EDGES, Relief

__all__ = [
    "TYPICAL_PERCENTILE",
    "display_relief",
    "plan_relief",
    "relief_warning",
]

#: A model at most this deep for its smaller size across (as placed) is flat face-on.
FLAT = 0.1
#: The "typical" front depth: this percentile over the display's face (robust to a spike).
TYPICAL_PERCENTILE = 90.0
#: Heights sampled per particle edge (the front is exact at each sampled height).
_SAMPLES_PER_EDGE = 8


def _optional(value) -> float | None:
    return None if value is None else float(value)


def display_relief(
    particles: Sequence[Sequence[np.ndarray]],
    *,
    height: float,
    edge_length: float,
    standoff: float,
    model_mm: Sequence[float] | None = None,
    silhouette_mm: float | None = None,
    silhouette_placed_mm: float | None = None,
) -> Relief:
    """The relief of a display's particles.

    particles : per chain, its particles' vertices in (u, v) mm, each a (3, 2) or (4, 2)
        float array (a ChainPlan's ``vertices``; any role: spares hang below -H and count
        only where they reach the display's height);
    height : H; edge_length : l; standoff : s (the bracket's, mm);
    model_mm : (width, depth, height) of the model's placed bounding box, or None.

    No chains or no particles: the front is 0 (nothing stands out). A chain's front at a
    height it does not reach is left out of the percentile.
    """
    l = float(edge_length)
    count = max(int(np.ceil(float(height) / l * _SAMPLES_PER_EDGE)), 1)
    # mid-steps: never exactly on a lattice row, where two particles meet edge to edge
    heights = -float(height) * (np.arange(count) + 0.5) / count
    points, following, chain = _outlines(particles)
    fronts = _fronts(points, following, chain, len(particles), heights)
    values = fronts[np.isfinite(fronts)]
    # the largest u of an outline over a height range lies at a corner or at an end of it
    inside = (points[:, 1] <= 0.0) & (points[:, 1] >= -float(height))
    ends = np.concatenate([values, points[inside, 0]])
    front = float(ends.max()) if len(ends) else 0.0
    # (a display whose particles reach no sampled height: its corners are all there is)
    typical = float(np.percentile(values, TYPICAL_PERCENTILE)) if len(values) else front
    return Relief(
        front_mm=front,
        typical_mm=typical,
        straight_mm=float(standoff) + l,
        edge_mm=l,
        model_mm=None if model_mm is None else tuple(float(v) for v in model_mm),
        silhouette_mm=_optional(silhouette_mm),
        silhouette_placed_mm=_optional(silhouette_placed_mm),
    )


def _outlines(particles: Sequence[Sequence[np.ndarray]]):
    """(points (P, 2), following (P,) int, chain (P,) int): every particle's corners in one
    array, the index of the next corner around its outline, and its chain."""
    flat = [vertices for chain in particles for vertices in chain]
    if not flat:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    sizes = np.fromiter(map(len, flat), dtype=np.int64, count=len(flat))
    per_chain = np.fromiter(map(len, particles), dtype=np.int64, count=len(particles))
    points = np.concatenate(flat, axis=0).astype(np.float64, copy=False).reshape(-1, 2)
    starts = np.repeat(np.cumsum(sizes) - sizes, sizes)
    following = np.arange(len(points)) + 1
    ends = np.cumsum(sizes) - 1  # a polygon's last corner closes to its first
    following[ends] = starts[ends]
    corner_chain = np.repeat(np.repeat(np.arange(len(particles)), per_chain), sizes)
    return points, following, corner_chain


def _fronts(points, following, chain, chains: int, heights: np.ndarray) -> np.ndarray:
    """(chains, len(heights)) float: the largest u of each chain's particle outlines
    (``_outlines``) at each height, exact on the edges (-inf where a chain does not reach)."""
    best = np.full((chains, len(heights)), -np.inf)
    if len(points) == 0:
        return best
    a, b = points, points[following]
    low, high = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
    # heights run downwards in equal steps: the sample indices each edge spans
    step = heights[1] - heights[0] if len(heights) > 1 else -1.0
    first = np.clip(np.ceil((high - heights[0]) / step), 0, len(heights)).astype(np.int64)
    last = np.clip(np.floor((low - heights[0]) / step), -1, len(heights) - 1).astype(np.int64)
    spans = np.maximum(last - first + 1, 0)
    edge = np.repeat(np.arange(len(a)), spans)
    offset = np.arange(spans.sum()) - np.repeat(np.cumsum(spans) - spans, spans)
    index = np.repeat(first, spans) + offset
    v = heights[index]
    dv = b[edge, 1] - a[edge, 1]
    level = dv == 0  # a level edge lies on a row, never at a mid-step height
    t = np.where(level, 0.0, (v - a[edge, 1]) / np.where(level, 1.0, dv))
    u = a[edge, 0] + t * (b[edge, 0] - a[edge, 0])
    np.maximum.at(best, (chain[edge], index), u)
    return best


def plan_relief(
    plan,
    model_mm: Sequence[float] | None = None,
    silhouette_mm: float | None = None,
    silhouette_placed_mm: float | None = None,
) -> Relief | None:
    """The relief of a DisplayPlan's particles (None for a plan without a display: a single
    curve's plan)."""
    display = plan.display
    if display is None:
        return None
    return display_relief(
        [c.vertices for c in plan.chains],
        height=display.height,
        edge_length=plan.edge_length,
        standoff=display.bracket_standoff,
        model_mm=model_mm,
        silhouette_mm=silhouette_mm,
        silhouette_placed_mm=silhouette_placed_mm,
    )


def relief_warning(relief: Relief | None) -> Notice | None:
    """The low-relief warning for a display planned from a model (``relief.model_mm`` set)
    that stands out less than LOW_RELIEF_EDGES particle edges beyond a straight chain, with
    the fix; None otherwise."""
    if relief is None or relief.model_mm is None or not relief.low:
        return None
    l = relief.edge_mm
    depth = relief.model_mm[1]
    fields = dict(
        mm=relief.stands_out_mm,
        ls=relief.stands_out_mm / l,
        front=relief.front_mm,
        depth=depth,
        least=LOW_RELIEF_EDGES,
        suggest=_suggested_depth(relief),
    )
    if relief.silhouette_mm is not None:
        return Notice(
            "low_relief",
            "the display stands out only {mm:.1f} mm ({ls:.1f} l) beyond a straight chain, "
            "under {least:g} l: the silhouette relief is too shallow; raise its depth "
            "(--silhouette {suggest:g} or more)",
            silhouette=relief.silhouette_mm,
            flat=True,
            **fields,
        )
    width, _, height = relief.model_mm
    if depth > FLAT * min(width, height) and depth < relief.straight_mm + LOW_RELIEF_EDGES * l:
        return Notice(
            "low_relief",
            "the display stands out only {mm:.1f} mm ({ls:.1f} l) beyond a straight chain, "
            "under {least:g} l: the model is only {width:.3g} x {depth:.3g} x {height:.3g} mm "
            "as placed, too small for particles of {l:g} mm (check the display's height and "
            "the model's scale)",
            silhouette=None,
            flat=False,
            width=width,
            height=height,
            l=l,
            **fields,
        )
    if depth >= relief.straight_mm + LOW_RELIEF_EDGES * l:
        return Notice(
            "low_relief",
            "the display stands out only {mm:.1f} mm ({ls:.1f} l) beyond a straight chain, "
            "under {least:g} l, though the model is {depth:.1f} mm deep as placed: its deep "
            "parts miss the chains' planes or the display (check its offset and scale)",
            silhouette=None,
            flat=False,
            **fields,
        )
    return Notice(
        "low_relief",
        "the display stands out only {mm:.1f} mm ({ls:.1f} l) beyond a straight chain, "
        "under {least:g} l: the model is flat face-on ({depth:.1f} mm deep as placed); use a "
        "silhouette relief (--silhouette {suggest:g}, the app's Silhouette depth) or turn "
        "the model (--front)",
        silhouette=None,
        flat=True,
        **fields,
    )


def _suggested_depth(relief: Relief) -> float:
    """A silhouette depth that stands out 2 l beyond a straight chain plus a particle of
    margin, rounded up to a whole 5 mm."""
    need = relief.straight_mm + (LOW_RELIEF_EDGES + 1.0) * relief.edge_mm
    return float(5.0 * np.ceil(need / 5.0))
