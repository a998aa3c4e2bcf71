"""How faithfully a planned chain shows its true section (docs/plan-file.md "Fidelity").

Every figure is measured against the TRUE section: the chain's curve (its section curve,
docs/frames.md "From a section to a chain curve"; the plan's "curve") and its region R
(the wall-connected part the curve bounds), never against anything a planner made of
them. The chain is its curve particles, a set of lattice cells. The figures are a
ChainFidelity (planner.plan_figures), the plan's record of them.

- front miss: the frontmost point of R at every height (what a viewer sees) to the
  curve particles, cracks narrower than a particle closed (strips.seen_region); without
  a region the frontmost point of the curve;
- curve miss: the directed Hausdorff distance from the curve to the curve particles
  (the plan's error_mm);
- thick miss: that miss over the points of the curve where R is at least a particle
  thick (R's opening by a disc of diameter h holds them) and open to a particle (not in
  a crack or a recess whose mouth is narrower than l); None without a region;
- outside: the largest distance of a curve particle's centroid outside R; None
  without a region.
"""

from __future__ import annotations

import numpy as np
import shapely

from chainfold.planner import tolerances as tol
from chainfold.planner.display.strips import seen_region
from chainfold.planner.lattice.grid import Lattice, cell_keys
from chainfold.planner.lattice.metrics import sample_polyline
from chainfold.planner.notices import Notice
from chainfold.planner.plan_figures import ChainFidelity

__all__ = [
    "ChainFidelity",
    "chain_fidelity",
    "distances_to_cells",
    "fidelity_warning",
    "front_profile",
    "thick_points",
]


def chain_fidelity(curve, cells, lattice: Lattice, region=None, seen=None) -> ChainFidelity:
    """The fidelity figures of a chain.

    curve : (M, 2) float, the true section curve; cells : (K, 3) int, the chain's curve
    particles as lattice cells; region : the chain's region R (shapely Polygon) or None;
    seen : ``seen_region(region)`` if the caller has it already.
    """
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    measure = _CellDistance(cells, lattice)
    samples = sample_polyline(curve, tol.ERROR_SAMPLE * lattice.edge_length)
    away = np.flatnonzero(~measure.inside(samples))  # only these can miss
    return _figures(curve, measure, region, seen, samples, away)


def _figures(curve, measure, region, seen, samples, away) -> ChainFidelity:
    """One chain's figures, given its curve samples and which of them lie in no cell."""
    cells, lattice = measure.cells, measure.lattice
    l = lattice.edge_length
    outside_cells = np.zeros(len(samples), dtype=bool)
    outside_cells[away] = True
    path = _path_length(samples)
    curve_miss, worst = measure.largest(samples, outside_cells, known_outside=True, path=path)
    has_region = region is not None and not region.is_empty
    if has_region and seen is None:
        seen = seen_region(region, l)
    line = curve if len(curve) > 1 else np.vstack([curve, curve])  # a curve of S0 alone
    profile = seen if has_region else shapely.LineString(line)
    front = front_profile(profile, -float(np.ptp(curve[:, 1])), tol.FRONT_SAMPLE * l)
    front_miss = measure.largest(front if len(front) else curve[:1])[0]
    thick_miss = outside = worst_thick = None
    if has_region:
        thick_miss, worst_thick = _thick_miss(seen, samples, away, measure, worst, l, path)
        outside = _outside(cells, lattice, region)
    return ChainFidelity(
        front_miss_mm=front_miss,
        curve_miss_mm=curve_miss,
        thick_miss_mm=thick_miss,
        outside_mm=outside,
        worst_point=samples[worst].copy(),
        worst_thick=worst_thick,
    )


def _thick_miss(seen, samples, away, measure, worst: int, l: float, path=None):
    """(the largest miss over the thick samples, whether sample ``worst`` is thick).

    Only the samples ``away`` (outside every cell) can miss; one in every THICK_SAMPLE * l
    of them is classified (the figure is exact to that), and the largest miss over the
    thick ones is found by the branch and bound of ``measure.largest``.
    """
    if len(away) == 0:
        return 0.0, True
    stride = max(int(round(tol.THICK_SAMPLE / tol.ERROR_SAMPLE)), 1)
    which = np.append(away[::stride], worst)
    thick = np.zeros(len(samples), dtype=bool)
    thick[which] = thick_points(seen, samples[which], l)
    worst_thick = bool(thick[worst])
    if not thick.any():
        return 0.0, worst_thick
    return measure.largest(samples, thick, known_outside=True, path=path)[0], worst_thick


