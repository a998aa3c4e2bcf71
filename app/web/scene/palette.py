"""Every colour the 3D view draws, with its meaning: the one table the scene and the legend use.

Each ``Entry`` names one role (a kind of particle, line or surface), its sRGB colours (a
particle role has its L and R shade) and the legend's words for it. The scene modules take
their constants from here (``geometry.PARTICLE_COLORS``, ``geometry.MISS_COLORS``,
``device_view.DEVICE_COLORS``, ``view.*_COLOR``), the legend lists the table in its order,
so nothing is drawn in a colour the legend does not explain.

The particle fills are chosen to stay apart for colour-blind viewers too: the miss grades
run from a light yellow (off by more than l) over red (more than 2 l) to charcoal
(overflow), beside the fold colours' orange and blue; the device state's L is a dark plum,
not a purple an overflow could be mistaken for. ``tests/app/web/test_viewer_palette.py``
measures every pair (CIE Lab distance under simulated protan-, deutan- and tritanopia).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Entry", "PALETTE", "color", "colors"]

RGB = tuple[int, int, int]


@dataclass(frozen=True)
class Entry:
    """One role: ``name``, its ``colors`` (L then R for a particle role), ``style`` ("fill"
    a particle or surface swatch, "line" a line colour) and the legend's ``meaning``."""

    name: str
    colors: tuple[RGB, ...]
    style: str
    meaning: str


#: In the legend's order: the plan's particles, the miss grades, the aids, the surroundings.
PALETTE: tuple[Entry, ...] = (
    Entry("fold.L", ((232, 118, 36),), "fill", "L fold: particle on the curve, folded left"),
    Entry("fold.R", ((38, 110, 214),), "fill", "R fold: particle on the curve, folded right"),
    Entry(
        "tail",
        ((243, 196, 158), (160, 190, 236)),
        "fill",
        "Tail (pale, L / R): folded below the display so every chain folds as many particles",
    ),
    Entry("spare", ((196, 196, 196),), "fill", "Spare: straight particles (Show spare)"),
    Entry(
        "miss.off",
        ((250, 240, 110), (240, 230, 40)),
        "fill",
        "Off (L / R): the chain misses its section by more than one particle edge l",
    ),
    Entry(
        "miss.far",
        ((215, 48, 39), (150, 10, 20)),
        "fill",
        "Far off (L / R): the chain misses its section by more than 2 l",
    ),
    Entry(
        "miss.overflow",
        ((85, 85, 85), (35, 35, 35)),
        "fill",
        "Overflow (L / R): the section is longer than the chain can fold",
    ),
    Entry("rung", ((70, 70, 70),), "line", "Rungs: the rigid edges between particles"),
    Entry(
        "curve", ((20, 150, 60),), "line", "Target curve: the model's section each chain follows"
    ),
    Entry("select", ((250, 200, 0),), "line", "Selected chain (Chain inspector)"),
    Entry(
        "lattice",
        ((150, 150, 150),),
        "line",
        "Lattice of the selected chain: where its particles can go",
    ),
    Entry(
        "alert",
        ((220, 30, 30),),
        "line",
        "Red outline / label: overflow, or a chain that cannot fold in this order (Forces)",
    ),
    Entry("brush", ((200, 40, 160),), "line", "Brush reach: where the brush last acted"),
    Entry(
        "device",
        ((110, 40, 120), (28, 160, 128), (150, 150, 168)),
        "fill",
        "Device state, L / R / straight (beside the plan, after Connect)",
    ),
    Entry(
        "model", ((185, 185, 200),), "fill", "The model (see-through; opaque beside the display)"
    ),
    Entry(
        "surface",
        ((210, 170, 110),),
        "fill",
        "Viewer camera: the display's surface as a viewer sees it, shaded",
    ),
    Entry("wall", ((236, 232, 224),), "fill", "The wall (light slab)"),
    Entry("rail", ((120, 120, 130),), "fill", "The rail the chains hang from"),
)

_BY_NAME = {entry.name: entry for entry in PALETTE}


def colors(name: str) -> tuple[RGB, ...]:
    """Every colour of the role ``name`` (KeyError for an unknown role)."""
    return _BY_NAME[name].colors


def color(name: str, index: int = 0) -> RGB:
    """The ``index``-th colour of the role ``name`` (0: the L shade of a particle role)."""
    return _BY_NAME[name].colors[index]
