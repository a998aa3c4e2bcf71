"""How well a chain follows its curve: Hausdorff error, particle and turn counts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from chainfold.planner import tolerances as tol
from chainfold.planner.lattice.grid import Lattice, cell_keys


@dataclass(frozen=True)
class ChainMetrics:
    """Figures of one planned chain.

    particles: folded particles used; left / right: of which 'L' / 'R';
    switches: places where consecutive folds change side (L->R or R->L);
    net_turn_deg: total turn of the chain, 60 * (left - right);
    error_mm: directed Hausdorff distance from the curve to the chain.
    """

    particles: int
    left: int
    right: int
    switches: int
    net_turn_deg: float
    error_mm: float


def sample_polyline(curve, spacing: float) -> np.ndarray:
    """(M, 2) polyline -> (n, 2) points at most ``spacing`` apart, vertices included.

    Segment s of length L_s gives P_s = max(ceil(L_s / spacing), 1) points
    curve[s] + (m / P_s) (curve[s + 1] - curve[s]), m = 0 .. P_s - 1; the last vertex ends.
    """
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    if len(curve) < 2:
        return curve.copy()
    seg = np.diff(curve, axis=0)
    length = np.sqrt(seg[:, 0] * seg[:, 0] + seg[:, 1] * seg[:, 1])
    pieces = np.maximum(np.ceil(length / spacing).astype(np.int64), 1)
    total = int(pieces.sum())
    # m / P_s for every point, by columns (a gather of whole rows is several times slower)
    frac = (np.arange(total) - np.repeat(np.cumsum(pieces) - pieces, pieces)) / np.repeat(
        pieces, pieces
    )
    points = np.empty((total + 1, 2))
    for axis in (0, 1):
        points[:-1, axis] = (
            np.repeat(curve[:-1, axis], pieces) + np.repeat(seg[:, axis], pieces) * frac
        )
    points[-1] = curve[-1]
    return points


def directed_hausdorff(curve, triangles, spacing: float | None = None) -> float:
    """Largest distance (mm) from a point of ``curve`` to the union of ``triangles``.

    curve : (M, 2) float; triangles : (K, 3, 2) float. The curve is sampled every
    ``spacing`` mm (default ERROR_SAMPLE * edge length), so the value is exact to
    within spacing / 2. With no triangles the chain is its bracket alone and the
    distance is measured to the curve's first point.
    """
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    triangles = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 2)
    if len(triangles) == 0:
        return float(np.max(np.linalg.norm(curve - curve[0], axis=1)))
    if spacing is None:
        spacing = tol.ERROR_SAMPLE * float(np.linalg.norm(triangles[0, 0] - triangles[0, 1]))
    points = shapely.points(sample_polyline(curve, spacing))
    tree = shapely.STRtree(shapely.polygons(triangles))
    _, distance = tree.query_nearest(points, return_distance=True, all_matches=False)
    return float(np.max(distance))


def lattice_hausdorff(curve, cells, lattice: Lattice, spacing: float | None = None) -> float:
    """``directed_hausdorff`` from ``curve`` to the lattice cells ``cells`` (K, 3) int.

    The same figure, found faster: a curve sample inside a planned cell is at
    distance 0, and which cell a sample lies in is one floor per coordinate, so
    only the few samples outside every planned cell are measured with a tree.
    """
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    if len(cells) == 0:
        return directed_hausdorff(curve, np.zeros((0, 3, 2)))
    if spacing is None:
        spacing = tol.ERROR_SAMPLE * lattice.edge_length
    samples = sample_polyline(curve, spacing)
    outside = np.flatnonzero(~np.isin(cell_keys(lattice.cell_of(samples)), cell_keys(cells)))
    if len(outside) == 0:
        return 0.0
    tree = shapely.STRtree(shapely.polygons(lattice.cell_vertices(cells)))
    return _largest_distance(tree, samples, outside, spacing)


#: Samples measured exactly at first, one in this many along each stretch outside the cells.
_COARSE_STRIDE = 16


def _largest_distance(tree, samples: np.ndarray, which: np.ndarray, spacing: float) -> float:
    """Max distance from ``samples[which]`` to the geometries of ``tree``.

    Consecutive samples are at most ``spacing`` apart and distance is 1-Lipschitz,
    so after measuring every _COARSE_STRIDE-th sample of each run of consecutive
    indices, a sample ``n`` steps after a measured one is within n * spacing of it;
    only samples whose bound could beat the best so far are measured too.
    """

    def measure(index: np.ndarray) -> np.ndarray:
        points = shapely.points(samples[index])
        return tree.query_nearest(points, return_distance=True, all_matches=False)[1]

    run_start = np.concatenate([[True], np.diff(which) != 1])
    first = np.maximum.accumulate(np.where(run_start, np.arange(len(which)), 0))
    step = np.arange(len(which)) - first
    coarse = (step % _COARSE_STRIDE == 0) | np.concatenate([run_start[1:], [True]])
    d_coarse = measure(which[coarse])
    best = float(d_coarse.max())
    last = np.maximum.accumulate(np.where(coarse, np.arange(len(which)), 0))
    known = np.zeros(len(which))
    known[coarse] = d_coarse
    bound = known[last] + (np.arange(len(which)) - last) * spacing
    candidates = np.flatnonzero(~coarse & (bound > best))
    if len(candidates):
        best = max(best, float(measure(which[candidates]).max()))
    return best


def chain_metrics(curve, folds, triangles) -> ChainMetrics:
    """Figures of a chain planned along ``curve`` with ``folds`` and ``triangles``."""
    folds = np.asarray(tuple(folds), dtype="<U1")
    folded = folds[folds != "S"]
    left = int(np.count_nonzero(folded == "L"))
    right = int(np.count_nonzero(folded == "R"))
    return ChainMetrics(
        particles=len(folded),
        left=left,
        right=right,
        switches=int(np.count_nonzero(folded[1:] != folded[:-1])),
        net_turn_deg=60.0 * (left - right),
        error_mm=directed_hausdorff(curve, triangles),
    )
