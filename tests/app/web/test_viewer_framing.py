"""The Front and Viewer cameras' framing maths, pure: what they show and where.

Ground truth is a pinhole projection written here (not camera.project): the box or the
drawn points must land inside the canvas part the control panel leaves free, with the
framing margin, and a point below the rail must never be drawn above it.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.app.web.scene.camera import (
    FILL,
    VIEW_FOV,
    View,
    clip_planes,
    drawn_points,
    frame,
    project,
)
from chainfold.planner.plan_model import DisplaySettings

from .pinhole import box_corners, pinhole
from .synthetic import synthetic_plan

ASPECT, SHARE = 1400 / 900, 400 / 1400


def _relief_plan(depth: float = 120.0):
    """A display whose chains stand out ``depth`` mm right below the rail (the case where a
    camera below the rail drew the relief above it)."""
    s = DisplaySettings(chains=8, pitch=25.0, height=300.0, particles_per_chain=120)
    plan = synthetic_plan(s, depth=depth)
    return plan, drawn_points(plan, s)


@settings(deadline=None, max_examples=60)
@given(
    st.tuples(*[st.floats(-800, 800)] * 2),
    st.tuples(st.floats(20, 3000), st.floats(1, 400), st.floats(20, 3000)),
    st.sampled_from([View.FRONT, View.VIEWER]),
    st.floats(0.8, 2.5),
    st.floats(0.0, 0.4),
)
def test_front_and_viewer_hold_a_display_box_whole_and_large(xy, size, view, aspect, share):
    # a display box: it hangs from the rail (Z = 0) and stands out of the wall (Y >= 0)
    lo = np.array([xy[0], 0.0, -size[2]])
    hi = lo + np.array([size[0], size[1], size[2]])
    fov = VIEW_FOV[view]
    pose = frame(lo, hi, view, fov, aspect, share)
    ndc = pinhole(pose, box_corners(lo, hi), fov, aspect)
    assert np.all(ndc[:, 0] >= -1) and np.all(ndc[:, 0] <= 1 - 2 * share)  # left of the panel
    assert np.all(np.abs(ndc[:, 1]) <= 1)
    # the margin: within FILL of the free area's half-size, and touching it (as large as fits)
    reach = max(np.max(np.abs(ndc[:, 0] + share)) / (1 - share), np.max(np.abs(ndc[:, 1])))
    assert FILL * 0.99 < reach <= FILL + 1e-9


def test_project_agrees_with_an_independent_pinhole():
    plan, points = _relief_plan()
    pose = frame(points.min(0), points.max(0), View.FIT, np.deg2rad(75), ASPECT, SHARE, points)
    ndc, depth = project(points, pose, np.deg2rad(75), ASPECT)
    assert np.allclose(ndc, pinhole(pose, points, np.deg2rad(75), ASPECT)) and np.all(depth > 0)


def test_front_never_draws_relief_above_the_rail():
    plan, points = _relief_plan()
    lo, hi = points.min(0), points.max(0)
    fov = VIEW_FOV[View.FRONT]
    pose = frame(lo, hi, View.FRONT, fov, ASPECT, SHARE, points)
    particles = np.concatenate(
        [np.column_stack([np.full(len(p), c.x), p]) for c in plan.chains for p in c.vertices]
    )
    assert particles[:, 2].max() <= 1e-9 and particles[:, 1].max() > 100  # relief at the rail
    xs = np.linspace(lo[0], hi[0], 9)
    rail = np.array([[x, y, 0.0] for x in xs for y in (0.0, 60.0, 200.0)])
    rail_y = pinhole(pose, rail, fov, ASPECT)[:, 1]
    assert np.ptp(rail_y) < 1e-9  # the rail's plane is one line of the image: the horizon
    assert pinhole(pose, particles, fov, ASPECT)[:, 1].max() <= rail_y.min() + 1e-9


def test_an_eye_below_the_rail_drew_the_relief_above_it():
    # the cause: the former Front camera (the eye at the box's mid-height, the browser's
    # 75 degree lens) lifts what stands out near the rail above the rail's line
    plan, points = _relief_plan()
    fov = np.deg2rad(75)
    pose = frame(points.min(0), points.max(0), View.VIEWER, fov, ASPECT, SHARE, points)
    top = np.array([[0.0, 120.0 + plan.display.start_point[0], 0.0]])  # relief at the rail
    rail = np.array([[0.0, 0.0, 0.0]])
    lift_px = (pinhole(pose, top, fov, ASPECT) - pinhole(pose, rail, fov, ASPECT))[0, 1] * 450
    assert lift_px > 10


def test_the_viewer_is_orthographic_within_a_pixel():
    plan, points = _relief_plan()
    lo, hi = points.min(0), points.max(0)
    fov = VIEW_FOV[View.VIEWER]
    pose = frame(lo, hi, View.VIEWER, fov, ASPECT, SHARE, points)
    assert pose.position[2] == pytest.approx(pose.look_at[2])  # level: eye height = aim
    assert pose.position[2] == pytest.approx((lo[2] + hi[2]) / 2)  # mid-height of what hangs
    # the same point on the wall and 120 mm out of it land within a pixel of each other
    wall = np.array([[x, 0.0, z] for x in (lo[0], hi[0]) for z in (lo[2], hi[2])])
    out = wall + (0.0, 120.0, 0.0)
    shift = (pinhole(pose, out, fov, ASPECT) - pinhole(pose, wall, fov, ASPECT)) * 450
    assert np.abs(shift).max() < 1.0


def test_front_keeps_verticals_near_parallel():
    plan, points = _relief_plan()
    lo, hi = points.min(0), points.max(0)
    fov = VIEW_FOV[View.FRONT]
    pose = frame(lo, hi, View.FRONT, fov, ASPECT, SHARE, points)
    edges = np.array([[lo[0], 0, hi[2]], [hi[0], 0, hi[2]], [lo[0], 0, lo[2]], [hi[0], 0, lo[2]]])
    ndc = pinhole(pose, edges, fov, ASPECT)
    top, bottom = abs(ndc[1, 0] - ndc[0, 0]), abs(ndc[3, 0] - ndc[2, 0])
    assert 1.0 <= top / bottom < 1.05  # the wall's bottom edge at most 5 % shorter


def test_clip_planes_hold_what_is_shown_and_keep_depth_precision():
    plan, points = _relief_plan()
    lo, hi = points.min(0), points.max(0)
    for view in (View.FRONT, View.VIEWER, View.FIT):
        fov = VIEW_FOV.get(view, np.deg2rad(75))
        pose = frame(lo, hi, view, fov, ASPECT, SHARE, points)
        near, far = clip_planes(pose, points, 0.5, 1000.0)
        _, depth = project(points, pose, fov, ASPECT)
        assert near < depth.min() and depth.max() < far
        assert near >= 0.02 * depth.min() - 1e-9  # far away, near is far too