#: Block sizes of the branch and bound of _CellDistance.largest, coarsest first; the last is 1.
_BLOCKS = (1024, 64, 8, 1)


class _CellSet:
    """Which points lie in one of a chain's cells.

    A point lies in the cell (a, b, c) of the floors of its lattice coordinates
    (``Lattice.cell_of``). The cells are marked in a table indexed by (a, b, c - a - b)
    over their box, so the test is one look-up per point, without sorting; cells whose
    box is much larger than they are (a long diagonal chain) are found among their sorted
    keys instead.
    """

    def __init__(self, cells: np.ndarray, lattice: Lattice) -> None:
        self.lattice = lattice
        self.low = cells[:, :2].min(axis=0)
        self.size = cells[:, :2].max(axis=0) - self.low + 1
        entries = int(self.size.prod()) * 2
        self.keys = self.table = None
        if entries > max(_TABLE_MIN, _TABLE_PER_CELL * len(cells)):
            self.keys = np.unique(cell_keys(cells))
            return
        self.table = np.zeros(entries + 1, dtype=bool)  # the last entry: no cell
        a, b = cells[:, 0] - self.low[0], cells[:, 1] - self.low[1]
        self.table[(a * self.size[1] + b) * 2 + cells[:, 2] - cells[:, 0] - cells[:, 1]] = True

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: whether each of the (n, 2) points lies in one of the cells."""
        lattice = self.lattice
        d = points - lattice.origin  # the arithmetic of Lattice.to_lattice and cell_of
        j = -d[:, 1] / lattice.h
        i = d[:, 0] / lattice.edge_length - j / 2
        a, b, c = (np.floor(x).astype(np.int64) for x in (i, j, i + j))
        if self.table is None:
            return np.isin(cell_keys(np.stack([a, b, c], axis=1)), self.keys)
        orient = c - a - b
        a -= self.low[0]
        b -= self.low[1]
        index = (a * self.size[1] + b) * 2 + orient
        index[(a < 0) | (a >= self.size[0]) | (b < 0) | (b >= self.size[1])] = -1
        index[(orient < 0) | (orient > 1)] = -1
        return self.table[index]


#: A chain's table of cells is used while it holds at most this many entries, or this many
#: per cell (else its sorted keys are searched).
_TABLE_MIN, _TABLE_PER_CELL = 1 << 16, 64


class _CellDistance:
    """Distances from points to the union of a chain's cells (0 inside one).

    With no cells the chain is its bracket alone: distances are to S0. The tree of the
    cells is built when a distance is first asked for.
    """

    def __init__(self, cells: np.ndarray, lattice: Lattice) -> None:
        self.cells, self.lattice = cells, lattice
        self._tree = None
        self._set = _CellSet(cells, lattice) if len(cells) else None

    @property
    def tree(self):
        if self._tree is None and len(self.cells):
            self._tree = shapely.STRtree(shapely.polygons(self.lattice.cell_vertices(self.cells)))
        return self._tree

    def exact(self, points: np.ndarray) -> np.ndarray:
        if not len(self.cells):
            return np.linalg.norm(points - self.lattice.start, axis=1)
        query = shapely.points(points)
        return self.tree.query_nearest(query, return_distance=True, all_matches=False)[1]

    def inside(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: which points lie in one of the cells (none without cells)."""
        if self._set is None:
            return np.zeros(len(points), dtype=bool)
        return self._set.contains(points)

    def largest(
        self,
        points: np.ndarray,
        mask: np.ndarray | None = None,
        known_outside: bool = False,
        path: np.ndarray | None = None,
    ) -> tuple[float, int]:
        """(the largest distance over ``points[mask]``, the index of a point at which it is).

        Branch and bound over blocks of consecutive points outside the cells: distance
        is 1-Lipschitz, so a block's points are within its path length (along the
        points) of its first point's distance. Blocks of _BLOCKS[0] points are measured
        at their first point, and only blocks whose bound beats the best so far are split
        into smaller ones and measured again, down to single points (of equal largest
        distances, the first measured wins). ``known_outside``: the points of ``mask``
        are known to lie outside the cells (not tested again); ``path``:
        ``_path_length(points)`` if the caller has it.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        which = np.arange(len(points)) if mask is None else np.flatnonzero(mask)
        if len(which) == 0:
            return 0.0, 0
        if len(self.cells) and not known_outside:
            inside = self.inside(points[which])
            if inside.all():
                return 0.0, int(which[0])
            which = which[~inside]
        path = (_path_length(points) if path is None else path)[which]
        best, best_at = -np.inf, 0
        starts, ends = np.array([0]), np.array([len(which)])
        for size in _BLOCKS:
            count = -(-(ends - starts) // size)  # sub-blocks per block, rounded up
            offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
            sub = np.repeat(starts, count) + offset * size
            sub_end = np.minimum(sub + size, np.repeat(ends, count))
            distance = self.exact(points[which[sub]])
            top = int(np.argmax(distance))
            if distance[top] > best:
                best, best_at = float(distance[top]), int(sub[top])
            bound = distance + path[sub_end - 1] - path[sub]
            keep = (bound > best) & (sub_end - sub > 1)
            starts, ends = sub[keep], sub_end[keep]
            if len(starts) == 0:
                break
        return best, int(which[best_at])


def _path_length(points: np.ndarray) -> np.ndarray:
    """(n,) float: the length along (n, 2) points from the first to each."""
    if len(points) == 0:
        return np.zeros(0)
    du, dv = np.diff(points[:, 0]), np.diff(points[:, 1])
    step = np.empty(len(points))
    step[0] = 0.0
    np.sqrt(du * du + dv * dv, out=step[1:])  # = np.linalg.norm(np.diff(points), axis=1)
    return np.cumsum(step)


def distances_to_cells(points, cells, lattice: Lattice) -> np.ndarray:
    """(n,) float: each point's distance to the union of ``cells`` (0 inside one).

    With no cells the chain is its bracket alone: distances to the rung's midpoint S0.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    measure = _CellDistance(np.asarray(cells, dtype=np.int64).reshape(-1, 3), lattice)
    out = np.zeros(len(points))
    if not len(measure.cells):
        return measure.exact(points)
    outside = np.flatnonzero(~measure.inside(points))
    if len(outside):
        out[outside] = measure.exact(points[outside])
    return out


