"""Curve generators for comparing the planner with the reference walker.

Random curves almost never meet a lattice vertex or run along an edge, so most generators here
build curves in lattice coordinates (x, y) (see walk_lattice) ON the lattice: walks on a finely
subdivided lattice (points on vertices and edges, runs along edges, turns and reversals at
vertices and on edges), anchors mixing vertices, edge points and free points, loops around
vertices, narrow hairpins and curves that climb back to the rung's line. `well_separated` drops
the rare curve whose features are neither exact nor clearly apart (a near miss of 1e-9 l would
separate "infinitesimal" from any finite offset; it is no planner case).
"""

from __future__ import annotations

import math

import numpy as np

SQRT3_2 = math.sqrt(3.0) / 2.0
START_XY = (0.5, 0.0)

#: The six lattice edge directions in lattice (x, y), unit length in l.
EDGE_STEPS = np.array([(1.0, 0.0), (0.5, 1.0), (-0.5, 1.0), (-1.0, 0.0), (-0.5, -1.0), (0.5, -1.0)])
#: Preference of each direction in a descending walk (downward ones first).
DOWN_WEIGHTS = np.array([1.0, 2.0, 2.0, 1.0, 0.5, 0.5])

EXACT = 1e-11  # closer than this (units of l) counts as exactly on
APART = 1e-5  # farther than this (units of l) counts as clearly apart
MIN_SEGMENT = 1e-3
MIN_GRAZING_SIN = 2e-2  # a segment leaving a lattice line it starts on, or a near-reversal
MAX_ROWS = 200.0


# ---------------------------------------------------------------- generators (lattice x, y)


def fine_lattice_walk(rng: np.random.Generator, steps: int | None = None) -> np.ndarray:
    """A descending walk on the lattice subdivided n = 1..4 times, along lattice directions.

    With n = 1 it runs along edges and turns (or reverses) only at vertices; finer lattices add
    turns and reversals on edges and inside triangles. A few moves combine two directions, so
    segments also cross the lattice obliquely through vertices and edge points.
    """
    n = int(rng.integers(1, 5))
    steps = int(rng.integers(2, 25)) if steps is None else steps
    pts = [START_XY, _first_fine_point(rng, n)]
    last_dir = None
    for _ in range(steps):
        for _attempt in range(10):
            k = int(rng.choice(6, p=DOWN_WEIGHTS / DOWN_WEIGHTS.sum()))
            if last_dir is not None and k == (last_dir + 3) % 6 and rng.random() > 0.1:
                continue  # reversals are rarer than other turns
            move = EDGE_STEPS[k] * int(rng.integers(1, 4)) / n
            if rng.random() < 0.2:
                move = move + EDGE_STEPS[int(rng.integers(6))] * int(rng.integers(1, 3)) / n
            new = np.asarray(pts[-1]) + move
            if new[1] >= 0 and np.linalg.norm(move) > 0:
                pts.append(tuple(new))
                last_dir = k
                break
    return np.array(pts)


def _first_fine_point(rng, n) -> tuple[float, float]:
    choice = rng.integers(4)
    if choice == 0:
        return (0.5, 1.0)  # vertex (0, 1), straight below S0
    if choice == 1:
        return (0.5 + int(rng.integers(1, 3)) / 2, 0.0)  # along the rung towards +u
    j = int(rng.integers(1, 2 * n + 1))
    i = int(rng.integers(-n, 2 * n))
    return ((i + j / 2) / n, j / n)


def anchor_curve(rng: np.random.Generator) -> np.ndarray:
    """Points each a lattice vertex, a point on an edge or a free point, near the last one."""
    pts = [START_XY]
    for _ in range(int(rng.integers(1, 15))):
        base = np.asarray(pts[-1]) + rng.normal(0, 1.0, 2) * (1.0, 0.8) + (0, 0.6)
        j = max(0, int(round(base[1])))
        i = int(round(base[0] - j / 2))
        kind = rng.integers(4)
        if kind == 0:
            new = (i + j / 2, float(j))  # a vertex
        elif kind == 1:
            t = rng.choice([0.25, 0.5, 0.75, float(rng.random())])
            a = np.array([i + j / 2, j])
            new = tuple(a + t * EDGE_STEPS[int(rng.integers(6))])  # a point on an edge
        else:
            new = (float(base[0]), float(base[1]))
        if new[1] >= 0 and math.dist(new, pts[-1]) > MIN_SEGMENT:
            pts.append(new)
    return np.array(pts) if len(pts) > 1 else np.array([START_XY, (0.5, 1.5)])


