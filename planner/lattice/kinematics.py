"""Forward kinematics of a chain (docs/planning.md "Forward kinematics").

A rung is its right end B and the vector r = A - B to its left end. Each particle
turns r by its fold angle (+phi for 'L', -phi for 'R', 0 for 'S') and moves B by
r times a complex factor that depends on the fold and phi alone ('L', 'R'), or
straight down by l ('S': an unfolded particle is a hinged parallelogram and hangs
plumb), so the whole chain is a cumulative product and a cumulative sum: no Python
loop per particle. Points are complex numbers u + iv internally.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.planner.errors import InputError
from chainfold.planner.lattice.grid import check_edge_length

FULL_FOLD_DEG = 60.0

_SIGN = {"L": 1.0, "R": -1.0, "S": 0.0}
_KIND = {"L": 0, "R": 1, "S": 2}  # the rows contract_vertices takes per fold


@dataclass(frozen=True)
class ChainPose:
    """The pose of a chain.

    folds : tuple of 'L' / 'R' / 'S', one per particle.
    rungs : (K + 1, 2, 2) float, every rung's [left end A, right end B], bracket first.
    quads : (K, 4, 2) float, every particle's [A, B, B', A'] (entry left, entry
        right, exit right, exit left); a fully folded particle repeats its corner.
    phi : (K,) float, each particle's fold angle in degrees (0 for 'S').
    """

    folds: tuple[str, ...]
    rungs: np.ndarray
    quads: np.ndarray
    phi: np.ndarray

    def contract_vertices(self) -> list[np.ndarray]:
        """The plan file's "vertices" per particle: (3, 2) for 'L'/'R', (4, 2) for 'S'.

        'L': [A, B, B'], 'R': [A, B, A'], 'S': [A, B, B', A'] (docs/plan-file.md). Each is
        a row of one new array per kind (views, made by one gather per kind).
        """
        kinds = np.array([_KIND[f] for f in self.folds], dtype=np.int64)
        left, right, straight = (
            self.quads[:, [0, 1, 2]],
            self.quads[:, [0, 1, 3]],
            self.quads.copy(),
        )
        rows = (left, right, straight)
        return [rows[kind][k] for k, kind in enumerate(kinds.tolist())]

    def left_edges(self) -> np.ndarray:
        """(K, 2, 2) float: each particle's left flexible edge A -> A'."""
        return self.quads[:, [0, 3]]

    def right_edges(self) -> np.ndarray:
        """(K, 2, 2) float: each particle's right flexible edge B -> B'."""
        return self.quads[:, [1, 2]]


def bracket_rung(start, edge_length: float) -> np.ndarray:
    """(2, 2) float: the bracket rung [A, B] = [S0 + (l/2, 0), S0 - (l/2, 0)]."""
    start = np.asarray(start, dtype=np.float64).reshape(2)
    half = np.array([edge_length / 2, 0.0])
    return np.stack([start + half, start - half])


def forward(folds, edge_length, start, phi=None, rung=None) -> ChainPose:
    """Pose of a chain hanging from its bracket rung.

    Parameters
    ----------
    folds : sequence of 'L' / 'R' / 'S'
    edge_length : float, l in mm
    start : (2,) float, S0 (the bracket rung's midpoint)
    phi : None, float or (K,) float
        Fold angle of every particle in degrees, 0..60 (60 is the full fold);
        ignored for 'S'. None folds every 'L'/'R' fully.
    rung : None or (2, 2) float
        Start from this rung [A, B] instead of the bracket rung.
    """
    l = check_edge_length(edge_length)
    folds = _check_folds(folds)
    sign = np.array([_SIGN[f] for f in folds], dtype=np.float64)
    angle = _fold_angles(phi, len(folds), sign)
    rung = bracket_rung(start, l) if rung is None else np.asarray(rung, dtype=np.float64)
    a0, b0 = complex(*rung[0]), complex(*rung[1])
    r0 = a0 - b0
    rad = np.deg2rad(angle)
    turn = np.exp(1j * sign * rad)  # r_{k+1} = r_k * turn_k
    r = r0 * np.concatenate([[1.0], np.cumprod(turn)])  # (K + 1,)
    step = np.where(sign == 0, -1j * l, r[:-1] * _right_end_step(sign, rad))  # B_{k+1} - B_k
    b = b0 + np.concatenate([[0.0], np.cumsum(step)])
    a = b + r
    rungs = np.stack([_xy(a), _xy(b)], axis=1)
    quads = np.stack([_xy(a[:-1]), _xy(b[:-1]), _xy(b[1:]), _xy(a[1:])], axis=1)
    return ChainPose(folds=folds, rungs=rungs, quads=quads, phi=angle)


def particle_vertices(folds, edge_length, start) -> list[np.ndarray]:
    """The plan file's "vertices" of every particle of a fully folded chain."""
    return forward(folds, edge_length, start).contract_vertices()


def _right_end_step(sign: np.ndarray, rad: np.ndarray) -> np.ndarray:
    """Complex factor c with B' - B = r * c for each 'L' / 'R' particle.

    ('S' hangs plumb, B' = B + (0, -l), whatever r; ``forward`` takes that case.)
    'L': B' = B + rot(phi/2)(l*w): c = exp(i(phi/2 - 90 deg)).
    'R': B' = A' - rot(-phi)(r), A' = A + rot(-phi/2)(l*w):
         c = 1 + exp(-i(phi/2 + 90 deg)) - exp(-i phi).
    """
    left = np.exp(1j * (rad / 2 - np.pi / 2))
    right = 1 + np.exp(-1j * (rad / 2 + np.pi / 2)) - np.exp(-1j * rad)
    return np.where(sign > 0, left, right)


def _check_folds(folds) -> tuple[str, ...]:
    folds = tuple(folds)
    for k, fold in enumerate(folds):
        if fold not in _SIGN:
            raise InputError(f"particle {k}: fold must be 'L', 'R' or 'S', got {fold!r}")
    return folds


def _fold_angles(phi, count: int, sign: np.ndarray) -> np.ndarray:
    if phi is None:
        angle = np.full(count, FULL_FOLD_DEG)
    else:
        angle = np.broadcast_to(np.asarray(phi, dtype=np.float64), (count,)).copy()
        if not np.all(np.isfinite(angle)) or np.any((angle < 0) | (angle > FULL_FOLD_DEG)):
            raise InputError("fold angles must lie between 0 and 60 degrees")
    angle[sign == 0] = 0.0
    return angle


def _xy(z: np.ndarray) -> np.ndarray:
    return np.stack([z.real, z.imag], axis=-1)
