"""Pure geometry of the 3D scene: plan -> arrays in the display frame (mm).

A chain-plane point (u, v) of chain j sits at (x_j, u, v) in the display frame
(docs/frames.md "The display frame"). Every particle becomes a quad [A, B, B', A']
(a folded particle repeats its corner), so one code path draws the plan and the
fold animation. No viser here; ``scene_view`` sends what these functions return.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from chainfold.app.web.scene import palette
from chainfold.planner.display.fidelity import chain_miss_mm
from chainfold.planner.lattice.grid import Lattice
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings

__all__ = [
    "PARTICLE_COLORS",
    "Box",
    "MISS_COLORS",
    "chain_colors",
    "chain_quads",
    "drawn_plan",
    "curve_segments",
    "lattice_segments",
    "outline_segments",
    "miss_grade",
    "particle_colors",
    "quad_mesh",
    "rung_segments",
    "to_display",
    "wall_and_rail",
]

#: sRGB colour of a particle by (role, fold), from the scene's palette (scene/palette.py).
#: Curve particles are saturated, the tail (folded below the display) is pale, spare
#: (straight) particles are grey.
PARTICLE_COLORS: dict[tuple[str, str], tuple[int, int, int]] = {
    ("curve", "L"): palette.color("fold.L"),
    ("curve", "R"): palette.color("fold.R"),
    ("tail", "L"): palette.color("tail", 0),
    ("tail", "R"): palette.color("tail", 1),
    ("spare", "S"): palette.color("spare"),
    ("curve", "S"): palette.color("spare"),
    ("tail", "S"): palette.color("spare"),
}


def to_display(x: float, uv: np.ndarray) -> np.ndarray:
    """(..., 2) chain-plane points (u, v) of the chain at X = x -> (..., 3) display points."""
    uv = np.asarray(uv, dtype=np.float64)
    out = np.empty(uv.shape[:-1] + (3,))
    out[..., 0] = x
    out[..., 1:] = uv
    return out


# Rows of a particle's vertices that make its quad: 'L' (A, B, B') -> [A, B, B', A],
# 'R' (A, B, A') -> [A, B, B, A'], 'S' (A, B, B', A') as it is.
_QUAD_ROWS = {"L": (0, 1, 2, 0), "R": (0, 1, 1, 2), "S": (0, 1, 2, 3)}


def drawn_plan(plan: DisplayPlan, include_spare: bool = False) -> DisplayPlan:
    """``plan`` with only the particles the scene draws: the straight (spare) ones left out
    unless ``include_spare``, as ``chain_quads`` does (they hang plumb below the last fold)."""
    if include_spare:
        return plan
    chains = []
    for chain in plan.chains:
        keep = [k for k, fold in enumerate(chain.folds) if fold != "S"]
        chains.append(
            replace(
                chain,
                folds=tuple(chain.folds[k] for k in keep),
                roles=tuple(chain.roles[k] for k in keep),
                vertices=tuple(chain.vertices[k] for k in keep),
            )
        )
    return replace(plan, chains=tuple(chains))


def chain_quads(chain: ChainPlan, include_spare: bool = True) -> tuple[np.ndarray, list[int]]:
    """Every drawn particle of a chain as a quad [A, B, B', A'] (k, 4, 2) and its indices.

    'L' (A, B, B') becomes [A, B, B', A]; 'R' (A, B, A') becomes [A, B, B, A'].
    All particles are gathered in one numpy step from their stacked vertices.
    """
    folds = chain.folds
    keep = [k for k, fold in enumerate(folds) if include_spare or fold != "S"]
    if not keep:
        return np.zeros((0, 4, 2)), keep
    points = np.concatenate(chain.vertices, dtype=np.float64)
    lengths = np.fromiter(map(len, chain.vertices), np.int64, len(chain.vertices))
    starts = np.cumsum(lengths) - lengths
    rows = np.array([_QUAD_ROWS[folds[k]] for k in keep]) + starts[keep][:, None]
    return points[rows], keep


#: Colouring by miss (docs/app.md "Colours"): the curve particles of a chain that follows
#: its section within l keep their fold colours; a chain that misses by more than l is
#: yellow, by more than 2 l red, an overflowing chain charcoal ('L' lighter, 'R' darker).
MISS_COLORS: dict[str, dict[str, tuple[int, int, int]]] = {
    grade: {"L": palette.color(f"miss.{grade}", 0), "R": palette.color(f"miss.{grade}", 1)}
    for grade in ("off", "far", "overflow")
}


def miss_grade(chain: ChainPlan, edge_length: float) -> str:
    """ "overflow", "far" (misses by more than 2 l), "off" (more than l) or "close"; the
    miss is planner.display.fidelity.chain_miss_mm (the front and thick-feature miss)."""
    if chain.status == "overflow":
        return "overflow"
    miss = chain_miss_mm(chain)
    if miss > 2 * edge_length:
        return "far"
    if miss > edge_length:
        return "off"
    return "close"


def chain_colors(chain: ChainPlan, keep, by: str, edge_length: float) -> np.ndarray:
    """(k, 3) uint8: the colours of a chain's particles ``keep`` (indices), by "fold"
    (role and fold side) or by "miss" (the chain's grade for its curve particles)."""
    roles = [chain.roles[k] for k in keep]
    folds = [chain.folds[k] for k in keep]
    colors = particle_colors(roles, folds)
    grade = miss_grade(chain, edge_length) if by == "miss" else "close"
    if grade == "close":
        return colors
    for n, (role, fold) in enumerate(zip(roles, folds, strict=True)):
        if role == "curve" and fold in "LR":
            colors[n] = MISS_COLORS[grade][fold]
    return colors


def particle_colors(roles, folds) -> np.ndarray:
    """(k, 3) uint8 sRGB colour of each particle from its role and fold."""
    return np.array(
        [PARTICLE_COLORS[(r, f)] for r, f in zip(roles, folds, strict=True)], dtype=np.uint8
    ).reshape(-1, 3)


def quad_mesh(x: float, quads: np.ndarray, colors: np.ndarray):
    """One mesh of many quads in the plane X = x.

    quads : (k, 4, 2) float, colors : (k, 3) uint8 -> (vertices (4k, 3), faces (2k, 3),
    vertex colours (4k, 3), normals (4k, 3)). Each quad is split along A-B'.
    """
    quads = np.asarray(quads, dtype=np.float64)
    k = len(quads)
    vertices = to_display(x, quads.reshape(-1, 2))
    base = 4 * np.arange(k)[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0)
    vertex_colors = np.repeat(np.asarray(colors, dtype=np.uint8).reshape(-1, 3), 4, axis=0)
    normals = np.zeros_like(vertices)
    normals[:, 0] = 1.0
    return vertices, faces, vertex_colors, normals


def rung_segments(x: float, quads: np.ndarray) -> np.ndarray:
    """(k + 1, 2, 3): every entry rung A-B of the quads and the last exit rung A'-B'."""
    quads = np.asarray(quads, dtype=np.float64)
    if len(quads) == 0:
        return np.zeros((0, 2, 3))
    rungs = np.concatenate([quads[:, [0, 1]], quads[-1:, [3, 2]]], axis=0)
    return to_display(x, rungs)


def outline_segments(x: float, quads: np.ndarray) -> np.ndarray:
    """(4k, 2, 3): the four edges of every quad, for highlighting a chain."""
    quads = np.asarray(quads, dtype=np.float64)
    edges = np.stack([quads, np.roll(quads, -1, axis=1)], axis=2)  # (k, 4, 2, 2)
    return to_display(x, edges.reshape(-1, 2, 2))


#: The true section curve is drawn this far (mm) in front of its chain's plane, beside
#: the particles rather than inside their mesh.
CURVE_BESIDE_MM = 0.3


def curve_segments(x: float, curve: np.ndarray) -> np.ndarray:
    """(m - 1, 2, 3): the segments of a chain's curve (m, 2) in the plane X = x."""
    c = np.asarray(curve, dtype=np.float64)
    if len(c) < 2:
        return np.zeros((0, 2, 3))
    return to_display(x, np.stack([c[:-1], c[1:]], axis=1))


def lattice_segments(settings: DisplaySettings, x: float, u_max: float, v_min: float):
    """(n, 2, 3): the chain lattice's edges over u in [B_u, u_max], v in [v_min, 0].

    The lattice of docs/planning.md "The lattice", drawn over the part of the chain's
    plane its particles can reach, for the chain inspector.
    """
    lattice = Lattice.from_start(settings.start_point, settings.edge_length)
    l, h = lattice.edge_length, lattice.h
    rows = int(np.ceil(-v_min / h)) + 1
    cols = int(np.ceil((u_max - lattice.origin[0]) / l)) + 2
    j = np.arange(rows + 1)
    i = np.arange(-rows // 2 - 1, cols + 1)
    ii, jj = np.meshgrid(i, j, indexing="ij")
    ij = np.stack([ii.ravel(), jj.ravel()], axis=1)
    segments = []
    for step in ([1, 0], [0, 1], [-1, 1]):  # horizontal and the two slanting families
        a = lattice.to_uv(ij)
        b = lattice.to_uv(ij + step)
        segments.append(np.stack([a, b], axis=1))
    seg = np.concatenate(segments)
    lo_u = lattice.origin[0] - l / 2
    inside = (
        (seg[..., 0].min(axis=1) >= lo_u - 1e-9)
        & (seg[..., 0].max(axis=1) <= u_max + 1e-9)
        & (seg[..., 1].min(axis=1) >= v_min - 1e-9)
        & (seg[..., 1].max(axis=1) <= 1e-9)
    )
    return to_display(x, seg[inside])


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in the display frame: centre (3,) and size (3,) in mm."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]


def wall_and_rail(settings: DisplaySettings) -> tuple[Box, Box]:
    """The wall (plane Y = 0, a thin slab behind it) and the rail along X at Z = 0."""
    l, s = settings.edge_length, settings.bracket_standoff
    margin = max(settings.pitch, l) * 2
    width = settings.width + 2 * margin
    height = settings.height + 2 * margin
    thick = max(l * 0.2, 1.0)
    wall = Box((0.0, -thick / 2, -settings.height / 2), (width, thick, height))
    rail_depth = s + l + l / 2
    rail = Box((0.0, rail_depth / 2, l * 0.3), (settings.width + margin, rail_depth, l * 0.6))
    return wall, rail
