"""The strip planner's region: a chain's region made plannable by the lattice
(docs/planning.md "The strip planner").

The paper's walk follows a region's boundary through lattice triangles; where the
region is thinner than a triangle its boundary goes out and comes back inside the same
triangles, and loop erasure drops everything in between: a roof sheet, a slab, an
antenna, or a whole body that a sliver joins to the wall. This module regularises the
region so that cannot happen, keeping what a viewer sees (tops and fronts) where it is:

1. gaps closed: a closing by GAP_CLOSE * l = l/2 joins open pieces less than l apart and
   fills cracks, notches and recess mouths narrower than a particle can show;
2. thin parts found: what is thinner than a lattice triangle is wide (the region minus its
   opening by a disc of diameter STRIP_WIDTH * l, a little more than l: the widest a
   triangle is in any direction, so where a disc that wide fits the boundary's two sides
   never pass through one triangle); a piece is a feature when it reaches far enough out
   or spans more than l (``_is_feature``), and always when it is a neck joining a thick
   part to the wall (the sliver a scan's hole leaves: the part behind it is then walked,
   its back included);
3. thin parts thickened, so that the out- and back-runs along each lie in different
   lattice triangles with the least growth: a level piece down to just past the lattice
   row line below its top (``_row_slab``: a comb of sheets 2 h apart keeps its gaps), a
   piece of several arms arm by arm, any other DOWNWARD (by up to h) and TOWARDS THE WALL
   (by up to l) by the Minkowski sum with ``strip_kernel``, so its top and its front stay
   true; each grown piece seated on the thick part it holds on to (``_seated``), and none
   grown where that would cut off a recess (``_chokes``).

The planner then walks this region's boundary by the paper's rule; the plan's "curve"
and every fidelity figure stay those of the true section.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from chainfold.planner import tolerances as tol
from chainfold.planner.display.regions import (
    boundary_curve,
    robust_union,
    split_at_wall,
)
from chainfold.planner.plan_model import DisplaySettings

__all__ = [
    "close_gaps",
    "curve_region",
    "seen_region",
    "strip_curve",
    "strip_kernel",
    "strip_region",
]


def strip_curve(curve, region, settings: DisplaySettings, seen=None) -> np.ndarray:
    """(M, 2) float: the curve the strip planner walks for a chain.

    curve : (M, 2) float, the chain's true curve; region : its region R, or None (an
    edited or given curve: then the region between the curve and the wall); seen :
    ``seen_region(region)`` if the caller has it already.
    """
    if region is None or region.is_empty:
        region, seen = curve_region(curve, settings), None
    return boundary_curve(strip_region(region, settings, seen), settings)


def seen_region(region, edge_length: float) -> Polygon:
    """What a particle can show of R: R simplified by CURVE_SIMPLIFY * l, then every gap,
    crack and recess mouth narrower than l closed (``close_gaps``). The strip planner
    starts from it and the fidelity figures measure the front and thick features on it.
    Should GEOS fail on a degenerate region, R itself stands in (nothing closed)."""
    try:
        simple = shapely.simplify(region, tol.CURVE_SIMPLIFY * edge_length)
        return close_gaps(simple, edge_length)
    except shapely.errors.GEOSException:
        return region


def strip_region(region: Polygon, settings: DisplaySettings, seen=None) -> Polygon:
    """R closed and thickened where thin, necks included (module docstring)."""
    l, height = settings.edge_length, settings.height
    wall_u = settings.bracket_standoff + l / 2
    low = min(region.bounds[0], wall_u - l) - 2 * l
    high = max(region.bounds[2], wall_u) + 2 * l
    clip = box(low, -height, high, 0.0)
    band = box(low, -height, wall_u, 0.0)
    grid = tol.SECTION_GAP * l
    seen = seen_region(region, l) if seen is None else seen
    closed = shapely.intersection(robust_union([seen, band], grid), clip)

    r = tol.STRIP_WIDTH * l / 2
    core = _mitred(_mitred(closed, -r), r)
    # parts of the core that hold on to the wall only through thin necks: every neck is
    # kept as a strip, however short (the walk would erase the part behind it)
    _, hanging = split_at_wall(shapely.intersection(core.union(band), clip), band)
    pieces = _thin_pieces(closed, core, hanging, l)
    if pieces:
        grower = _Grower(core, closed, clip, strip_kernel(l), float(settings.start_point[1]), l)
        grown = [grower.grown(p) for p in pieces]
        grown = [_seated(g, core, l) for g in grown if g is not None]
        closed = shapely.intersection(robust_union([closed, *grown], grid), clip)
    main, _ = split_at_wall(closed, band)
    return Polygon(main.exterior)


def close_gaps(region, edge_length: float) -> Polygon:
    """R with every gap, crack and notch narrower than a particle (l) closed, holes dropped.

    A closing by a disc of radius GAP_CLOSE * l: open pieces less than l apart join, a recess whose
    mouth is narrower than l is sealed (a chain cannot enter it). This is also the region
    the fidelity figures take as what a particle can show (planner.display.fidelity).
    """
    gap = tol.GAP_CLOSE * edge_length
    # round joins: a closing by a disc keeps convex corners, and does not grow a sealed
    # recess's sharp tip back to the point that sealed it (mitred joins would)
    dilated = shapely.buffer(region, gap, quad_segs=2)
    closed = shapely.union(shapely.buffer(dilated, -gap, quad_segs=2), region)
    parts = [p for p in shapely.get_parts(closed) if isinstance(p, Polygon) and not p.is_empty]
    if not parts:
        return region
    return Polygon(max(parts, key=lambda p: p.area).exterior)


def curve_region(curve, settings: DisplaySettings) -> Polygon:
    """The region between a chain's curve and the wall: the curve closed behind the wall.

    For curves without a region (edited or given): the curve from S0 down to its end,
    then behind the wall band and back up to the rail.
    """
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    l = settings.edge_length
    low = min(float(curve[:, 0].min()), 0.0) - 2 * l
    ring = np.vstack([curve, [[low, curve[-1, 1]], [low, curve[0, 1]]]])
    polygon = shapely.make_valid(Polygon(ring))
    wall_u = settings.bracket_standoff + l / 2
    band = box(low, -settings.height, wall_u, 0.0)
    main, _ = split_at_wall(robust_union([polygon, band], tol.SECTION_GAP * l), band)
    return Polygon(main.exterior)


def _thin_pieces(closed, core, hanging, edge_length: float) -> list:
    """The pieces of ``closed`` outside its opening ``core`` to keep as strips: features
    (``_is_feature``) and pieces that touch a part ``hanging`` on a neck. A piece's
    vertices are vertices of ``closed`` or lie on ``core``'s boundary, so with nothing
    hanging and every vertex of ``closed`` well within THIN_REACH * l of ``core`` no piece
    is a feature (a feature reaches that far out), and the difference (the costliest step
    of a region with no thin part) is not computed."""
    if not hanging and not core.is_empty:
        shapely.prepare(core)
        corners = shapely.points(shapely.get_coordinates(closed))
        reach = _SURELY_WITHIN * tol.THIN_REACH * edge_length
        # the prepared core first: shapely prepares the first argument only (a third of
        # the time); a distance within a rounding of the reach cannot change the answer,
        # as the margin _SURELY_WITHIN keeps the shortcut inside what the difference finds
        if np.all(shapely.dwithin(core, corners, reach)):
            return []
    thin = shapely.difference(closed, core)
    return [
        p
        for p in shapely.get_parts(thin)
        if _is_feature(p, core, edge_length) or _touches_any(p, hanging)
    ]


# A vertex of a region this far inside THIN_REACH of its opening stays within it whatever
# the overlay's noding does to it (it moves vertices by far less than 1 % of l).
_SURELY_WITHIN = 0.99


def _is_feature(piece, core, edge_length: float) -> bool:
    """Whether a thin piece is a feature to keep as a strip: it reaches THIN_REACH * l out
    of the core, and FEATURE_REACH * l or spans more than FEATURE_SPAN * l."""
    if not _reaches_out(piece, core, tol.THIN_REACH * edge_length):
        return False
    low_u, low_v, high_u, high_v = piece.bounds
    if max(high_u - low_u, high_v - low_v) > tol.FEATURE_SPAN * edge_length:
        return True
    return _reaches_out(piece, core, tol.FEATURE_REACH * edge_length)


def _reaches_out(piece, core, reach: float) -> bool:
    """Whether a thin piece is a feature, not the residue an opening leaves along a thick
    part's boundary: some vertex of it lies farther than ``reach`` from the core."""
    if not isinstance(piece, Polygon) or piece.is_empty:
        return False
    if core.is_empty:
        return True
    shapely.prepare(core)
    points = shapely.points(np.asarray(piece.exterior.coords))
    return not bool(np.all(shapely.dwithin(points, core, reach)))


