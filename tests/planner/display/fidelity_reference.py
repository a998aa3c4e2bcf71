"""The fidelity figures computed the straightforward way (docs/plan-file.md "Fidelity").

Every curve sample's distance to every cell (shapely, no tree, no branch and bound), the
samples in a cell found by comparing cell ids as tuples: slow, and plainly what the
figures are defined to be. planner.display.fidelity must give the same figures; the tests
and the app benchmark compare the two. The definitions it shares with the planner (the
sampling, the front profile, the thick test, the gap closing) are tested on their own.
"""

from __future__ import annotations

import numpy as np
import shapely

from chainfold.planner import tolerances as tol
from chainfold.planner.display.fidelity import front_profile, thick_points
from chainfold.planner.display.strips import seen_region
from chainfold.planner.lattice.grid import Lattice
from chainfold.planner.lattice.metrics import sample_polyline
from chainfold.planner.plan_figures import ChainFidelity


def reference_distances(points, cells, lattice: Lattice) -> np.ndarray:
    """(n,) float: each point's distance to the nearest of the cells; with no cells, to S0."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(cells) == 0:
        return np.linalg.norm(points - lattice.start, axis=1)
    polygons = shapely.polygons(lattice.cell_vertices(cells))
    return shapely.distance(shapely.points(points)[:, None], polygons[None, :]).min(axis=1)


def reference_fidelity(curve, cells, lattice: Lattice, region=None, worst=None) -> ChainFidelity:
    """The figures of ``planner.display.fidelity.chain_fidelity``, every sample measured.

    The worst point is the first sample of the largest curve miss, or sample ``worst``
    (which must be one at which the miss is that largest: of equal misses the planner
    may name another)."""
    curve = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    l = lattice.edge_length
    samples = sample_polyline(curve, tol.ERROR_SAMPLE * l)
    ids = {tuple(c) for c in cells.tolist()}
    in_cell = np.array([tuple(c) in ids for c in lattice.cell_of(samples).tolist()], dtype=bool)
    distance = np.zeros(len(samples))
    distance[~in_cell] = reference_distances(samples[~in_cell], cells, lattice)
    if worst is None:
        worst = int(np.argmax(distance))
    assert distance[worst] == distance.max(), "sample worst is not one of the largest miss"
    has_region = region is not None and not region.is_empty
    seen = seen_region(region, l) if has_region else None
    line = curve if len(curve) > 1 else np.vstack([curve, curve])
    profile = seen if has_region else shapely.LineString(line)
    front = front_profile(profile, -float(np.ptp(curve[:, 1])), tol.FRONT_SAMPLE * l)
    front = front if len(front) else curve[:1]
    front_ids = [tuple(c) in ids for c in lattice.cell_of(front).tolist()]
    front_miss = float(np.where(front_ids, 0.0, reference_distances(front, cells, lattice)).max())
    thick_miss = outside = worst_thick = None
    if has_region:
        away = np.flatnonzero(~in_cell)
        if len(away) == 0:
            thick_miss, worst_thick = 0.0, True
        else:
            # one in every THICK_SAMPLE * l of the samples outside the cells is classified,
            # and the worst sample
            stride = max(int(round(tol.THICK_SAMPLE / tol.ERROR_SAMPLE)), 1)
            which = np.append(away[::stride], worst)
            thick = np.zeros(len(samples), dtype=bool)
            thick[which] = thick_points(seen, samples[which], l)
            worst_thick = bool(thick[worst])
            thick_miss = float(distance[thick].max()) if thick.any() else 0.0
        outside = 0.0
        if len(cells):
            centroids = lattice.cell_vertices(cells).mean(axis=1)
            outside = float(shapely.distance(shapely.points(centroids), region).max())
    return ChainFidelity(
        front_miss_mm=front_miss,
        curve_miss_mm=float(distance.max()),
        thick_miss_mm=thick_miss,
        outside_mm=outside,
        worst_point=samples[worst].copy(),
        worst_thick=worst_thick,
    )
