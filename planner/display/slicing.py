"""Sections of a mesh by all chain planes X = x_j at once (docs/frames.md, "From a section").

``trimesh.intersections.mesh_multiplane`` tests every face against every plane.
Here each face is paired only with the planes its X range spans (found for all
planes at once with ``searchsorted`` on per-face min/max), and all crossings are
interpolated in one numpy pass, so the cost grows with faces + crossings rather
than faces x planes. The face cases follow trimesh's ``mesh_plane`` exactly: a
face crossing the plane gives one segment, a face with one edge on the plane gives
that edge only if its third vertex is on the + side, a face lying in the plane
gives nothing.
"""

from __future__ import annotations

import numpy as np

from chainfold.planner import limits
from chainfold.planner.errors import InputError
from chainfold.planner.tolerances import SECTION_ON_PLANE

__all__ = ["bounding_diagonal", "box_bounds", "section_segments"]

# The three edges of a face as pairs of corner indices.
_EDGES = np.array([[0, 1], [1, 2], [2, 0]])


def section_segments(vertices, faces, xs, size: float | None = None) -> list[np.ndarray]:
    """Segments where the planes X = xs[j] cut the mesh, in chain-plane (u, v) = (Y, Z).

    Parameters
    ----------
    vertices : (n, 3) float
        Mesh vertices in the display frame (mm).
    faces : (m, 3) int
        Triangles as vertex indices.
    xs : (c,) float
        Plane positions, any order.
    size : float, optional
        The model's size (``bounding_diagonal``), which sets the tolerance of "on the
        plane"; default the size of ``vertices`` (give it when they are a part of it).

    Returns
    -------
    list of (k_j, 2, 2) float
        For every plane, its segments [[u0, v0], [u1, v1]]. Segments of
        neighbouring faces share bit-identical end points (every crossing of an
        edge is interpolated from its end on the - side of the plane), so they
        join exactly, whether or not the faces share vertex indices: a mesh
        read without welding (an STL) gives the same segments as its welded copy.

    Examples
    --------
    >>> v = np.array([[-1.0, 0, 0], [1, 0, 0], [0, 0, 2]])
    >>> section_segments(v, [[0, 1, 2]], [0.0])[0].round(6).tolist()
    [[[0.0, 0.0], [0.0, 2.0]]]
    """
    vertices = np.asanyarray(vertices, dtype=np.float64)
    faces = np.asanyarray(faces, dtype=np.int64)
    xs = np.atleast_1d(np.asanyarray(xs, dtype=np.float64))
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise InputError(f"vertices must be (n, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise InputError(f"faces must be (m, 3), got {faces.shape}")
    if xs.ndim != 1:
        raise InputError(f"plane positions must be (c,), got {xs.shape}")
    if len(faces) == 0 or len(xs) == 0:
        return [np.zeros((0, 2, 2)) for _ in xs]

    order = np.argsort(xs, kind="stable")
    sorted_xs = xs[order]
    size = bounding_diagonal(vertices) if size is None else size
    eps = SECTION_ON_PLANE * (size or 1.0)

    face_ids, plane_ids = _spanned_pairs(vertices[:, 0], faces, sorted_xs, eps)
    corner_xyz = vertices[faces[face_ids]]  # (p, 3, 3): one gather from the big array
    dots = corner_xyz[:, :, 0] - sorted_xs[plane_ids][:, None]  # (p, 3)
    signs = np.zeros(dots.shape, dtype=np.int8)
    signs[dots < -eps] = -1
    signs[dots > eps] = 1

    segments, kept = _segments(corner_xyz[:, :, 1:], dots, signs)
    segment_planes = plane_ids[kept]

    by_plane = np.argsort(segment_planes, kind="stable")
    bounds = np.searchsorted(segment_planes[by_plane], np.arange(len(xs) + 1))
    grouped = segments[by_plane]
    result: list[np.ndarray] = [np.zeros((0, 2, 2))] * len(xs)
    for rank, original in enumerate(order):
        result[original] = grouped[bounds[rank] : bounds[rank + 1]]
    return result


# Faces per block when pairing faces with planes: the per-face temporaries then stay in
# the cache (fresh arrays the size of a million-face mesh cost more in page faults).
_BLOCK = 1 << 15


def _spanned_pairs(x: np.ndarray, faces: np.ndarray, sorted_xs: np.ndarray, eps: float):
    """(face id, plane rank) for every plane whose X lies in a face's X range (+- eps).

    x : (n,) vertex X; faces : (m, 3). Pairs come by face, then by plane.
    """
    face_parts, plane_parts = [], []
    pairs = 0
    for start in range(0, len(faces), _BLOCK):
        face_x = x[faces[start : start + _BLOCK]]  # (b, 3)
        # three-way minimum / maximum by columns: a reduction over a length-3 axis is slow
        low = np.minimum(np.minimum(face_x[:, 0], face_x[:, 1]), face_x[:, 2])
        high = np.maximum(np.maximum(face_x[:, 0], face_x[:, 1]), face_x[:, 2])
        first = np.searchsorted(sorted_xs, low - eps, side="left")
        # a face spans a plane when the first plane at or past its low end is within its
        # high end; the planes it spans are counted for those faces only
        reach = high + eps
        hit = np.flatnonzero(sorted_xs[np.minimum(first, len(sorted_xs) - 1)] <= reach)
        hit = hit[first[hit] < len(sorted_xs)]
        first = first[hit]
        count = np.searchsorted(sorted_xs, reach[hit], side="right") - first
        # about 250 bytes each later: counted before any is made (docs/limits.md)
        pairs += int(count.sum())
        limits.SECTION_PAIRS.check(pairs, "slicing the model", verb="makes")
        face_ids = np.repeat(hit, count)
        # plane rank = first plane of the face + position within the face's run
        run_start = np.repeat(np.cumsum(count) - count, count)
        plane_parts.append(np.repeat(first, count) + (np.arange(len(face_ids)) - run_start))
        face_parts.append(face_ids + start)
    return np.concatenate(face_parts), np.concatenate(plane_parts)


def bounding_diagonal(vertices) -> float:
    """Length of the bounding box diagonal of (n, 3) points (0 for none): a model's size.

    The same number as ``np.linalg.norm(np.ptp(vertices, axis=0))`` (``box_bounds``).
    """
    vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    if len(vertices) == 0:
        return 0.0
    low, high = box_bounds(vertices)
    return float(np.linalg.norm(high - low))


def box_bounds(points) -> tuple[np.ndarray, np.ndarray]:
    """((3,), (3,)) float: the least and greatest coordinates of (n, 3) points, n >= 1.

    The numbers of ``points.min(axis=0)`` and ``points.max(axis=0)`` (up to the sign of a
    zero), found by reducing whole rows in blocks of 1024 points: a reduction over a
    length-3 axis, as ``min(axis=0)`` does, is many times slower on a large model (20
    times on 50k points), and the app re-places its model on every display change.
    """
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        raise ValueError("the bounds of no points")
    flat, width = points.reshape(-1), 3 * 1024
    head = len(flat) - len(flat) % width
    tail = points[head // 3 :]
    lows, highs = [tail], [tail]
    if head:
        blocks = flat[:head].reshape(-1, width)
        lows.append(blocks.min(axis=0).reshape(-1, 3))
        highs.append(blocks.max(axis=0).reshape(-1, 3))
    return np.concatenate(lows).min(axis=0), np.concatenate(highs).max(axis=0)


def _segments(corner_yz, dots, signs):
    """The segment of every pair that gives one: ((s, 2, 2) float, (s,) the pairs' indices).

    corner_yz : (p, 3, 2) the corners' (u, v); dots, signs : (p, 3) their signed
    distances to the plane and the signs of those. A pair has six candidate points: the
    crossings of its three edges (edge k runs from corner k to corner k + 1, mod 3), then
    its three corners on the plane. A pair gives a segment when exactly two candidates
    are real, unless they are an edge on the plane whose third corner is on the - side;
    the segment joins the two in candidate order. Only those points are computed: an
    edge's crossing is interpolated from its end on the - side, which both faces of an
    edge (and every copy of its ends) agree on, so their crossing points are bit-identical.
    """
    # by columns: a reduction over a length-3 axis is slow
    s0, s1, s2 = signs[:, 0], signs[:, 1], signs[:, 2]
    valid = np.stack([s0 * s1 < 0, s1 * s2 < 0, s2 * s0 < 0, s0 == 0, s1 == 0, s2 == 0], axis=1)
    count = valid.view(np.int8)  # (p, 6) 0 / 1
    real = count[:, 0] + count[:, 1] + count[:, 2] + count[:, 3] + count[:, 4] + count[:, 5]
    # an edge on the plane whose third corner is on the - side (the others add 0)
    edge_below = (count[:, 3] + count[:, 4] + count[:, 5] == 2) & (s0 + s1 + s2 < 0)
    kept = np.flatnonzero((real == 2) & ~edge_below)
    rows, candidate = np.nonzero(valid[kept])  # two per kept pair, in candidate order
    # candidate c < 3: edge c, from corner c to corner c + 1 (mod 3); else corner c - 3
    corner = 3 * kept[rows] + np.where(candidate < 3, candidate, candidate - 3)
    flat_yz, flat_d = corner_yz.reshape(-1, 2), dots.reshape(-1)  # by 3 pair + corner
    points = flat_yz[corner]  # (2 s, 2): a corner on the plane is its own point
    edge = np.flatnonzero(candidate < 3)
    a = corner[edge]
    b = a - a % 3 + _EDGES[:, 1][a % 3]
    # interpolate from the end on the - side (the lower signed distance)
    swap = flat_d[a] > flat_d[b]
    low, high = np.where(swap, b, a), np.where(swap, a, b)
    d_lo, d_hi = flat_d[low], flat_d[high]
    lo = flat_yz[low]
    t = d_lo / (d_lo - d_hi)
    points[edge] = lo + t[:, None] * (flat_yz[high] - lo)
    return points.reshape(-1, 2, 2), kept