def _touches_any(piece, parts) -> bool:
    """Whether a thin piece meets one of ``parts`` (polygons)."""
    return isinstance(piece, Polygon) and any(piece.distance(p) <= 0 for p in parts)


def _mitred(geometry, distance: float):
    """A buffer with mitred joins, so corners stay corners (an opening keeps a box)."""
    return shapely.buffer(geometry, distance, join_style="mitre", mitre_limit=tol.MITRE_LIMIT)


def strip_kernel(edge_length: float) -> np.ndarray:
    """(7, 2) float: the corners of the convex kernel thin parts grow by.

    A lattice triangle's width in a direction n is the width of the hexagon (T - T)/2,
    whose corners are half the lattice edge vectors; the kernel is that hexagon moved
    below and behind the origin (its highest corners at v = 0, its frontmost at u = 0)
    together with the origin itself (so a grown sheet stays joined to the sheet), scaled
    by STRIP_MARGIN. A grown sheet is then wider than a triangle in every direction, and
    only its underside and wall side move: towards -u by l, down by h at most.
    """
    l, h = edge_length, edge_length * np.sqrt(3.0) / 2
    corners = [[0, 0], [-l / 4, 0], [-3 * l / 4, 0], [-l, -h / 2], [-3 * l / 4, -h]]
    corners += [[-l / 4, -h], [0, -h / 2]]
    return tol.STRIP_MARGIN * np.array(corners, dtype=np.float64)


