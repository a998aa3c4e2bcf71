"""Shape edits: brush strokes, handle drags and overrides on chain curves."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.planner.display.edits import (
    BrushStroke,
    CurveDrag,
    CurveOverride,
    apply_edits,
    arc_length,
    control_points,
    densify,
    smooth_falloff,
)
from chainfold.planner.errors import InputError

WALL = np.array([[10.0, 0.0], [10.0, -200.0]])  # S0 = (10, 0) for l = 10, s = 5


def test_smooth_falloff_hand_values():
    # (1 - d^2)^2: 1 at the centre, (1 - 0.25)^2 = 0.5625 at d = 0.5, 0 from d = 1 on.
    assert smooth_falloff([0.0, 0.5, 1.0, 2.0]).tolist() == [1.0, 0.5625, 0.0, 0.0]


def test_densify_keeps_vertices_and_spacing():
    dense = densify(np.array([[0.0, 0.0], [0.0, -10.0], [3.0, -10.0]]), 2.0)
    # 10 mm in 5 pieces, 3 mm in 2 pieces, plus the last vertex: 8 points.
    assert len(dense) == 8
    assert np.allclose(dense[[0, 5, 7]], [[0, 0], [0, -10], [3, -10]])
    assert np.diff(arc_length(dense)).max() <= 2.0 + 1e-12


def test_brush_pulls_with_smooth_falloff():
    stroke = BrushStroke(x=0.0, u=10.0, v=-100.0, radius=40.0, strength=10.0)
    out = stroke.apply(0.0, WALL)
    at = {round(v, 6): u for u, v in out}
    assert at[-100.0] == pytest.approx(20.0)  # distance 0: the full 10 mm
    # The densified curve has a point every 40/6 mm; at 20 mm distance the weight is 0.5625.
    v20 = min(at, key=lambda v: abs(v + 120.0))
    d = abs(v20 + 100.0) / 40.0
    assert at[v20] == pytest.approx(10.0 + 10.0 * (1 - d**2) ** 2)
    assert out[0].tolist() == [10.0, 0.0] and out[-1].tolist() == [10.0, -200.0]


def test_brush_misses_a_chain_beyond_its_radius():
    stroke = BrushStroke(x=0.0, u=10.0, v=-100.0, radius=40.0, strength=10.0)
    assert stroke.apply(50.0, WALL) is WALL


def test_push_is_kept_in_front_of_the_wall_band():
    push = BrushStroke(x=0.0, u=10.0, v=-100.0, radius=40.0, strength=-25.0)
    (out,) = apply_edits([WALL], np.array([0.0]), [push], pitch=20.0, min_u=10.0, min_v=-200.0)
    assert out[:, 0].min() == 10.0


def test_drag_moves_the_handle_and_keeps_the_start():
    drag = CurveDrag(x=0.0, t=0.5, du=12.0, dv=0.0, reach=0.25)
    out = drag.apply(WALL)
    mid = out[np.argmin(np.abs(out[:, 1] + 100.0))]
    assert mid.tolist() == pytest.approx([22.0, -100.0])
    assert out[0].tolist() == [10.0, 0.0]
    assert out[:, 0][out[:, 1] > -50.0 + 1e-9].max() == pytest.approx(10.0)  # beyond reach


def test_edits_follow_chains_by_x_across_setting_changes():
    drag = CurveDrag(x=10.0, t=0.5, du=5.0, dv=0.0, reach=0.25)
    curves = [WALL, WALL, WALL]
    out = apply_edits(
        curves, np.array([-10.0, 10.0, 30.0]), [drag], pitch=20.0, min_u=10.0, min_v=-200.0
    )
    assert out[0] is WALL and out[2] is WALL and out[1][:, 0].max() == pytest.approx(15.0)
    # Four chains at pitch 20 sit at -30, -10, 10, 30: the drag still applies to x = 10.
    out = apply_edits(
        curves + [WALL],
        np.array([-30.0, -10.0, 10.0, 30.0]),
        [drag],
        pitch=20.0,
        min_u=10.0,
        min_v=-200.0,
    )
    assert [o[:, 0].max() > 10.0 for o in out] == [False, False, True, False]


def test_override_replaces_the_curve():
    pts = np.array([[10.0, 0.0], [30.0, -50.0]])
    (out,) = apply_edits(
        [WALL], np.array([0.0]), [CurveOverride(0.0, pts)], pitch=20.0, min_u=10.0, min_v=-200.0
    )
    assert out.tolist() == pts.tolist()


def test_control_points_spread_along_the_curve():
    t, points = control_points(WALL, 4)
    assert t.tolist() == [0.25, 0.5, 0.75, 1.0]
    assert points[:, 1].tolist() == [-50.0, -100.0, -150.0, -200.0]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: BrushStroke(0, 0, 0, radius=0.0, strength=1.0), "radius"),
        (lambda: BrushStroke(0, 0, 0, radius=1.0, strength=float("nan")), "strength"),
        (lambda: CurveDrag(0, t=0.0, du=0, dv=0, reach=0.1), "fraction"),
        (lambda: CurveOverride(0, [[1, 2, 3]]), "points"),
    ],
)
def test_bad_edits_are_refused(make, message):
    with pytest.raises(InputError, match=message):
        make()


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-60, 60),
    v=st.floats(-220, 20),
    radius=st.floats(1, 100),
    strength=st.floats(-80, 80),
)
def test_edited_curves_stay_inside_the_display(x, v, radius, strength):
    stroke = BrushStroke(x, 15.0, v, radius, strength)
    (out,) = apply_edits([WALL], np.array([0.0]), [stroke], pitch=20.0, min_u=10.0, min_v=-200.0)
    assert out[0].tolist() == [10.0, 0.0]
    assert out[:, 0].min() >= 10.0 and out[:, 1].min() >= -200.0 and out[:, 1].max() <= 0.0
