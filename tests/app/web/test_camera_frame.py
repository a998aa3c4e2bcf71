"""camera.frame: the least distance at which every point is in view, in closed form for the
views with a free eye height, against the bisection that tries distances by projecting the
points (ground truth: ``project``, the pinhole model the browser's camera follows)."""

from __future__ import annotations

import numpy as np
import pytest

from chainfold.app.web.scene import camera
from chainfold.app.web.scene.camera import FILL, FRAME_PRECISION, frame, project


def _distance(pose) -> float:
    return float(np.linalg.norm(np.subtract(pose.position, pose.look_at)))


def _holds(pose, points, fov, aspect, share) -> bool:
    """Whether every point projects in front of the eye and within FILL of the free canvas."""
    ndc, depth = project(points, pose, fov, aspect)
    half = (1.0 - share) * FILL
    across = np.abs(ndc[:, 0] + share) <= half
    return bool(np.all(depth > 0) and np.all(across) and np.all(np.abs(ndc[:, 1]) <= FILL))


@pytest.mark.parametrize("view", ["fit", "side", "viewer"])
@pytest.mark.parametrize("seed", range(8))
def test_the_closed_form_distance_is_the_bisection_s(view, seed, monkeypatch):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-500, 0, 3)
    hi = lo + rng.uniform(1, 800, 3)
    points = rng.uniform(lo, hi, (40, 3))
    fov, aspect, share = np.deg2rad(rng.uniform(10, 70)), rng.uniform(0.5, 2.5), rng.uniform(0, 0.4)
    fast = frame(lo, hi, view, fov, aspect, share, points)
    monkeypatch.setattr(camera, "_least_distance", lambda *args: -1.0)  # the bisection only
    slow = frame(lo, hi, view, fov, aspect, share, points)
    assert _holds(fast, points, fov, aspect, share) and _holds(slow, points, fov, aspect, share)
    assert _distance(fast) == pytest.approx(_distance(slow), rel=FRAME_PRECISION)