def reversal_curve(rng: np.random.Generator) -> np.ndarray:
    """Anchors as in anchor_curve, some of them turned into exact reversals.

    At a reversal the curve goes on to the anchor and comes straight back part of the way (or
    all of it, or past the previous point), then continues; anchors on vertices give the
    rejected case, anchors on edges the interesting one (the right offset crosses the edge).
    """
    pts = [tuple(p) for p in anchor_curve(rng)]
    out = [pts[0]]
    for point in pts[1:]:
        previous = np.asarray(out[-1])
        out.append(point)
        if rng.random() < 0.5:
            back = float(rng.choice([0.25, 0.5, 1.0, 1.5, float(rng.uniform(0.05, 1.5))]))
            returned = np.asarray(point) + back * (previous - np.asarray(point))
            if returned[1] >= 0:
                out.append(tuple(returned))
    return np.array(out)


def loop_curve(rng: np.random.Generator) -> np.ndarray:
    """A descent that loops once or twice around a vertex (or a free centre) on its way."""
    j = int(rng.integers(1, 5))
    i = int(rng.integers(-2, 2))
    centre = np.array([i + j / 2, float(j)])
    if rng.random() < 0.3:
        centre = centre + rng.uniform(-0.5, 0.5, 2)
    radius = float(rng.choice([0.3, 0.5, 0.9, 1.2, float(rng.uniform(0.1, 1.5))]))
    sides = int(rng.choice([3, 4, 6, 7, 12]))
    turns = int(rng.integers(1, 3))
    sense = 1 if rng.random() < 0.5 else -1
    phase = float(rng.choice([0.0, 90.0, float(rng.uniform(0, 360))]))
    angles = phase + sense * np.linspace(0, 360 * turns, sides * turns + 1)
    ring = [_polar(centre, radius, a) for a in angles]
    ring = [p for p in ring if p[1] >= 0] or [tuple(centre)]
    tail = tuple(centre + (rng.uniform(-1.5, 1.5), rng.uniform(0.5, 2.5)))
    return np.array([START_XY, *ring, tail])


def hairpin_curve(rng: np.random.Generator) -> np.ndarray:
    """Down, a U-turn narrower than l (sometimes on a vertex line), and partly back up."""
    x = float(rng.choice([0.5, 0.25, 1.0, float(rng.uniform(-1, 2))]))
    depth = float(rng.choice([2.0, 3.0, 3.5, float(rng.uniform(1, 6))]))
    width = float(rng.choice([0.1, 0.25, 0.5, float(rng.uniform(0.01, 0.9))]))
    width *= 1 if rng.random() < 0.5 else -1
    back = float(rng.uniform(0.2, depth - 0.1))
    pts = [START_XY, (x, 0.5), (x, depth), (x + width, depth), (x + width, depth - back)]
    if rng.random() < 0.5:
        pts.append((x + width + rng.uniform(-1, 1), depth + rng.uniform(0, 2)))
    return np.array(pts)


def random_curve(rng: np.random.Generator) -> np.ndarray:
    """A free random descending walk, steps 0.05 to 1.5 l in any direction biased down."""
    pts = [START_XY]
    for _ in range(int(rng.integers(1, 30))):
        angle = rng.normal(-math.pi / 2, 1.2)
        step = rng.uniform(0.05, 1.5)
        new = (pts[-1][0] + step * math.cos(angle), pts[-1][1] - step * math.sin(angle) / SQRT3_2)
        if new[1] >= 0:
            pts.append(new)
    return np.array(pts) if len(pts) > 1 else np.array([START_XY, (0.4, 1.3)])


def rung_line_curve(rng: np.random.Generator) -> np.ndarray:
    """A curve that climbs back to the rung's line y = 0 and touches or runs along it."""
    pts = [START_XY, (0.5 + rng.uniform(-1, 2), rng.uniform(0.3, 2))]
    for _ in range(int(rng.integers(1, 4))):
        x = float(rng.choice([float(int(rng.integers(-2, 4))), 0.5, float(rng.uniform(-2, 4))]))
        pts.append((x, 0.0))
        if rng.random() < 0.5:
            pts.append((x + float(rng.choice([-0.5, 0.5, -1.0, 1.0])), 0.0))
        pts.append((x + rng.uniform(-1, 1), rng.uniform(0.3, 2)))
    return np.array(pts)