def front_profile(geometry, bottom: float, spacing: float) -> np.ndarray:
    """(n, 2) float: the frontmost (largest-u) point of ``geometry`` at heights 0 .. bottom.

    Heights at most ``spacing`` mm apart, half a step inside 0 and ``bottom``; heights
    the geometry does not reach are left out. The frontmost point lies on the geometry's
    boundary, so only boundary segments are read:
    each one gives u at the sample heights it spans, and the largest per height is kept.
    """
    count = max(int(np.ceil(abs(bottom) / spacing)), 1)
    # mid-points of equal height steps: never exactly on the rail or the bottom, where a
    # region's horizontal edges lie
    heights = bottom * (np.arange(count) + 0.5) / count
    lines = shapely.boundary(geometry) if _is_area(geometry) else geometry
    parts = shapely.get_parts(shapely.get_parts(lines))
    coords, owner = shapely.get_coordinates(parts, return_index=True)
    same = owner[1:] == owner[:-1]
    a, b = coords[:-1][same], coords[1:][same]
    if len(a) == 0:
        return coords[:1].copy()
    # a span reaches a height within PROFILE_SLACK of a spacing of its end (a closing's
    # buffers move vertices by ~1e-4 l); u is then read at the nearer end
    slack = tol.PROFILE_SLACK * spacing
    low, high = np.minimum(a[:, 1], b[:, 1]) - slack, np.maximum(a[:, 1], b[:, 1]) + slack
    # heights run downwards: index of the first height <= high and the last >= low
    step = heights[1] - heights[0] if len(heights) > 1 else -spacing
    first = np.clip(np.ceil((high - heights[0]) / step), 0, len(heights))
    last = np.clip(np.floor((low - heights[0]) / step), -1, len(heights) - 1)
    count = np.maximum(last - first + 1, 0).astype(np.int64)
    seg = np.repeat(np.arange(len(a)), count)
    index = np.repeat(first.astype(np.int64), count) + (
        np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    )
    v = heights[index]
    dv = b[seg, 1] - a[seg, 1]
    t = np.clip(np.where(dv != 0, (v - a[seg, 1]) / np.where(dv != 0, dv, 1.0), 1.0), 0, 1)
    u = np.where(dv != 0, a[seg, 0] + t * (b[seg, 0] - a[seg, 0]), np.maximum(a[seg, 0], b[seg, 0]))
    best = np.full(len(heights), -np.inf)
    np.maximum.at(best, index, u)
    keep = np.isfinite(best)
    return np.column_stack([best[keep], heights[keep]])


