"""From a chain plane's section segments to its curve.

The rule: docs/frames.md "From a section to a chain curve".

Three steps, each a plain function over shapely geometry in (u, v) mm:

1. ``assemble_section``: segments -> closed polygons and open pieces (gaps below
   1e-6 of the model's size closed first).
2. ``chain_region``: the region R = polygons + shadows of open pieces + wall band,
   clipped to -H <= v <= 0, with the unconnected pieces handled by the fill mode,
   reduced to the connected part that holds the wall band (holes ignored).
3. ``boundary_curve``: that part's boundary, clockwise from S0 to the first point
   at v = -H, simplified by at most 0.01 * l.
"""

from __future__ import annotations

import enum
import threading
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon, box

from chainfold.planner import tolerances as tol
from chainfold.planner.errors import InputError
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import DisplaySettings

__all__ = [
    "FillMode",
    "SectionShapes",
    "assemble_section",
    "boundary_curve",
    "chain_curve",
    "chain_region",
    "robust_union",
    "split_at_wall",
    "sweep_towards_wall",
]


class FillMode(enum.StrEnum):
    """What happens to pieces of a slice that do not touch the wall."""

    BRIDGE = "bridge"  # joined to the wall by their shadow, with a warning
    RELIEF = "relief"  # every piece swept to the wall: a height field u = f(v)
    SOLID = "solid"  # dropped, with a warning

    @classmethod
    def parse(cls, value) -> FillMode:
        """A FillMode from itself or its name; other values name the choices."""
        try:
            return cls(value)
        except ValueError:
            choices = ", ".join(m.value for m in cls)
            raise InputError(f"unknown fill mode {value!r}; choose one of {choices}") from None


@dataclass(frozen=True)
class SectionShapes:
    """A section made into shapes: the union of its closed loops and its open pieces."""

    polygons: shapely.Geometry  # Polygon / MultiPolygon, possibly empty
    open_pieces: tuple[LineString, ...]


def assemble_section(segments, gap: float) -> SectionShapes:
    """Join (k, 2, 2) float segments into closed loops (as polygons) and open pieces.

    End points closer than ``gap`` to another free end are joined first. Closed
    loops of any nesting become polygons (their union fills nested holes: a chain's
    region has none, docs/frames.md "From a section to a chain curve"); lines that close
    nothing are the open pieces.
    """
    segments = np.asanyarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    empty = SectionShapes(Polygon(), ())
    if len(segments) == 0:
        return empty
    nodes, edges = _graph(segments, gap)
    if len(edges) == 0:
        return empty
    loops = _simple_loops(nodes, edges)
    if loops is not None:  # the usual section of a closed mesh, without shapely's line work
        return SectionShapes(robust_union(loops, gap), ())
    lines = shapely.linestrings(nodes[edges])
    merged = shapely.line_merge(shapely.multilinestrings(lines))
    polygons, cuts, dangles, invalid = shapely.polygonize_full(shapely.get_parts(merged))
    if not shapely.is_empty(invalid) or not shapely.is_valid(polygons):
        # crossing segments (a self-intersecting mesh): node the linework and redo
        noded = shapely.line_merge(shapely.node(merged))
        polygons, cuts, dangles, invalid = shapely.polygonize_full(shapely.get_parts(noded))
    shapes = [shapely.make_valid(p) for p in shapely.get_parts(polygons)]
    for ring in shapely.get_parts(invalid):
        coords = np.asarray(ring.coords)
        if len(coords) >= 4:
            shapes.append(shapely.make_valid(Polygon(coords)))
    union = robust_union(shapes, gap)
    pieces = [*shapely.get_parts(dangles), *shapely.get_parts(cuts)]
    if not pieces:
        return SectionShapes(union, ())
    joined = shapely.line_merge(shapely.MultiLineString(pieces))
    return SectionShapes(union, tuple(shapely.get_parts(joined)))


