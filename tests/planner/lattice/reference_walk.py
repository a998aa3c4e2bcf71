"""A slow, brute-force reference for docs/planning.md "The walk", written for the tests.

It is independent of chainfold.planner.lattice.walk on purpose: the fast planner resolves
vertex hits and runs along edges combinatorially; this one literally builds the curve offset to
the RIGHT of its walking direction by a tiny but finite distance, finds every crossing of that
offset polyline with the lattice lines in a plain Python loop, locates the triangle of every
piece between two crossings, and then applies loop erasure exactly as the rule words it.

Lattice coordinates used here (derived from docs/planning.md "The lattice"): with B = S0 - (l/2, 0),
x = (u - B_u) / l and y = (B_v - v) / h (y grows downwards, one unit per row). The vertex (i, j)
is B + i*(l, 0) + j*(l/2, -h), i.e. x = i + j/2, y = j. The three line families are
p = x - y/2 (= i on a vertex), q = x + y/2 (= i + j) and y (= j), all integer on lattice lines.
A triangle is the cell (a, b, r) = (floor p, floor q, floor y); it points down (horizontal edge on
top) when b - a == r and up when b - a == r + 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SQRT3_2 = math.sqrt(3.0) / 2.0

#: Distance (in units of l) by which the curve is offset to its right. It must be far above
#: rounding noise of coordinates given on the lattice (~1e-13) and far below every feature of
#: the test curves (generators keep features either exact or > 1e-4 l away from degenerate).
OFFSET = 1e-8
#: The offset curve stops this far (units of l) before the last point, so that a crossing exactly
#: at the last point does not count (docs/planning.md: "ends in the triangle it arrived from").
END_BACKOFF = 1e-6
#: Consecutive points closer than this (units of l) are one point.
SAME_POINT = 1e-9
#: A point this close (units of l) to a lattice vertex is on it (for the reversal rejection).
ON_VERTEX = 1e-7
#: |sin| of a turn below this with opposite directions is a reversal; same direction: straight.
STRAIGHT_SIN = 1e-9
#: A point may lie this much (units of l) above the first one.
ABOVE_START = 1e-9

Cell = tuple[int, int, int]
Vertex = tuple[int, int]


class ReferenceRejection(ValueError):
    """The reference walker rejects the curve (an edge case of docs/planning.md "The walk")."""


class ReferenceDegenerate(RuntimeError):
    """The finite offset met a degenerate spot (a test-generator problem, not a planner one)."""


@dataclass(frozen=True)
class ReferencePlan:
    """The reference's plan: folds, planned cells, their vertex ids and coordinates."""

    folds: tuple[str, ...]
    cells: tuple[Cell, ...]
    end_cell: Cell
    vertex_ids: tuple[tuple[Vertex, Vertex, Vertex], ...]  # [entry-left A, entry-right B, third]
    triangles: np.ndarray  # (K, 3, 2) float, (u, v) in mm
    raw_walk: tuple[Cell, ...]  # every triangle entered, before loop erasure


def cell_vertices(cell: Cell) -> tuple[Vertex, Vertex, Vertex]:
    """The three lattice vertices (i, j) of a cell (a, b, r)."""
    a, b, r = cell
    if b - a == r:  # pointing down: top edge on row r, apex on row r + 1
        return ((a, r), (a + 1, r), (a, r + 1))
    if b - a == r + 1:  # pointing up: apex on row r, base on row r + 1
        return ((a + 1, r), (a, r + 1), (a + 1, r + 1))
    raise AssertionError(f"not a lattice cell: {cell}")


def vertex_uv(vertex: Vertex, start: np.ndarray, edge_length: float) -> np.ndarray:
    """(u, v) of lattice vertex (i, j) for the lattice of S0 = start."""
    i, j = vertex
    return np.array(
        [
            start[0] - edge_length / 2 + edge_length * (i + j / 2),
            start[1] - edge_length * SQRT3_2 * j,
        ]
    )


