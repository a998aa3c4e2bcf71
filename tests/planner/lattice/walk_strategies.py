"""Hypothesis strategies for planner tests: curves in lattice (x, y) and their frames."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st
from walk_generators import EDGE_STEPS, SQRT3_2, START_XY, to_uv

edge_lengths = st.sampled_from([30.0, 1.0, 12.5, 77.7])
starts = st.tuples(st.sampled_from([0.0, 15.0, 123.25]), st.sampled_from([0.0, -4.5, 37.0])).map(
    np.array
)


@st.composite
def lattice_walks(draw) -> np.ndarray:
    """A walk on the lattice subdivided n times: lattice directions, sometimes two combined."""
    n = draw(st.integers(1, 4))
    first = draw(
        st.sampled_from([(0.5, 1.0), (1.0, 0.0), (1.5, 0.0), (0.25, 0.5), (0.75, 1.5), (0.5, 0.4)])
    )
    moves = draw(
        st.lists(
            st.tuples(st.integers(0, 5), st.integers(1, 3), st.integers(0, 8), st.integers(1, 2)),
            min_size=0,
            max_size=16,
        )
    )
    pts = [START_XY, first]
    for k, m, k2, m2 in moves:
        move = EDGE_STEPS[k] * m / n
        if k2 < 6:
            move = move + EDGE_STEPS[k2] * m2 / n
        new = np.asarray(pts[-1]) + move
        if new[1] >= 0 and np.linalg.norm(move) > 1e-9:
            pts.append(tuple(new))
    return np.array(pts)


@st.composite
def descending_curves(draw) -> np.ndarray:
    """A free curve whose every step goes down (v strictly decreasing), in lattice (x, y)."""
    steps = draw(
        st.lists(st.tuples(st.floats(-175.0, -5.0), st.floats(0.05, 2.0)), min_size=1, max_size=15)
    )
    pts = [START_XY]
    for degrees, length in steps:
        a = math.radians(degrees)
        x, y = pts[-1]
        pts.append((x + length * math.cos(a), y - length * math.sin(a) / SQRT3_2))
    return np.array(pts)


@st.composite
def gentle_curves(draw) -> np.ndarray:
    """Descending curves with no feature narrower than 2 l: long segments, turns <= 60 deg."""
    heading = draw(st.floats(-150.0, -30.0))
    pts = [START_XY]
    for turn, length in draw(
        st.lists(st.tuples(st.floats(-60.0, 60.0), st.floats(2.5, 5.0)), min_size=1, max_size=5)
    ):
        heading = min(-20.0, max(-160.0, heading + turn))
        a = math.radians(heading)
        x, y = pts[-1]
        pts.append((x + length * math.cos(a), y - length * math.sin(a) / SQRT3_2))
    return np.array(pts)


def placed(xy: np.ndarray, edge_length: float, start: np.ndarray) -> np.ndarray:
    """Lattice (x, y) -> (u, v) mm."""
    return to_uv(xy, edge_length, start)
