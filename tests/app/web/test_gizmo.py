"""The model gizmo: pose <-> adjustment, the live node transform, drag coalescing, and the
gizmo in a running app (move, scale, undo / redo, the numeric fields)."""

import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from viser import transforms as tf

from chainfold.app.web.app import WebApp
from chainfold.app.web.scene.gizmo import GizmoMode, GizmoPose
from chainfold.app.web.scene.gizmo_drag import DragCoalescer
from chainfold.app.web.scene.gizmo_math import (
    adjust_from_move,
    adjust_from_scale,
    gizmo_pose,
    live_transform,
)
from chainfold.planner.display.adjust import Adjust, adjust_matrix, rotation_from_euler_deg
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

CENTRE = np.array([10.0, 40.0, -150.0])


def test_the_gizmo_sits_at_the_pivot_turned_like_the_model():
    # Offset (1, 2, 3) from the centre; a quarter turn about Z is the quaternion
    # (cos 45, 0, 0, sin 45).
    position, wxyz = gizmo_pose(Adjust((1, 2, 3), (0, 0, 90), 2.0), CENTRE)
    assert position == pytest.approx([11.0, 42.0, -147.0])
    assert np.abs(wxyz) == pytest.approx([np.sqrt(0.5), 0, 0, np.sqrt(0.5)])


def test_moving_the_gizmo_sets_offset_and_rotation_and_keeps_the_scale():
    half = np.sqrt(0.5)
    adjust = adjust_from_move(Adjust(scale=1.5), CENTRE, CENTRE + [0, 5, -2], [half, half, 0, 0])
    assert adjust.offset == pytest.approx((0, 5, -2))
    assert adjust.rotation_deg == pytest.approx((90, 0, 0))
    assert adjust.scale == 1.5


def test_lifting_the_scale_handle_by_its_length_doubles_the_scale():
    size = 100.0
    assert adjust_from_scale(Adjust(scale=1.5), size, size).scale == pytest.approx(3)
    assert adjust_from_scale(Adjust(), -2 * size, size).scale == pytest.approx(0.25)
    assert adjust_from_scale(Adjust(), 1e5, size).scale == 100.0  # the Scale field's limits
    assert adjust_from_scale(Adjust(), -1e5, size).scale == 0.01
    moved = Adjust((1, 2, 3), (10, 20, 30), 1.0)
    scaled = adjust_from_scale(moved, 5.0, size)
    assert scaled.offset == moved.offset and scaled.rotation_deg == moved.rotation_deg


angles = st.tuples(*[st.floats(-170, 170)] * 3)
offsets = st.tuples(*[st.floats(-200, 200)] * 3)
scales = st.floats(0.1, 10)


@settings(max_examples=60, deadline=None)
@given(offsets, angles, scales, offsets, angles, scales)
def test_the_live_transform_moves_the_drawn_mesh_onto_the_target(o1, r1, s1, o2, r2, s2):
    drawn, target = Adjust(o1, r1, s1), Adjust(o2, r2, s2)
    rng = np.random.default_rng(0)
    v = rng.uniform(-100, 100, (20, 3))
    on_screen = (adjust_matrix(drawn, CENTRE) @ np.c_[v, np.ones(20)].T).T[:, :3]
    wanted = (adjust_matrix(target, CENTRE) @ np.c_[v, np.ones(20)].T).T[:, :3]
    position, wxyz, scale = live_transform(drawn, target, CENTRE)
    q = rotation_from_euler_deg(target.rotation_deg) @ rotation_from_euler_deg(drawn.rotation_deg).T
    # The quaternion is that rotation, and the node transform (T R S) maps screen to target.
    np.testing.assert_allclose(tf.SO3(wxyz).as_matrix(), q, atol=1e-9)
    moved = position + scale * on_screen @ q.T
    np.testing.assert_allclose(moved, wanted, atol=1e-6 * (1 + np.abs(wanted).max()))


class Recorder:
    def __init__(self):
        self.calls = []
        self.lock = threading.Lock()

    def __call__(self, name):
        def record(pose):
            with self.lock:
                self.calls.append((name, pose))

        return record


def test_a_burst_of_updates_gives_few_previews_then_one_settle_then_the_release():
    r = Recorder()
    drags = DragCoalescer(r("preview"), r("settle"), r("release"), preview_s=0.05, quiet_s=0.2)
    try:
        for k in range(40):  # 40 updates in about 0.2 s
            drags.update(k)
            time.sleep(0.005)
        assert drags.dragging
        time.sleep(0.4)  # held still: the plan may follow once
        drags.update(40)
        drags.end(41)
        assert drags.wait_idle(2)
        assert not drags.dragging
    finally:
        drags.stop()
    names = [n for n, _ in r.calls]
    previews = names.count("preview")
    assert 2 <= previews <= 10  # coalesced: far fewer than 42 poses
    assert names.count("settle") == 1 and r.calls[names.index("settle")][1] == 39
    assert r.calls[-2:] == [("preview", 41), ("release", 41)]  # the last pose, released last
    posed = [p for n, p in r.calls]
    assert posed == sorted(posed)  # never an older pose after a newer one