def reference_plan(points, edge_length) -> ReferencePlan:
    """Plan `points` (M, 2) (u, v) mm with edge length l by brute force; see the module doc."""
    l_mm = _check_edge_length(edge_length)
    pts = _check_points(points)
    start = pts[0].copy()
    # Work in units of l, origin at B, still Euclidean (so "right of travel" is unchanged).
    local = (pts - (start - np.array([l_mm / 2, 0.0]))) / l_mm
    local = _drop_repeated_points(local)
    if len(local) < 2:
        raise ReferenceRejection("fewer than 2 distinct points")
    if np.any(local[:, 1] > local[0, 1] + ABOVE_START):
        raise ReferenceRejection("a point lies higher than the first point S0")
    directions = _unit_directions(local)
    if abs(directions[0][1]) <= STRAIGHT_SIN and directions[0][0] < 0:
        raise ReferenceRejection("the first segment runs along the rung towards -u")
    _reject_reversal_on_vertex(local, directions)
    offset = _right_offset_polyline(local, directions)
    raw = _walk_cells(offset)
    if any(cell[2] < 0 for cell in raw):
        raise ReferenceRejection("the walk enters a triangle above the rung's line")
    held = _loop_erase(raw)
    planned, end = tuple(held[:-1]), held[-1]
    folds, ids = _folds(held)
    triangles = np.array(
        [[vertex_uv(v, start, l_mm) for v in tri] for tri in ids], dtype=float
    ).reshape(len(ids), 3, 2)
    return ReferencePlan(tuple(folds), planned, end, tuple(ids), triangles, tuple(raw))


# ---------------------------------------------------------------- input checks


