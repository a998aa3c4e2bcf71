"""An independent pinhole camera: the reference the viewer's framing and view aids are
checked against (app/web/scene computes the same projection its own way)."""

from __future__ import annotations

import numpy as np


def pinhole(pose, points, fov: float, aspect: float) -> np.ndarray:
    """(n, 2) NDC x, y of (n, 3) ``points`` seen by a camera at ``pose`` (position,
    look_at, up) with vertical field of view ``fov`` (radians) and width / height
    ``aspect``; every point must be in front of the camera."""
    eye, target = np.array(pose.position), np.array(pose.look_at)
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, pose.up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    rel = np.asarray(points, float) - eye
    z = rel @ f
    assert np.all(z > 0), "a point is behind the camera"
    t = np.tan(fov / 2)
    return np.stack([rel @ r / (z * t * aspect), rel @ u / (z * t)], axis=1)


def box_corners(lo, hi) -> np.ndarray:
    """(8, 3) corners of the axis-aligned box from ``lo`` to ``hi``."""
    return np.array([[(lo, hi)[i >> k & 1][k] for k in range(3)] for i in range(8)], float)
