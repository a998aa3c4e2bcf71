"""The planned display as meshes, for an architect's own tools (``chainfold export``).

Two meshes in the display frame (mm; docs/frames.md "The display frame"), pure arrays:

- ``particle_plates``: every particle as a solid plate, its polygon in the chain plane
  (a triangle for 'L'/'R', the quad of a straight 'S' particle) extruded across the plane by
  a thickness, closed (two caps and the side walls), outward-facing;
- ``display_surface``: the surface a viewer sees, one sheet joining each chain's front-most
  profile to its neighbour's: at heights every half particle, from the rail down to the
  lowest particle of any chain, the largest u (distance from the wall) of the chain's
  particles at that height (the wall, u = 0, where a chain has nothing), triangulated
  between neighbouring chains.

A chain-plane point (u, v) of chain j is (x_j, u, v) in the display frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.planner.plan_model import DisplayPlan

__all__ = ["Mesh", "display_surface", "particle_plates", "plate_thickness"]


@dataclass(frozen=True)
class Mesh:
    """vertices (n, 3) float mm, faces (m, 3) int, counter-clockwise seen from outside."""

    vertices: np.ndarray
    faces: np.ndarray


def plate_thickness(plan: DisplayPlan) -> float:
    """The plates' thickness across the chain plane: a quarter of the particle edge, and
    never more than 80 % of the pitch (neighbouring chains' plates stay apart)."""
    thickness = 0.25 * plan.edge_length
    if plan.display is not None:
        thickness = min(thickness, 0.8 * plan.display.pitch)
    return thickness


def particle_plates(plan: DisplayPlan, thickness: float | None = None) -> Mesh:
    """Every particle of every chain as a closed plate (``thickness`` mm across its chain
    plane, default ``plate_thickness``): 8 triangles for a folded particle, 12 for a
    straight one.

    >>> from chainfold.planner.display.stages import plan_chains
    >>> from chainfold.planner.plan_model import DisplaySettings
    >>> s = DisplaySettings(chains=1, particles_per_chain=6, height=40.0)
    >>> drop = np.array([s.start_point, s.start_point + (0.0, -30.0)])
    >>> plan = plan_chains([drop], s, planner="paper")
    >>> folded = sum(f != "S" for f in plan.chains[0].folds)
    >>> len(particle_plates(plan).faces) == 8 * folded + 12 * (6 - folded)
    True
    """
    half = 0.5 * (plate_thickness(plan) if thickness is None else thickness)
    vertices, faces, count = [], [], 0
    for chain in plan.chains:
        for polygon in chain.vertices:
            polygon = _counter_clockwise(np.asarray(polygon, dtype=np.float64))
            k = len(polygon)
            front = _at(chain.x + half, polygon)  # the +X cap
            back = _at(chain.x - half, polygon)
            vertices += [front, back]
            # a counter-clockwise (u, v) = (Y, Z) polygon faces Y x Z = +X: the front cap as it
            # is, the back cap reversed, each side wall turned away from the polygon
            caps = [(0, i, i + 1) for i in range(1, k - 1)]  # a fan over a convex polygon
            plate = list(caps)
            plate += [(k + a, k + c, k + b) for a, b, c in caps]
            for i in range(k):
                j = (i + 1) % k
                plate += [(i, k + j, j), (i, k + i, k + j)]
            faces.append(np.asarray(plate, dtype=np.int64) + count)
            count += 2 * k
    if not faces:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return Mesh(np.vstack(vertices), np.vstack(faces))


def _counter_clockwise(polygon: np.ndarray) -> np.ndarray:
    """The polygon's (u, v) corners counter-clockwise (positive area)."""
    u, v = polygon[:, 0], polygon[:, 1]
    area = np.dot(u, np.roll(v, -1)) - np.dot(np.roll(u, -1), v)
    return polygon if area >= 0 else polygon[::-1]


def _at(x: float, uv: np.ndarray) -> np.ndarray:
    out = np.empty((len(uv), 3))
    out[:, 0], out[:, 1:] = x, uv
    return out


def front_profile(polygons, heights: np.ndarray) -> np.ndarray:
    """(k,) the largest u of ``polygons`` (each (n, 2) convex, in (u, v)) on each horizontal
    line v = heights[i]; 0 (the wall) where none reaches that height.

    >>> square = np.array([[1.0, 0.0], [3.0, 0.0], [3.0, -2.0], [1.0, -2.0]])
    >>> front_profile([square], np.array([-1.0, -3.0])).tolist()
    [3.0, 0.0]
    """
    heights = np.asarray(heights, dtype=np.float64)
    best = np.zeros(len(heights))
    by_size: dict[int, list] = {}
    for polygon in polygons:  # stacked per vertex count (triangles, quads): one numpy step each
        if len(polygon):
            by_size.setdefault(len(polygon), []).append(polygon)
    if not by_size or not len(heights):
        return best
    edges = []
    for group in by_size.values():
        p = np.asarray(group, dtype=np.float64)  # (P, n, 2)
        edges.append(np.stack([p, np.roll(p, -1, axis=1)], axis=2).reshape(-1, 2, 2))
    e = np.concatenate(edges)  # every edge once: (E, 2 ends, 2)
    (au, av), (bu, bv) = e[:, 0].T, e[:, 1].T
    low, high = np.minimum(av, bv), np.maximum(av, bv)
    # the heights each edge crosses, found by bisection in the sorted heights
    order = np.argsort(heights)
    sorted_h = heights[order]
    first = np.searchsorted(sorted_h, low, side="left")
    count = np.searchsorted(sorted_h, high, side="right") - first
    if count.max(initial=0) <= 0:
        return best
    slot = first[:, None] + np.arange(count.max())  # (E, m) candidate sorted indices
    hit = slot < (first + count)[:, None]
    edge, slot = np.nonzero(hit)[0], slot[hit]
    h = sorted_h[slot]
    flat = bv[edge] == av[edge]
    span = np.where(flat, 1.0, bv[edge] - av[edge])
    t = np.clip((h - av[edge]) / span, 0.0, 1.0)
    u = np.where(flat, np.maximum(au[edge], bu[edge]), au[edge] + t * (bu[edge] - au[edge]))
    np.maximum.at(best, order[slot], u)
    return best


def display_surface(plan: DisplayPlan, step: float | None = None) -> Mesh:
    """The sheet a viewer sees (module doc), sampled every ``step`` mm of height (default
    half a particle edge); its faces face the viewer (+Y)."""
    if not plan.chains:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    step = 0.5 * plan.edge_length if step is None else step
    lowest = min(
        (float(np.concatenate(c.vertices)[:, 1].min()) for c in plan.chains if len(c.vertices)),
        default=0.0,
    )
    heights = np.arange(0.0, lowest - step, -step)
    if len(heights) < 2:
        heights = np.array([0.0, -step])
    columns = [front_profile(chain.vertices, heights) for chain in plan.chains]
    chains = sorted(range(len(plan.chains)), key=lambda j: plan.chains[j].x)
    rows, k = len(chains), len(heights)
    vertices = np.empty((rows, k, 3))
    for r, j in enumerate(chains):
        vertices[r, :, 0] = plan.chains[j].x
        vertices[r, :, 1] = columns[j]
        vertices[r, :, 2] = heights
    if rows < 2:  # one chain: a sheet of the profile's width in X
        half = 0.5 * plate_thickness(plan)
        vertices = np.stack([vertices[0], vertices[0]])
        vertices[0, :, 0] -= half
        vertices[1, :, 0] += half
        rows = 2
    index = np.arange(rows * k).reshape(rows, k)
    a, b = index[:-1, :-1], index[1:, :-1]  # chain r and r + 1 at height i
    c, d = index[1:, 1:], index[:-1, 1:]  # the same one step down
    # X grows from r to r + 1 and Z falls from i to i + 1: (a, b, d) and (b, c, d) face +Y
    faces = np.concatenate([np.stack([a, b, d], -1), np.stack([b, c, d], -1)]).reshape(-1, 3)
    return Mesh(vertices.reshape(-1, 3), faces)