def _check_edge_length(edge_length) -> float:
    try:
        value = float(edge_length)
    except (TypeError, ValueError):
        raise ReferenceRejection(f"edge length is not a number: {edge_length!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise ReferenceRejection(f"edge length must be a positive number, got {value}")
    return value


def _check_points(points) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ReferenceRejection(f"points must be an (M, 2) array, got shape {pts.shape}")
    if len(pts) < 2:
        raise ReferenceRejection("fewer than 2 points")
    if not np.all(np.isfinite(pts)):
        raise ReferenceRejection("points contain NaN or infinite values")
    return pts


def _drop_repeated_points(local: np.ndarray) -> np.ndarray:
    kept = [local[0]]
    for point in local[1:]:
        if math.dist(point, kept[-1]) > SAME_POINT:
            kept.append(point)
    return np.array(kept)


def _unit_directions(local: np.ndarray) -> list[np.ndarray]:
    return [(b - a) / math.dist(a, b) for a, b in zip(local[:-1], local[1:], strict=True)]


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _is_reversal(w_in, w_out) -> bool:
    return abs(_cross(w_in, w_out)) <= STRAIGHT_SIN and float(np.dot(w_in, w_out)) < 0


def _nearest_vertex_distance(point) -> float:
    """Distance in units of l from a local (B-origin, units of l) point to the nearest vertex."""
    j = round(-point[1] / SQRT3_2)
    i = round(point[0] - j / 2)
    best = math.inf
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            jj, ii = j + dj, i + di
            best = min(best, math.dist(point, (ii + jj / 2, -SQRT3_2 * jj)))
    return best


def _reject_reversal_on_vertex(local, directions) -> None:
    for k in range(1, len(local) - 1):
        reverses = _is_reversal(directions[k - 1], directions[k])
        if reverses and _nearest_vertex_distance(local[k]) <= ON_VERTEX:
            raise ReferenceRejection(f"the curve reverses exactly at a lattice vertex (point {k})")


# ---------------------------------------------------------------- the offset curve


def _right(w) -> np.ndarray:
    """rot(-90 deg) of w: the right of the walking direction."""
    return np.array([w[1], -w[0]])


def _right_offset_polyline(local, directions) -> list[np.ndarray]:
    """The curve shifted right by OFFSET: miter joints, a square cap at reversals."""
    eps = OFFSET
    out = [local[0] + eps * _right(directions[0])]
    for k in range(1, len(local) - 1):
        w_in, w_out = directions[k - 1], directions[k]
        r_in, r_out = _right(w_in), _right(w_out)
        corner = local[k]
        if _is_reversal(w_in, w_out):
            # Around the tip: beyond it by eps, from the old right side to the new right side.
            out.append(corner + eps * r_in + eps * w_in)
            out.append(corner + eps * r_out + eps * w_in)
        elif abs(_cross(w_in, w_out)) <= STRAIGHT_SIN:
            out.append(corner + eps * r_in)
        else:
            # Intersection of the two offset lines: corner + eps (r_in + r_out) / (1 + r_in.r_out).
            out.append(corner + eps * (r_in + r_out) / (1.0 + float(np.dot(r_in, r_out))))
    w_last = directions[-1]
    out.append(local[-1] + eps * _right(w_last) - END_BACKOFF * w_last)
    return out


# ---------------------------------------------------------------- point location and crossings


def _lattice_pqy(point) -> tuple[float, float, float]:
    x = point[0]
    y = -point[1] / SQRT3_2
    return x - y / 2, x + y / 2, y


def _cell_of(point) -> Cell:
    p, q, y = _lattice_pqy(point)
    return (math.floor(p), math.floor(q), math.floor(y))


def _crossing_params(start, end) -> list[float]:
    """Sorted parameters in [0, 1] where the segment meets a lattice line (plus 0 and 1)."""
    params = {0.0, 1.0}
    for f0, f1 in zip(_lattice_pqy(start), _lattice_pqy(end), strict=True):
        if f0 == f1:
            continue
        low, high = min(f0, f1), max(f0, f1)
        for k in range(math.ceil(low), math.floor(high) + 1):
            params.add((k - f0) / (f1 - f0))
    return sorted(t for t in params if 0.0 <= t <= 1.0)


def _walk_cells(offset: list[np.ndarray]) -> list[Cell]:
    """Every triangle the offset polyline passes through, runs collapsed, each adjacent."""
    cells: list[Cell] = []
    for seg_start, seg_end in zip(offset[:-1], offset[1:], strict=True):
        params = _crossing_params(seg_start, seg_end)
        for t0, t1 in zip(params[:-1], params[1:], strict=True):
            if t1 - t0 <= 1e-15:
                continue
            middle = seg_start + (t0 + t1) / 2 * (seg_end - seg_start)
            cell = _cell_of(middle)
            if not cells or cells[-1] != cell:
                cells.append(cell)
    # The offset of the first point may lie just above the rung (a first segment heading down
    # and towards -u): in the limit offset -> 0 that is the rung itself, so skip it.
    while cells and cells[0] == (0, 0, -1):
        cells.pop(0)
    if not cells or cells[0] != (0, 0, 0):
        raise ReferenceDegenerate(f"walk does not start below the rung: {cells[:3]}")
    for before, after in zip(cells[:-1], cells[1:], strict=True):
        if len(set(cell_vertices(before)) & set(cell_vertices(after))) != 2:
            raise ReferenceDegenerate(f"offset passed exactly through a vertex: {before}->{after}")
    return cells


# ---------------------------------------------------------------- loop erasure and folds


def _loop_erase(raw: list[Cell]) -> list[Cell]:
    """The loop-erasure rule, sequentially: re-entering a held triangle drops all held after it."""
    held: list[Cell] = []
    for cell in raw:
        if cell in held:
            del held[held.index(cell) + 1 :]
        else:
            held.append(cell)
    return held


def _folds(held: list[Cell]) -> tuple[list[str], list[tuple[Vertex, Vertex, Vertex]]]:
    """Fold sides by tracking the rung ends (A left, B right of travel) combinatorially.

    On the bracket A = S0 + (l/2, 0) = vertex (1, 0) and B = vertex (0, 0). For a planned
    triangle with entry rung (A, B) and exit edge x (shared with the next triangle), the corner is
    A ('L', next rung (A, third)) or B ('R', next rung (third, B)), exactly as Forward kinematics
    moves the rung.
    """
    left, right = (1, 0), (0, 0)
    folds, ids = [], []
    for cell, following in zip(held[:-1], held[1:], strict=True):
        corners = set(cell_vertices(cell))
        assert {left, right} <= corners, "entry rung is not an edge of the triangle"
        (third,) = corners - {left, right}
        exit_edge = corners & set(cell_vertices(following))
        ids.append((left, right, third))
        if exit_edge == {left, third}:
            folds.append("L")
            right = third
        elif exit_edge == {right, third}:
            folds.append("R")
            left = third
        else:
            raise AssertionError(f"exit edge {exit_edge} is the entry edge of {cell}")
    return folds, ids
