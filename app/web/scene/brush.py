"""The brush's reach drawn in the scene: a ring of its radius where it last acted.

A stroke moves every curve point within ``radius`` (3D distance) of its point
(planner.display.edits.BrushStroke); the ring is that sphere's cut by the plane
parallel to the wall through the point, so it shows which chains and how much of
their height one click reaches. ``ring_segments`` is pure; ``BrushRing`` writes
``/brush``.
"""

from __future__ import annotations

import numpy as np
import viser

from chainfold.app.web.scene import palette

__all__ = ["BRUSH_COLOR", "BrushRing", "ring_segments"]

BRUSH_COLOR = palette.color("brush")


def ring_segments(x: float, u: float, v: float, radius: float, count: int = 64) -> np.ndarray:
    """(count, 2, 3) segments of the circle of ``radius`` about (x, u, v) in the plane Y = u."""
    t = np.linspace(0.0, 2 * np.pi, count + 1)
    points = np.stack([x + radius * np.cos(t), np.full_like(t, u), v + radius * np.sin(t)], 1)
    return np.stack([points[:-1], points[1:]], axis=1)


class BrushRing:
    """Shows (``show``) or hides (``hide``) the ring and its label."""

    def __init__(self, server: viser.ViserServer) -> None:
        self._scene = server.scene

    def show(self, x: float, u: float, v: float, radius: float, text: str) -> None:
        self._scene.add_line_segments(
            "/brush/ring",
            ring_segments(x, u, v, radius),
            BRUSH_COLOR,
            thickness=2.5,
            thickness_units="screen",
        )
        self._scene.add_label(
            "/brush/label", text, position=(x - radius, u, v), anchor="center-left"
        )

    def hide(self) -> None:
        self._scene.remove_by_name("/brush")
