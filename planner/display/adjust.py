"""A user's fine adjustment of a placed model: offset, rotation and scale about its centre.

The automatic placement (planner.display.placement: up, front, fit, depth scale) puts the
model in the display; the adjustment then moves it by ``offset`` mm, turns it by
Euler angles (degrees, about display X, then Y, then Z) and scales it uniformly,
both about the centre of its placed bounding box, so the numeric fields and the
gizmo on the model mean the same thing. Pure numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.planner.errors import InputError

__all__ = ["Adjust", "adjust_matrix", "euler_deg_from_matrix", "rotation_from_euler_deg"]


@dataclass(frozen=True)
class Adjust:
    """offset (3,) mm, rotation_deg (3,) Euler X-Y-Z in degrees, scale > 0."""

    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("offset", "rotation_deg"):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 3 or not np.all(np.isfinite(value)):
                raise InputError(f"{name.replace('_deg', '')} needs three finite numbers")
            object.__setattr__(self, name, value)
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"scale must be a positive number, got {self.scale!r}")
        object.__setattr__(self, "scale", float(self.scale))

    @property
    def is_identity(self) -> bool:
        return self == Adjust()


def rotation_from_euler_deg(angles) -> np.ndarray:
    """(3, 3) rotation Rz(c) @ Ry(b) @ Rx(a) for angles (a, b, c) in degrees."""
    a, b, c = np.deg2rad(np.asarray(angles, dtype=np.float64))
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rz @ ry @ rx


def euler_deg_from_matrix(rotation) -> tuple[float, float, float]:
    """The angles (a, b, c) in degrees of ``rotation_from_euler_deg`` for a (3, 3) rotation."""
    r = np.asarray(rotation, dtype=np.float64)
    b = -np.arcsin(np.clip(r[2, 0], -1.0, 1.0))
    if abs(r[2, 0]) < 1 - 1e-12:
        a = np.arctan2(r[2, 1], r[2, 2])
        c = np.arctan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put the whole turn into a
        a = np.arctan2(-r[1, 2], r[1, 1])
        c = 0.0
    return tuple(float(np.rad2deg(x)) for x in (a, b, c))


def adjust_matrix(adjust: Adjust, centre) -> np.ndarray:
    """(4, 4): translate by offset, rotate and scale about ``centre`` (3,) mm."""
    centre = np.asarray(centre, dtype=np.float64).reshape(3)
    m = np.eye(4)
    m[:3, :3] = rotation_from_euler_deg(adjust.rotation_deg) * adjust.scale
    m[:3, 3] = centre + np.asarray(adjust.offset) - m[:3, :3] @ centre
    return m
