"""Properties every plan has (docs/planning.md), checked with hypothesis on random curves."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from support.walk_lattice import EDGE, H, curve
from walk_generators import well_separated
from walk_strategies import (
    descending_curves,
    edge_lengths,
    gentle_curves,
    lattice_walks,
    placed,
    starts,
)

from chainfold.planner import plan_curve
from chainfold.planner.errors import PlanningError
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.lattice.metrics import directed_hausdorff

SETTINGS = settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)
curves = st.one_of(descending_curves(), lattice_walks())


def _plan(xy, edge, start):
    """The plan of a curve, or a hypothesis rejection of the example if the planner rejects it."""
    assume(well_separated(xy))
    points = placed(xy, edge, start)
    try:
        return points, plan_curve(points, edge)
    except PlanningError:
        assume(False)


@SETTINGS
@given(curves, edge_lengths, starts)
def test_forward_kinematics_reproduces_the_planned_triangles(xy, edge, start):
    points, plan = _plan(xy, edge, start)
    pose = forward(plan.folds, edge, points[0])
    vertices = np.array(pose.contract_vertices()).reshape(-1, 3, 2)
    np.testing.assert_allclose(vertices, plan.triangles, rtol=0, atol=1e-9 * edge * (1 + len(plan)))


def _same_point(a, b, edge) -> bool:
    return bool(np.linalg.norm(a - b) < 1e-9 * edge * 100)


@SETTINGS
@given(curves, edge_lengths, starts)
def test_consecutive_triangles_share_exactly_one_edge(xy, edge, start):
    _, plan = _plan(xy, edge, start)
    tris = np.asarray(plan.triangles)
    for first, second in zip(tris[:-1], tris[1:], strict=True):
        shared = sum(any(_same_point(a, b, edge) for b in second) for a in first)
        assert shared == 2
        # and that edge is the second one's entry rung [A, B]
        assert {tuple(np.round(p / edge, 6)) for p in second[:2]} <= {
            tuple(np.round(p / edge, 6)) for p in first
        }


@SETTINGS
@given(curves, edge_lengths, starts)
def test_no_two_triangles_overlap(xy, edge, start):
    _, plan = _plan(xy, edge, start)
    assert len({tuple(c) for c in np.asarray(plan.cells).tolist()}) == len(plan)
    polygons = shapely.polygons(np.asarray(plan.triangles))
    tree = shapely.STRtree(polygons)
    left, right = tree.query(polygons, predicate="intersects")
    pairs = left < right
    overlap = shapely.area(shapely.intersection(polygons[left[pairs]], polygons[right[pairs]]))
    assert np.all(overlap < 1e-9 * edge**2)


@SETTINGS
@given(curves, edge_lengths, starts)
def test_every_triangle_touches_the_curve_so_the_chain_stays_within_l(xy, edge, start):
    points, plan = _plan(xy, edge, start)
    line = shapely.LineString(points)
    polygons = shapely.polygons(np.asarray(plan.triangles))
    assert np.all(shapely.distance(polygons, line) <= 1e-9 * edge * 10)
    corners = shapely.points(np.asarray(plan.triangles).reshape(-1, 2))
    assert np.all(shapely.distance(corners, line) <= edge * (1 + 1e-9))


@SETTINGS
@given(gentle_curves(), edge_lengths, starts)
def test_a_curve_without_narrow_features_stays_within_l_of_the_chain(xy, edge, start):
    points, plan = _plan(xy, edge, start)
    # directed_hausdorff samples the curve every 0.01 l, exact to half of that.
    assert directed_hausdorff(points, plan.triangles) <= edge * (1 + 0.005)


def test_a_narrow_hairpin_can_leave_the_curve_farther_than_l_from_the_chain():
    # Why the property above needs its precondition: the hand-worked hairpin (0.1 l wide, down to
    # y = 3.8, back up to 2.5) plans only the 2.5 h drop's four triangles (rows 0 and 1); its tip
    # is 1.8 rows = 1.56 l below them.
    points = curve([(0.5, 0), (0.45, 0.3), (0.45, 3.8), (0.55, 3.8), (0.55, 2.5)])
    plan = plan_curve(points, EDGE)
    assert directed_hausdorff(points, plan.triangles) == pytest.approx(1.8 * H, abs=0.01 * EDGE)


@SETTINGS
@given(curves, edge_lengths, starts)
def test_entry_params_run_along_the_curve(xy, edge, start):
    # Held triangles are entered in walk order: the first at 0, the rest never earlier than the
    # one before, all within the curve's segments; one per planned triangle plus the end one.
    points, plan = _plan(xy, edge, start)
    entry = np.asarray(plan.entry_param)
    assert entry.shape == (len(plan) + 1,)
    assert entry[0] == 0.0
    assert np.all(np.diff(entry) >= -1e-9)  # equal (to rounding) at a vertex
    assert entry[-1] <= len(plan.points) - 1
