"""Test helpers: curves written in lattice coordinates, turned into (u, v) millimetres.

Lattice coordinates (x, y) (see reference_walk's docstring): x in units of l from B = S0 - (l/2, 0)
along +u, y in rows of height h downwards. S0 itself is (0.5, 0); vertex (i, j) is (i + j/2, j).
"""

from __future__ import annotations

import math

import numpy as np

#: Edge length of the hand-worked cases, mm (the paper's particles are about this size).
EDGE = 30.0
#: S0 for the default standoff s = l/2: (s + l/2, 0).
START = np.array([EDGE, 0.0])
H = EDGE * math.sqrt(3.0) / 2.0


def curve(xy, edge: float = EDGE, start=START) -> np.ndarray:
    """(M, 2) (u, v) mm of points given as lattice (x, y) pairs."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    u = start[0] - edge / 2 + edge * xy[:, 0]
    v = start[1] - edge * math.sqrt(3.0) / 2.0 * xy[:, 1]
    return np.column_stack([u, v])


def vertex_xy(i: int, j: int) -> tuple[float, float]:
    """Lattice (x, y) of vertex (i, j)."""
    return (i + j / 2, float(j))


def polar_xy(origin_xy, distance: float, degrees: float) -> tuple[float, float]:
    """Lattice (x, y) of the point `distance` (units of l) from origin at angle `degrees`.

    The angle is measured in the (u, v) plane, counter-clockwise from +u.
    """
    angle = math.radians(degrees)
    return (
        origin_xy[0] + distance * math.cos(angle),
        origin_xy[1] - distance * math.sin(angle) / (math.sqrt(3.0) / 2.0),
    )


def triangles_uv(vertex_triples, edge: float = EDGE, start=START) -> np.ndarray:
    """(K, 3, 2) (u, v) mm of triangles given as triples of lattice vertex ids (i, j)."""
    xy = [[vertex_xy(i, j) for i, j in triple] for triple in vertex_triples]
    return curve(np.array(xy, dtype=float).reshape(-1, 2), edge, start).reshape(-1, 3, 2)
