"""A silhouette relief: a model's outline as the viewer sees it, raised off the wall
(docs/planning.md "Silhouette relief").

A flat model placed face-on (a cut-out, a plate, a 2D outline) sections into the wall
band: every chain hangs straight and nothing of it shows (planner.display.relief). Its
silhouette relief is the union of its faces projected onto the wall plane in the display
frame (X along the rail, Z up: what a viewer in front sees), extruded from the wall
Y = 0 to Y = depth as a closed solid, which the chains then trace.

>>> import numpy as np
>>> square = np.array([[0.0, 0, 0], [10, 0, 0], [10, 0, 10], [0, 0, 10]])
>>> shape = outline(square, np.array([[0, 1, 2], [0, 2, 3]]))
>>> round(shape.area, 6)
100.0
>>> vertices, faces = raised(shape, 4.0)
>>> vertices.shape, faces.shape  # 4 corners at the wall and 4 in front; 2 + 2 caps, 8 sides
((8, 3), (12, 3))
"""

from __future__ import annotations

import numpy as np
import shapely

from chainfold.planner.display.chain_memo import ChainMemo
from chainfold.planner.display.placement import PlacementFrame, transform_vertices
from chainfold.planner.errors import InputError

__all__ = ["outline", "raised", "raised_frame"]

#: Projected faces smaller than this share of the largest are edge-on (no area to add).
_EDGE_ON = 1e-12
#: Outline vertices within this share of the model's size of a straight line are dropped.
_SIMPLIFY = 1e-6


def outline(vertices, faces):
    """The model's outline seen from the front: the union of its faces projected onto the
    wall plane (x, z), a shapely Polygon or MultiPolygon (holes where the viewer sees
    through the model).

    vertices : (n, 3) float mm in the display frame; faces : (m, 3) int. InputError when
    no face has an area seen from the front (a model seen exactly edge-on).
    """
    vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    triangles = shapely.polygons(vertices[faces][:, :, (0, 2)]) if len(faces) else None
    area = shapely.area(triangles) if triangles is not None else np.zeros(0)
    if not len(area) or not area.max() > 0:
        raise InputError("the model has no outline seen from the front (it is edge-on)")
    shape = shapely.union_all(triangles[area > _EDGE_ON * area.max()])
    size = float(np.linalg.norm(np.ptp(vertices[faces.ravel()][:, (0, 2)], axis=0)))
    shape = shapely.simplify(shape, _SIMPLIFY * size, preserve_topology=True)
    parts = [p for p in shapely.get_parts(shape) if p.geom_type == "Polygon" and p.area > 0]
    return shapely.orient_polygons(shapely.multipolygons(parts) if len(parts) > 1 else parts[0])


def raised(shape, depth: float) -> tuple[np.ndarray, np.ndarray]:
    """The outline ``shape`` (Polygon or MultiPolygon in (x, z) mm) raised from the wall
    Y = 0 to Y = ``depth`` > 0 as a closed solid: (vertices (2P, 3) float, faces (F, 3) int),
    its P outline corners at the wall first, then the same in front, every face turned
    outwards (a watertight volume of area * depth).
    """
    depth = float(depth)
    if not depth > 0:
        raise InputError(f"a silhouette relief needs a depth above 0, got {depth!r}")
    shape = shapely.orient_polygons(shape)  # exteriors anticlockwise, holes clockwise
    rings = [
        ring
        for polygon in shapely.get_parts(shape)
        for ring in (polygon.exterior, *polygon.interiors)
    ]
    corners = [np.asarray(ring.coords)[:-1] for ring in rings]  # (k, 2) each, open
    points = np.concatenate(corners)
    count = len(points)
    starts = np.cumsum([0] + [len(c) for c in corners])[:-1]
    sides = []
    for start, ring in zip(starts, corners, strict=True):
        here = start + np.arange(len(ring))
        after = start + (np.arange(len(ring)) + 1) % len(ring)
        # wall corners i, front corners i + count; outward for the rings' orientation
        sides.append(np.column_stack([here, after + count, after]))
        sides.append(np.column_stack([here, here + count, after + count]))
    caps = _triangles(shape, points)
    wall = caps  # anticlockwise in (x, z): the normal points at -Y, into the wall
    front = caps[:, ::-1] + count
    vertices = np.vstack(
        [
            np.column_stack([points[:, 0], np.zeros(count), points[:, 1]]),
            np.column_stack([points[:, 0], np.full(count, depth), points[:, 1]]),
        ]
    )
    return vertices, np.vstack([wall, front, *sides]).astype(np.int64)


def _triangles(shape, points: np.ndarray) -> np.ndarray:
    """(T, 3) int: the constrained Delaunay triangulation of ``shape`` (no new corners), as
    indices into ``points`` (its corners), each triangle anticlockwise in (x, z)."""
    triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(shape))
    coords = shapely.get_coordinates(triangles).reshape(len(triangles), 4, 2)[:, :3]
    lookup = {tuple(p): k for k, p in enumerate(points.tolist())}
    try:
        index = np.array([[lookup[tuple(p)] for p in t] for t in coords.tolist()])
    except KeyError:  # the triangulation moved a corner: match each to the nearest
        tree = shapely.STRtree(shapely.points(points))
        index = tree.query_nearest(shapely.points(coords.reshape(-1, 2)), all_matches=False)[1]
        index = index.reshape(-1, 3)
    a, b, c = (points[index[:, k]] for k in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    index[cross < 0] = index[cross < 0][:, ::-1]
    return index[cross != 0]


def raised_frame(loaded, frame: PlacementFrame, up: str, front: str, depth: float):
    """(vertices (n, 3), faces (m, 3), PlacementFrame): the silhouette relief of a loaded
    model turned by ``frame`` (its up and front ``up``, ``front``), in the turned frame's
    coordinates: its outline in the turned x and z, its depth 0 .. ``depth`` in y, and the
    frame that places it (no turn; the model's box across x and z, so it is scaled and
    centred exactly as the model would be).

    The outline is found once per model and turn (the depth scale, which only multiplies
    y, does not change it)."""
    shape = _OUTLINES.get(loaded, (up, front), lambda: _turned_outline(loaded, frame))
    vertices, faces = raised(shape, depth)
    lower = np.array([frame.lower[0], 0.0, frame.lower[2]])
    upper = np.array([frame.upper[0], float(depth), frame.upper[2]])
    return vertices, faces, PlacementFrame(np.eye(4), lower, upper)


def _turned_outline(loaded, frame: PlacementFrame):
    turned = transform_vertices(np.asarray(loaded.mesh.vertices, dtype=np.float64), frame.rotation)
    return outline(turned, np.asarray(loaded.mesh.faces))


#: The outlines of the last loaded models per turn (as the automatic orientation's memo).
_OUTLINES = ChainMemo(size=8, weak=True)