def thick_points(seen, points, edge_length: float) -> np.ndarray:
    """(n,) bool: which ``points`` (on R's boundary) lie where ``seen`` (R with its gaps
    closed, ``seen_region``) is at least a particle thick and open to a particle.

    Thick: within THICK_TOUCH * l of the opening of ``seen`` by a disc of diameter h
    (mitred, so corners stay). Open: within as much of the boundary of ``seen`` (a point
    deeper inside lies in a crack or a sealed recess).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    r, touch = edge_length * np.sqrt(3.0) / 4, tol.THICK_TOUCH * edge_length
    try:
        opened = seen.buffer(-r, join_style="mitre").buffer(r, join_style="mitre")
    except shapely.errors.GEOSException:
        return np.ones(len(points), dtype=bool)  # undecided: every point counts as thick
    # within touch of the opening, and not deeper than touch inside seen: two prepared
    # point-in-polygon tests, far cheaper than distances to the polygons
    near_thick = opened.buffer(touch, join_style="mitre")
    deep = seen.buffer(-touch, join_style="mitre")
    shapely.prepare(near_thick)
    shapely.prepare(deep)
    x, y = points[:, 0], points[:, 1]
    return shapely.contains_xy(near_thick, x, y) & ~shapely.contains_xy(deep, x, y)


def _outside(cells, lattice: Lattice, region) -> float:
    """The largest distance of a cell's centroid outside ``region`` (0 when all are in).

    A point outside a polygon is as far from it as from the nearest segment of its
    rings, and its distance to a run of consecutive segments is the least of its
    distances to them (GEOS measures a line segment by segment): so the distances to the
    nearest of the rings' runs of _RUN segments (a tree of the runs) are the same numbers
    as the distances to the polygon, without testing every segment, and with a sixteenth
    of the geometries a tree of single segments makes."""
    if len(cells) == 0:
        return 0.0
    corners = lattice.cell_vertices(cells)
    centroids = (corners[:, 0] + corners[:, 1] + corners[:, 2]) / 3  # = mean(axis=1)
    shapely.prepare(region)
    out = ~shapely.contains_xy(region, centroids[:, 0], centroids[:, 1])
    if not out.any():
        return 0.0
    runs = _segment_runs(shapely.get_rings(region))
    nearest = shapely.STRtree(runs).query_nearest(
        shapely.points(centroids[out]), return_distance=True, all_matches=False
    )[1]
    return float(np.max(nearest))


#: Segments per run of ``_segment_runs``.
_RUN = 16


def _segment_runs(rings) -> np.ndarray:
    """(r,) LineStrings: every ring cut into runs of _RUN consecutive segments (the last
    run of a ring shorter), each run sharing its end point with the next; together they
    hold every segment of the rings once, in its own direction."""
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    ring_start = np.flatnonzero(np.r_[True, ring[1:] != ring[:-1]])
    ring_length = np.diff(np.r_[ring_start, len(coords)])
    local = np.arange(len(coords)) - np.repeat(ring_start, ring_length)
    last = np.repeat(ring_length, ring_length) - 1  # each ring's closing point
    begins = np.flatnonzero((local % _RUN == 0) & (local < last))
    counts = np.minimum(_RUN, last[begins] - local[begins]) + 1
    offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    index = np.repeat(begins, counts) + offset
    return shapely.linestrings(coords[index], indices=np.repeat(np.arange(len(begins)), counts))


def _is_area(geometry) -> bool:
    return shapely.get_dimensions(geometry) == 2


def fidelity_warning(index: int, figures: ChainFidelity, edge_length: float) -> Notice | None:
    """A warning for a chain that fits but misses by more than l, saying why; None when it
    does not miss by that much. (An overflowing chain's warning says the budget is why.)"""
    l = edge_length
    miss = figures.worst_mm
    if miss <= l:
        return None
    u, v = figures.worst_point
    if figures.worst_thick is False:
        code, why = (
            "miss_thin",
            "a feature thinner than a particle (a sheet or sliver) is not shown",
        )
    elif figures.worst_thick:
        code, why = (
            "miss_erased",
            "a feature at least a particle thick is erased (the walk's loop erasure)",
        )
    else:
        code, why = "miss", "a feature is erased or too thin for the lattice"
    return Notice(
        code,
        "chain {chain}: misses its section by {mm:.1f} mm ({ls:.1f} l) near (u {u:.0f}, v {v:.0f})"
        ": " + why,
        chain=index,
        mm=miss,
        ls=miss / l,
        u=float(u),
        v=float(v),
    )


def chain_miss_mm(chain) -> float:
    """How far a planned chain (a ChainPlan) misses its true section, mm: the larger of its
    front miss (what the viewer sees) and its miss where the section is a particle thick
    (else the whole curve's); its error_mm when the plan carries no fidelity figures. The
    figure the app colours chains by and names the worst chain with."""
    shown = None if chain.fidelity is None else chain.fidelity.shown_miss_mm
    return float(chain.error_mm) if shown is None else shown