def test_an_error_in_an_action_is_reported_and_the_next_drag_works():
    errors, r = [], Recorder()

    def broken(pose):
        raise ValueError("bad pose")

    drags = DragCoalescer(r("preview"), r("settle"), broken, errors.append, quiet_s=5)
    try:
        drags.end(1)
        assert drags.wait_idle(2)
        drags.end(2)
        assert drags.wait_idle(2)
    finally:
        drags.stop()
    assert [str(e) for e in errors] == ["bad pose", "bad pose"]
    assert r.calls == [("preview", 1), ("preview", 2)]


# -- the gizmo in a running app --------------------------------------------------------------


@pytest.fixture(scope="module")
def app():
    if not example_names():
        pytest.skip("no bundled example models")
    app = WebApp(
        port=0,
        model=read_example(example_names()[0]),
        settings=DisplaySettings(chains=4, particles_per_chain=80, height=150.0),
    )
    assert app.wait_idle(60)
    yield app
    app.stop()


def _drag(app, poses):
    gizmo = app.gizmo
    gizmo.begin(poses[0], restart=True)
    for pose in poses[:-1]:
        gizmo.drags.update(pose)
    gizmo.drags.end(poses[-1])
    assert gizmo.drags.wait_idle(10)
    assert app.wait_idle(60)


def test_a_move_drag_is_one_undo_step_and_the_fields_follow(app):
    app.gizmo.mode.value = GizmoMode.MOVE.value
    app.gizmo.redraw()
    handle = app.server.scene.get_handle_by_name("/gizmo")
    assert handle is not None
    result = app.session.result
    centre = result.placed.centre
    assert np.asarray(handle.position) == pytest.approx(centre)
    before = app.session.design
    start = GizmoPose(np.asarray(centre), np.array([1.0, 0, 0, 0]))
    poses = [GizmoPose(centre + [0, 0, -dz], start.wxyz) for dz in np.linspace(0, 20, 15)]
    _drag(app, [start] + poses)
    design = app.session.design
    assert design.adjust.offset == pytest.approx((0, 0, -20))
    assert app.session.result.design == design  # the plan followed
    assert app.model_panel.offset.value == pytest.approx((0, 0, -20))
    handle = app.server.scene.get_handle_by_name("/gizmo")
    assert np.asarray(handle.position) == pytest.approx(centre + [0, 0, -20])
    assert app.session.undo() == before  # the whole drag was one undo step
    app.ctx.design_replaced()
    assert app.wait_idle(60)
    assert app.model_panel.offset.value == pytest.approx((0, 0, 0))
    assert app.session.redo() == design
    app.ctx.design_replaced()
    assert app.wait_idle(60)
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)


def test_a_scale_drag_changes_the_scale_about_the_pivot(app):
    app.gizmo.mode.value = GizmoMode.SCALE.value
    app.gizmo.redraw()
    size = app.gizmo._size
    centre = np.asarray(app.session.result.placed.centre)
    wxyz = np.array([1.0, 0, 0, 0])
    lifted = GizmoPose(centre + [0, 0, size * np.log2(1.25)], wxyz)
    _drag(app, [GizmoPose(centre, wxyz), lifted])
    assert app.session.design.adjust.scale == pytest.approx(1.25)
    assert app.session.design.adjust.offset == (0, 0, 0)
    assert app.model_panel.scale.value == pytest.approx(1.25)
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)
    assert app.session.design.adjust == Adjust()


def test_a_plan_that_leaves_the_handle_where_it_was_does_not_draw_it_again(app):
    app.gizmo.mode.value = GizmoMode.MOVE.value
    app.gizmo.redraw()
    drawn = app.server.scene.get_handle_by_name("/gizmo")
    app.gizmo.redraw(app.session.result)  # the same plan shown again
    assert app.server.scene.get_handle_by_name("/gizmo") is drawn
    centre = np.asarray(app.session.result.placed.centre)
    app.gizmo.begin(GizmoPose(centre, np.array([1.0, 0, 0, 0])), restart=True)
    app.gizmo._drag = None  # a drag that changed nothing (refused, or let go where it began)
    app.gizmo.redraw(app.session.result)
    assert app.server.scene.get_handle_by_name("/gizmo") is not drawn  # put back
    drawn = app.server.scene.get_handle_by_name("/gizmo")
    app.gizmo.mode.value = GizmoMode.SCALE.value
    app.gizmo.redraw()  # another mode is another handle
    assert app.server.scene.get_handle_by_name("/gizmo") is not drawn


def test_off_removes_the_gizmo(app):
    app.gizmo.mode.value = GizmoMode.OFF.value
    app.gizmo.redraw()
    assert app.server.scene.get_handle_by_name("/gizmo") is None