def _graph(segments: np.ndarray, gap: float) -> tuple[np.ndarray, np.ndarray]:
    """Unique nodes (n, 2) and undirected edges (e, 2) int; free ends within gap merged."""
    points = np.ascontiguousarray(segments.reshape(-1, 2))
    # equal points are one node: numpy's row-wise unique, as complex numbers (the same
    # (u, v) order and the same -0.0 == 0.0), which sorts several times faster
    nodes, inverse = np.unique(points.view(np.complex128).ravel(), return_inverse=True)
    nodes = nodes.view(np.float64).reshape(-1, 2)
    edges = inverse.reshape(-1, 2)
    edges = edges[edges[:, 0] != edges[:, 1]]
    if gap > 0 and len(edges):
        degree = np.bincount(edges.ravel(), minlength=len(nodes))
        ends = np.nonzero(degree == 1)[0]
        if len(ends) > 1:
            tree = shapely.STRtree(shapely.points(nodes[ends]))
            left, right = tree.query(shapely.points(nodes[ends]), predicate="dwithin", distance=gap)
            pairs = left < right
            target = np.arange(len(nodes))
            # merge each free end into the lowest-numbered free end near it
            for a, b in zip(ends[left[pairs]], ends[right[pairs]], strict=True):
                target[b] = min(target[b], target[a])
            edges = target[edges]
            edges = edges[edges[:, 0] != edges[:, 1]]
    # each undirected edge once, in the order of np.unique(np.sort(edges, 1), axis=0), by
    # one integer per edge (rows of two sorted ids, lexicographic: low * n + high), sorted
    # and its repeats dropped (np.unique's numbers; it hashes first, several times slower)
    count = len(nodes)
    low, high = np.minimum(edges[:, 0], edges[:, 1]), np.maximum(edges[:, 0], edges[:, 1])
    key = np.sort(low.astype(np.int64) * count + high)
    key = key[np.r_[True, key[1:] != key[:-1]]] if len(key) else key
    return nodes, np.stack([key // count, key % count], axis=1)


def _simple_loops(nodes: np.ndarray, edges: np.ndarray) -> list[Polygon] | None:
    """The polygons of the graph's loops when it is only disjoint or nested simple loops.

    nodes (n, 2), edges (e, 2) as from ``_graph``. When every node has two edges,
    the graph is a set of cycles; each is put in order by pointer jumping (all
    cycles at once, in log2(e) numpy steps) instead of shapely's line merging and
    polygonizing. None when a node has another degree, or when a loop is not a
    valid polygon or touches another loop: then the general path decides.
    """
    count, e = len(nodes), len(edges)
    if e < 3 or not np.all(np.bincount(edges.ravel(), minlength=count) == 2):
        return None
    incident = (np.argsort(edges.ravel(), kind="stable") // 2).reshape(count, 2)
    # directed edge d = 2 i + s runs from edges[i, s] to edges[i, 1 - s]
    edge = np.repeat(np.arange(e), 2)
    side = np.tile([0, 1], e)
    head = edges[edge, 1 - side]
    around = incident[head]
    following = np.where(around[:, 0] == edge, around[:, 1], around[:, 0])
    succ = 2 * following + (edges[following, 0] != head)
    # every cycle's label: its smallest directed edge; a loop whose smallest edge is m
    # has the cycle through 2 m (label even) and the reverse one through 2 m + 1 (odd)
    rounds = int(np.ceil(np.log2(2 * e))) + 1
    label, jump = np.arange(2 * e), succ
    for _ in range(rounds):
        label = np.minimum(label, label[jump])
        jump = jump[jump]
    # steps to the cycle's leader (list ranking with the leader as the end)
    is_leader = label == np.arange(2 * e)
    jump = np.where(is_leader, np.arange(2 * e), succ)
    steps = (~is_leader).astype(np.int64)
    for _ in range(rounds):
        steps = steps + steps[jump]
        jump = jump[jump]
    forward = np.flatnonzero(label % 2 == 0)
    order = forward[np.lexsort((-steps[forward], label[forward]))]
    _, ring_of = np.unique(label[order], return_inverse=True)
    rings = shapely.linearrings(nodes[edges[edge[order], side[order]]], indices=ring_of)
    polygons = shapely.polygons(rings)
    if not shapely.is_valid(polygons).all():
        return None
    if len(rings) > 1:
        left, right = shapely.STRtree(rings).query(rings, predicate="intersects")
        if np.any(left != right):
            return None
    return list(polygons)


def robust_union(geometries, grid: float) -> shapely.Geometry:
    """Union of geometries; on a GEOS topology failure, again on a ``grid`` mm precision grid."""
    geometries = [g for g in geometries if g is not None and not g.is_empty]
    if not geometries:
        return Polygon()
    try:
        return shapely.union_all(geometries)
    except shapely.errors.GEOSException:
        fixed = [shapely.make_valid(g) for g in geometries]
        return shapely.union_all(fixed, grid_size=max(grid, 1e-9))


def sweep_towards_wall(geometry, u_wall: float, grid: float = 0.0) -> shapely.Geometry:
    """The geometry with its shadow towards -u: every horizontal segment from one of
    its points to u = ``u_wall`` added (a polygon keeps its area; a line gains one).

    Only edges that face +u cast a shadow beyond the geometry itself, so for
    polygons those are the only ones swept. When a polygon's +u-facing edges form
    one chain (every horizontal line meets it once, as for convex sections), the
    sweep is simply the region between that chain and the wall, with no union.
    """
    pieces = []
    for part in shapely.get_parts(geometry):
        if part.is_empty:
            continue
        if isinstance(part, Polygon):
            ring = shapely.orient_polygons(part, exterior_cw=False).exterior
            coords = np.asarray(ring.coords)
            starts, ends = coords[:-1], coords[1:]
            facing = ends[:, 1] > starts[:, 1]  # counter-clockwise: rising edges face +u
            chain = _single_rising_chain(coords[:-1], facing)
            if chain is not None:
                wall = [[u_wall, chain[-1, 1]], [u_wall, chain[0, 1]]]
                pieces.append(Polygon(np.vstack([chain, wall])))
                continue
            pieces.append(part)
        else:
            coords = np.asarray(part.coords)
            starts, ends = coords[:-1], coords[1:]
            facing = ends[:, 1] != starts[:, 1]
            pieces.append(part)
        starts, ends = starts[facing], ends[facing]
        if len(starts):
            wall_s = np.column_stack([np.full(len(starts), u_wall), starts[:, 1]])
            wall_e = np.column_stack([np.full(len(ends), u_wall), ends[:, 1]])
            quads = shapely.polygons(np.stack([starts, ends, wall_e, wall_s], axis=1))
            pieces.extend(shapely.make_valid(quads))
    if not pieces:
        return geometry
    if len(pieces) == 1:
        return pieces[0]
    return robust_union(pieces, grid)


def _single_rising_chain(ring: np.ndarray, rising: np.ndarray) -> np.ndarray | None:
    """The vertices of a ring's rising edges, bottom to top, when they form one run.

    ring : (n, 2) ring vertices without the closing repeat, counter-clockwise;
    rising : (n,) bool, edge k (ring[k] -> ring[k + 1]) rises. None unless exactly
    one cyclic run of rising edges exists.
    """
    n = len(ring)
    if n < 3 or not rising.any() or rising.all():
        return None
    starts = np.flatnonzero(rising & ~np.roll(rising, 1))
    if len(starts) != 1:
        return None
    count = int(np.count_nonzero(rising))
    index = (starts[0] + np.arange(count + 1)) % n
    return ring[index]


def chain_region(
    shapes: SectionShapes,
    settings: DisplaySettings,
    fill: FillMode | str = FillMode.BRIDGE,
    chain_index: int = 0,
) -> tuple[Polygon, tuple[str, ...]]:
    """The connected part of R that holds the wall band, without holes, and warnings."""
    fill = FillMode.parse(fill)
    l, height = settings.edge_length, settings.height
    wall_u = settings.bracket_standoff + l / 2
    low, high = _u_span(shapes, wall_u, l)
    band = box(low, -height, wall_u, 0.0)
    clip = box(low, -height, high, 0.0)

    parts = [band]
    if not shapes.polygons.is_empty:
        parts.append(shapes.polygons)
    buffer = tol.OPEN_PIECE_BUFFER * l / 2
    grid = tol.SECTION_GAP * l
    for piece in shapes.open_pieces:
        thick = piece.buffer(buffer, cap_style="flat", join_style="mitre", quad_segs=1)
        parts.append(sweep_towards_wall(thick, low, grid))
    region = shapely.intersection(robust_union(parts, grid), clip)

    warnings: list[str] = []
    main, others = split_at_wall(region, band)
    if fill is FillMode.RELIEF:
        region = robust_union([sweep_towards_wall(p, low, grid) for p in [main, *others]], grid)
        main, others = split_at_wall(shapely.intersection(region, clip), band)
    elif others and fill is FillMode.BRIDGE:
        bridged = [sweep_towards_wall(p, low, grid) for p in others]
        region = shapely.intersection(robust_union([main, *bridged], grid), clip)
        main, still = split_at_wall(region, band)
        warnings.append(
            Notice(
                "bridged",
                "chain {chain}: bridged {pieces} piece(s) not connected to the wall",
                chain=chain_index,
                pieces=len(others),
            )
        )
        others = still
    if others and fill is FillMode.SOLID:
        warnings.append(
            Notice(
                "dropped",
                "chain {chain}: dropped {pieces} piece(s) not connected to the wall (fill solid)",
                chain=chain_index,
                pieces=len(others),
            )
        )
    return Polygon(main.exterior), tuple(warnings)


def _u_span(shapes: SectionShapes, wall_u: float, l: float) -> tuple[float, float]:
    """u range that surely holds the region: from behind the wall to past the model."""
    low, high = min(0.0, wall_u) - l, wall_u + l
    for geometry in (shapes.polygons, *shapes.open_pieces):
        if not geometry.is_empty:
            b = geometry.bounds
            low, high = min(low, b[0] - l), max(high, b[2] + l)
    return low, high


def split_at_wall(region, band: Polygon) -> tuple[Polygon, list[Polygon]]:
    """(the polygon of region that holds the wall band, the other polygons)."""
    polygons = [p for p in shapely.get_parts(region) if isinstance(p, Polygon) and not p.is_empty]
    if isinstance(region, MultiPolygon | Polygon) and not polygons:
        return band, []
    if len(polygons) == 1:  # the usual region: one polygon, no distances to compare
        return polygons[0], []
    probe = shapely.Point(band.bounds[0], (band.bounds[1] + band.bounds[3]) / 2)
    distances = [p.distance(probe) for p in polygons]
    home = int(np.argmin(distances))
    return polygons[home], [p for i, p in enumerate(polygons) if i != home]


def boundary_curve(region: Polygon, settings: DisplaySettings) -> np.ndarray:
    """(M, 2) float: the region's boundary clockwise from S0 to its first point at v = -H.

    The region is the wall-connected part from ``chain_region``; the curve is
    simplified by at most 0.01 * l and starts exactly at S0.
    """
    l, height = settings.edge_length, settings.height
    start = settings.start_point
    ring = np.asarray(shapely.orient_polygons(region, exterior_cw=True).exterior.coords)[:-1]
    # the edge of the ring that holds S0 (S0 is a corner of the band, on the top edge)
    a, b = ring, np.roll(ring, -1, axis=0)
    distance = _point_segment_distance(start, a, b)
    at = int(np.argmin(distance))
    if distance[at] > 1e-6 * l:
        raise InputError("internal: S0 is not on the boundary of the chain's region")
    walk = np.vstack([start[None], np.roll(ring, -(at + 1), axis=0)])
    bottom = np.nonzero(walk[:, 1] <= -height + tol.BOTTOM_REACHED * l)[0]
    bottom = bottom[bottom > 0]
    if len(bottom) == 0:
        raise InputError("internal: the chain's region does not reach v = -H")
    curve = walk[: bottom[0] + 1].copy()
    curve[-1, 1] = -height
    curve = _drop_repeats(curve)
    simplified = shapely.simplify(
        LineString(curve), tol.CURVE_SIMPLIFY * l, preserve_topology=False
    )
    curve = np.asarray(simplified.coords)
    curve[0] = start
    return curve


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of point p (2,) to each segment a[i]-b[i], (n,) float."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.where(length2 > 0, length2, 1.0), 0, 1)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def _drop_repeats(curve: np.ndarray) -> np.ndarray:
    keep = np.ones(len(curve), dtype=bool)
    keep[1:] = np.any(np.diff(curve, axis=0) != 0, axis=1)
    return curve[keep]


def chain_curve(
    segments,
    settings: DisplaySettings,
    *,
    gap: float,
    fill: FillMode | str = FillMode.BRIDGE,
    chain_index: int = 0,
) -> tuple[np.ndarray, tuple[str, ...], Polygon]:
    """One chain's curve (M, 2) float, its warnings and its region R (the wall-connected
    part the curve bounds), from its (k, 2, 2) section segments. An empty section (a
    chain beside the model) gives the same region at every x: it is made once per
    display geometry and fill, and its curve copied."""
    if len(segments) == 0:
        curve, region = _empty_section(settings, FillMode.parse(fill))
        return curve.copy(), (), region
    shapes = assemble_section(segments, gap)
    region, warnings = chain_region(shapes, settings, fill, chain_index)
    return boundary_curve(region, settings), warnings, region


def _empty_section(settings: DisplaySettings, fill: FillMode):
    """(curve, region) of a chain whose section is empty: the wall band alone, which
    depends on l, H and s only (the cache's key); made with the caller's own settings, so
    no other display is built (a limit of docs/limits.md set below the defaults holds)."""
    key = (settings.edge_length, settings.height, settings.bracket_standoff, fill)
    hit = _EMPTY_SECTIONS.get(key)
    if hit is None:
        region, _ = chain_region(SectionShapes(Polygon(), ()), settings, fill)
        curve = boundary_curve(region, settings)
        curve.flags.writeable = False
        hit = (curve, region)
        with _EMPTY_SECTIONS_LOCK:  # the app's re-planner and fix check plan at once
            _EMPTY_SECTIONS[key] = hit
            while len(_EMPTY_SECTIONS) > _EMPTY_SECTIONS_KEPT:
                _EMPTY_SECTIONS.pop(next(iter(_EMPTY_SECTIONS)))
    return hit


#: The wall bands of empty sections made so far, oldest first (a dict keeps its order).
_EMPTY_SECTIONS: dict = {}
_EMPTY_SECTIONS_KEPT = 64
_EMPTY_SECTIONS_LOCK = threading.Lock()