class _Sides:
    """The free upper and lower sides of a thin piece, sampled every ROW_SAMPLE * l across
    it: where its top (bottom) is not its border with the core and not in the last half
    particle at its ends (where a tip turns). Read from the piece's edges, once."""

    def __init__(self, piece: Polygon, core, edge_length: float) -> None:
        self.piece, self.core, self.l = piece, core, edge_length
        self._cuts = None

    def _read(self):
        if self._cuts is None:
            l = self.l
            low_u, _, high_u, _ = self.piece.bounds
            count = max(int(np.ceil((high_u - low_u) / (tol.ROW_SAMPLE * l))), 2)
            us = low_u + (high_u - low_u) * (np.arange(count) + 0.5) / count
            upper, lower = _envelopes(self.piece, us)
            inner = (us > low_u + l / 2) & (us < high_u - l / 2)
            self._cuts = (us, upper, lower, inner)
        return self._cuts

    def _free(self, values: np.ndarray) -> np.ndarray:
        us, _, _, inner = self._read()
        held = np.isfinite(values) & inner
        points = shapely.points(us[held], values[held])
        free = ~shapely.dwithin(points, self.core, tol.ROW_MARGIN * self.l)
        return values[held][free]

    def upper(self) -> np.ndarray:
        return self._free(self._read()[1])

    def lower(self) -> np.ndarray:
        return self._free(self._read()[2])


