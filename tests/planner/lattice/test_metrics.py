"""Chain metrics: the Hausdorff error (both ways of computing it) and fold counts."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.planner import plan_curve
from chainfold.planner.lattice.metrics import chain_metrics, directed_hausdorff, lattice_hausdorff

L = 10.0
H = L * np.sqrt(3) / 2


def test_error_of_a_straight_drop_by_hand():
    # A drop of 2.5 h plans 4 triangles down to depth 2 h; the curve's last piece runs
    # on through the end triangle to 2.5 h, straight down the middle of it: the point
    # at 2.5 h is h/2 below the last planned triangle's lowest edge.
    plan = plan_curve([[10, 0], [10, -2.5 * H]], L)
    expected = H / 2
    assert directed_hausdorff(plan.points, plan.triangles) == pytest.approx(expected, abs=0.05)
    assert lattice_hausdorff(plan.points, plan.cells, plan.lattice) == pytest.approx(
        expected, abs=0.05
    )


def test_no_triangles_measures_to_the_bracket():
    curve = np.array([[10, 0], [10, -3.0]])
    assert directed_hausdorff(curve, np.zeros((0, 3, 2))) == pytest.approx(3.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-15, 15), st.floats(-20, -0.1)), min_size=1, max_size=12))
def test_lattice_shortcut_gives_the_same_figure(steps):
    points = np.cumsum(np.vstack([[10, 0], steps]), axis=0)
    points[1:, 1] = np.minimum(points[1:, 1], -0.01)
    plan = plan_curve(points, L)
    half = len(plan.cells) // 2  # also a chain that stops short of the curve
    for k in (len(plan.cells), half):
        assert lattice_hausdorff(plan.points, plan.cells[:k], plan.lattice) == pytest.approx(
            directed_hausdorff(plan.points, plan.triangles[:k]), abs=1e-9
        )


def test_fold_counts():
    m = chain_metrics([[10, 0], [10, -20 * H]], "RLLRR" + "S", np.zeros((0, 3, 2)))
    assert (m.particles, m.left, m.right, m.switches, m.net_turn_deg) == (5, 2, 3, 2, -60.0)