GENERATORS = {
    "fine_lattice_walk": fine_lattice_walk,
    "anchor_curve": anchor_curve,
    "reversal_curve": reversal_curve,
    "loop_curve": loop_curve,
    "hairpin_curve": hairpin_curve,
    "random_curve": random_curve,
    "rung_line_curve": rung_line_curve,
}


def _polar(centre, radius, degrees) -> tuple[float, float]:
    a = math.radians(degrees)
    return (centre[0] + radius * math.cos(a), centre[1] - radius * math.sin(a) / SQRT3_2)


# ---------------------------------------------------------------- placing and filtering


def to_uv(xy: np.ndarray, edge_length: float, start) -> np.ndarray:
    """(M, 2) lattice (x, y) -> (M, 2) (u, v) mm for the lattice of S0 = start."""
    xy = np.asarray(xy, dtype=float)
    u = start[0] - edge_length / 2 + edge_length * xy[:, 0]
    v = start[1] - edge_length * SQRT3_2 * xy[:, 1]
    return np.column_stack([u, v])


def random_frame(rng: np.random.Generator) -> tuple[float, np.ndarray]:
    """A random edge length (mm) and S0, so no result depends on l = 1 or S0 = 0."""
    edge = float(rng.choice([30.0, 1.0, float(rng.uniform(2, 80))]))
    start = np.array([edge * rng.uniform(0.5, 3.0), float(rng.choice([0.0, rng.uniform(-50, 50)]))])
    return edge, start


def well_separated(xy: np.ndarray) -> bool:
    """True unless a feature of the curve is a near miss of the lattice (see module doc)."""
    xy = np.asarray(xy, dtype=float)
    if np.any(xy[:, 1] > MAX_ROWS) or len(xy) < 2:
        return False
    local = np.column_stack([xy[:, 0], -SQRT3_2 * xy[:, 1]])
    seg = np.diff(local, axis=0)
    length = np.linalg.norm(seg, axis=1)
    if np.any(length < MIN_SEGMENT):
        return False
    w = seg / length[:, None]
    line_distance = _line_distances(xy)  # (M, 3) units of l
    if np.any((line_distance > EXACT) & (line_distance < APART)):
        return False
    cross = w[:-1, 0] * w[1:, 1] - w[:-1, 1] * w[1:, 0]
    dot = np.einsum("ij,ij->i", w[:-1], w[1:])
    if np.any((dot < 0) & (np.abs(cross) > 1e-12) & (np.abs(cross) < MIN_GRAZING_SIN)):
        return False
    normals = np.array([[1.0, 1 / math.sqrt(3)], [-1.0, 1 / math.sqrt(3)], [0.0, 1.0]])
    normals /= np.linalg.norm(normals, axis=1)[:, None]  # unit normals of p, q and y lines
    sin_to_line = np.abs(w @ normals.T)  # (S, 3)
    for end in (0, 1):
        on = line_distance[end : len(w) + end] <= EXACT
        grazing = (sin_to_line > EXACT) & (sin_to_line < MIN_GRAZING_SIN)
        if np.any(on & grazing):
            return False
    return all(_vertex_clearance_ok(a, b) for a, b in zip(local[:-1], local[1:], strict=True))


def _line_distances(xy: np.ndarray) -> np.ndarray:
    p = xy[:, 0] - xy[:, 1] / 2
    q = xy[:, 0] + xy[:, 1] / 2
    fam = np.column_stack([p, q, xy[:, 1]])
    return np.abs(fam - np.round(fam)) * SQRT3_2


def _vertex_clearance_ok(a: np.ndarray, b: np.ndarray) -> bool:
    """No lattice vertex lies just off the segment a-b (local Euclidean coordinates)."""
    top, bottom = -max(a[1], b[1]) / SQRT3_2, -min(a[1], b[1]) / SQRT3_2
    rows = np.arange(math.floor(top) - 1, math.ceil(bottom) + 2)
    xs = np.arange(math.floor(min(a[0], b[0])) - 2, math.ceil(max(a[0], b[0])) + 3)
    jj, ii = np.meshgrid(rows, xs, indexing="ij")
    verts = np.column_stack([(ii + jj / 2).ravel(), (-SQRT3_2 * jj).ravel()])
    d = b - a
    t = np.clip((verts - a) @ d / (d @ d), 0.0, 1.0)
    dist = np.linalg.norm(verts - (a + t[:, None] * d), axis=1)
    return not np.any((dist > EXACT) & (dist < APART))