def _envelopes(piece: Polygon, us: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """((n,), (n,)) float: the highest and lowest v of ``piece``'s boundary at each of the
    n sorted abscissae ``us`` (NaN where it has none), from the edges spanning each u."""
    xy = [np.asarray(r.coords) for r in [piece.exterior, *piece.interiors]]
    a = np.concatenate([c[:-1] for c in xy])
    b = np.concatenate([c[1:] for c in xy])
    first = np.searchsorted(us, np.minimum(a[:, 0], b[:, 0]), side="left")
    last = np.searchsorted(us, np.maximum(a[:, 0], b[:, 0]), side="right")
    count = np.maximum(last - first, 0)
    edge = np.repeat(np.arange(len(a)), count)
    index = np.repeat(first, count) + (
        np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    )
    du = b[edge, 0] - a[edge, 0]
    t = np.clip((us[index] - a[edge, 0]) / np.where(du != 0, du, 1.0), 0.0, 1.0)
    v = a[edge, 1] + t * (b[edge, 1] - a[edge, 1])
    upper, lower = np.full(len(us), -np.inf), np.full(len(us), np.inf)
    np.maximum.at(upper, index, v)
    np.minimum.at(lower, index, v)
    return np.where(np.isfinite(upper), upper, np.nan), np.where(np.isfinite(lower), lower, np.nan)


class _Grower:
    """How the thin pieces of one region grow (module docstring, step 3).

    core : the region's opening; region : the closed region the pieces belong to; clip :
    the chain's box; kernel : ``strip_kernel``; top : v of S0 (the lattice's horizontal
    lines are at v = top - k h).
    """

    def __init__(self, core, region, clip, kernel, top: float, edge_length: float) -> None:
        self.core, self.region, self.clip, self.kernel = core, region, clip, kernel
        self.top, self.l, self.grid = top, edge_length, tol.SECTION_GAP * edge_length

    def grown(self, piece: Polygon):
        """The piece grown so that its out- and back-runs lie in different lattice
        triangles, or None when every way would cut off a recess (``_chokes``): a level
        piece down to just past the lattice row line below its top, else up to just past
        the line above its underside (``_row_slab``), any other by the strip kernel. A piece
        that is not level but has several arms (its parts farther than FEATURE_REACH * l
        from the core: the bars of a comb joined by a thin post along the wall) grows arm
        by arm, each with its base."""
        if (slab := self._first(self._slabs(piece))) is not None:
            return slab
        reach = tol.FEATURE_REACH * self.l
        arms = shapely.get_parts(
            shapely.difference(piece, shapely.buffer(self.core, reach, quad_segs=2))
        )
        if len(arms) < 2:
            return self._first([self._kernel(piece)])
        grown = []
        for arm in arms:
            base = shapely.intersection(piece, shapely.buffer(arm, reach, quad_segs=2))
            parts = [p for p in shapely.get_parts(base) if isinstance(p, Polygon)]
            if not parts:
                continue
            base = max(parts, key=lambda p: p.area)
            if (one := self._first(self._slabs(base, kernel=True))) is not None:
                grown.append(one)
        return robust_union([piece, *grown], self.grid) if grown else None

    def _slabs(self, piece: Polygon, kernel: bool = False):
        """The ways to grow a piece, made as they are asked for: down and up to the next
        lattice row line (``_row_slab``), then (``kernel``) by the strip kernel."""
        sides = _Sides(piece, self.core, self.l)
        yield self._row_slab(sides, down=True)
        yield self._row_slab(sides, down=False)
        if kernel:
            yield self._kernel(piece)

    def _first(self, ways):
        """The first of ``ways`` (geometries or None) that does not cut off a recess."""
        for way in ways:
            if way is not None and not _chokes(way, self.region, self.clip, self.l):
                return way
        return None

    def _shares_row(self, piece: Polygon, row) -> bool:
        """Whether other material, farther than l/2 from the piece and from the thick
        parts it holds on to, lies in ``row`` (the lattice row the piece would grow into):
        its side there would run through the same triangles as the grown piece's."""
        near = shapely.buffer(piece, self.l / 2, quad_segs=2)
        held = [
            p
            for p in shapely.get_parts(shapely.intersection(self.core, row.buffer(self.l)))
            if p.distance(piece) <= tol.ROW_CLEARANCE * self.l
        ]
        if held:
            near = robust_union(
                [near, shapely.buffer(robust_union(held, self.grid), self.l / 2, quad_segs=2)],
                self.grid,
            )
        others = shapely.difference(shapely.intersection(self.region, row), near)
        return others.area > tol.ROW_CLEARANCE * self.l * self.l

    def _kernel(self, piece: Polygon):
        return _grow_down_and_in(piece, self.kernel * _growth(piece, self.l), self.grid)

    def _row_slab(self, sides: _Sides, down: bool):
        """A level thin piece (at least twice as wide as tall) grown DOWN to ROW_MARGIN * l
        past the lattice row line below the lowest point of its upper side (``down``), or
        UP to as much past the line above the highest point of its underside, and towards
        the wall by l: its two runs then lie on either side of that line, in different
        triangles, with the least growth (a comb of sheets 2 h apart keeps its gaps). None
        for a piece that is not level (taller than ROW_SPAN * h), whose side spans more
        than that from the line, or whose new row holds other material (``_shares_row``).
        The side is read where it is free: not on the border with the core, not in the
        last half particle at the piece's ends (where a tip turns)."""
        l, h, top = self.l, self.l * np.sqrt(3.0) / 2, self.top
        piece = sides.piece
        low_u, low_v, high_u, high_v = piece.bounds
        if high_u - low_u < 2 * (high_v - low_v) or high_v - low_v > tol.ROW_SPAN * h:
            return None  # not level (a mast, a slanted sheet, a sheet and its mast)
        side = sides.upper() if down else sides.lower()
        if len(side) == 0:
            return None
        clear, span = tol.ROW_CLEARANCE * l, tol.ROW_SPAN * h
        if down:
            line = top - (np.floor((top - side.min()) / h) + 1) * h
            if side.min() <= line + clear or side.max() - line > span:
                return None
            edge = line - tol.ROW_MARGIN * l
            reach, keep = edge - high_v - l, box(low_u - l, edge, high_u + l, high_v + l)
            row = box(low_u - l, line - h, high_u + l, line)
        else:
            line = top - np.floor((top - side.max()) / h) * h
            if side.max() >= line - clear or line - side.min() > span:
                return None
            edge = line + tol.ROW_MARGIN * l
            reach, keep = edge - low_v + l, box(low_u - l, low_v - l, high_u + l, edge)
            row = box(low_u - l, line, high_u + l, line + h)
        if self._shares_row(piece, row):
            return None
        sweep = np.array([[0.0, 0.0], [-l, 0.0], [-l, reach], [0.0, reach]])
        swept = shapely.intersection(_grow_down_and_in(piece, sweep, self.grid), keep)
        return robust_union([piece, swept], self.grid)


def _chokes(grown, region, clip, edge_length: float) -> bool:
    """Whether growing ``region`` by ``grown`` cuts off a recess a particle can show: the
    space around it where a disc of diameter CHOKE_DISC * l fits (the gaps ``seen_region``
    keeps open have room for one) falls into more pieces than before, so a recess lies
    behind a mouth now narrower than a particle, which the walk would erase. Measured in
    a window two particles around ``grown``."""
    l = edge_length
    low_u, low_v, high_u, high_v = grown.bounds
    window = box(low_u - 2 * l, low_v - 2 * l, high_u + 2 * l, high_v + 2 * l)
    before = shapely.difference(shapely.intersection(window, clip), region)
    if before.is_empty:
        return False
    after = shapely.difference(before, grown)
    r = tol.CHOKE_DISC * l / 2

    def rooms(space) -> int:
        return len(shapely.get_parts(shapely.buffer(space, -r, quad_segs=2)))

    return rooms(after) > rooms(before)


def _seated(grown, core, edge_length: float):
    """A grown piece with the cracks between it and the thick part it holds on to closed."""
    gap = tol.GAP_CLOSE * edge_length
    low_u, low_v, high_u, high_v = grown.bounds
    near = shapely.intersection(
        core,
        box(low_u - edge_length, low_v - edge_length, high_u + edge_length, high_v + edge_length),
    )
    both = robust_union([grown, near], tol.SECTION_GAP * edge_length)
    seated = shapely.buffer(shapely.buffer(both, gap, quad_segs=2), -gap, quad_segs=2)
    return robust_union([grown, shapely.difference(seated, near)], tol.SECTION_GAP * edge_length)


def _growth(piece: Polygon, edge_length: float) -> float:
    """How much of the kernel a thin piece needs: a piece already w wide needs a strip
    kernel scaled by about 1 - w/l (w estimated as 2 * area / perimeter, a strip's width),
    never less than MIN_GROWTH of it."""
    width = 2 * piece.area / max(piece.length, 1e-12)
    return float(np.clip(1.0 - tol.GROWTH_CREDIT * width / edge_length, tol.MIN_GROWTH, 1.0))


def _grow_down_and_in(piece: Polygon, kernel: np.ndarray, grid: float):
    """The Minkowski sum of ``piece`` with the convex ``kernel`` (k, 2) (it holds 0).

    The sum of a polygon and a convex kernel is the polygon together with, for every
    edge, the convex hull of the edge moved by each of the kernel's corners.
    """
    hulls = []
    for ring in [piece.exterior, *piece.interiors]:
        xy = np.asarray(ring.coords)
        edges = np.stack([xy[:-1], xy[1:]], axis=1)  # (e, 2, 2)
        moved = (edges[:, :, None, :] + kernel[None, None]).reshape(len(edges), -1, 2)
        hulls.append(shapely.convex_hull(shapely.multipoints(moved)))
    return robust_union([piece, *np.concatenate(hulls)], grid)
