"""Every chain's curve from a mesh in the display frame (docs/frames.md "From a section to a
chain curve"), and the straight wall curves of a display without a model.

The chain planes are sectioned together (planner.display.slicing), then each section is
turned into its chain's curve and region (planner.display.regions). Stage 2 of
planner.display.stages; the budget fit (planner.display.fit) sections through here too.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
from shapely.geometry import box

from chainfold.planner import limits
from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import (
    CURVES_END,
    SLICE_END,
    ChainCurve,
    Progress,
    report,
)
from chainfold.planner.display.regions import FillMode, chain_curve
from chainfold.planner.display.slicing import bounding_diagonal, section_segments
from chainfold.planner.plan_model import DisplaySettings

__all__ = ["chain_curves", "iter_chain_curves", "wall_curves"]


def chain_curves(
    vertices,
    faces,
    settings: DisplaySettings,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    progress: Progress | None = None,
) -> list[ChainCurve]:
    """Every chain's curve from a mesh in the display frame.

    vertices : (n, 3) float in display mm; faces : (m, 3) int.
    """
    return list(iter_chain_curves(vertices, faces, settings, fill=fill, progress=progress))


def iter_chain_curves(
    vertices,
    faces,
    settings: DisplaySettings,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    chains: Sequence[int] | None = None,
    model_size: float | None = None,
    progress: Progress | None = None,
) -> Iterator[ChainCurve]:
    """The curves of ``chains`` (all for None), in that order, one at a time: the planes
    are sectioned together up front, each region is built when it is asked for.

    ``model_size`` (the diagonal of the whole model's bounding box, mm, which sets the
    section's tolerance and the gap that counts as closed) is needed when the mesh given
    is a part of the model: the curves are then the whole model's.
    """
    fill = FillMode.parse(fill)
    vertices = np.asanyarray(vertices, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        extent = float(np.abs(vertices).max(initial=0.0))
    limits.COORDINATE.check(  # docs/limits.md: a placement by 1e300 overflows on the way
        extent if np.isfinite(extent) else np.inf, "the placed model", verb="reaches"
    )
    xs = settings.chain_x()
    order = list(range(len(xs))) if chains is None else [int(j) for j in chains]
    report(progress, 0.0, "slicing")
    size = bounding_diagonal(vertices) if model_size is None else model_size
    sections = section_segments(vertices, faces, xs[order], size=size)
    gap = tol.SECTION_GAP * size
    for n, (j, segments) in enumerate(zip(order, sections, strict=True)):
        report(progress, SLICE_END + (CURVES_END - SLICE_END) * n / len(order), "chain curves")
        curve, warnings, region = chain_curve(segments, settings, gap=gap, fill=fill, chain_index=j)
        yield ChainCurve(j, float(xs[j]), curve, warnings, region)


def wall_curves(settings: DisplaySettings) -> list[ChainCurve]:
    """The straight wall curve S0 -> (s + l/2, -H) of every chain (a display without a model)."""
    u = settings.start_point[0]
    xs = settings.chain_x()
    # the region of an empty section: the wall band alone (docs/frames.md)
    band = box(min(0.0, u) - settings.edge_length, -settings.height, u, 0.0)
    return [
        ChainCurve(j, float(x), np.array([[u, 0.0], [u, -settings.height]]), (), band)
        for j, x in enumerate(xs)
    ]
