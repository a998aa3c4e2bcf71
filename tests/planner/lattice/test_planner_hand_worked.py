"""Hand-worked plans of docs/planning.md "The walk", for the reference walker and the planner.

Notation of the derivations (walk_lattice / reference_walk docstrings): a point is written in
lattice coordinates (x, y): x in units of l from B = S0 - (l/2, 0) along +u, y in rows of height h
downwards, so S0 = (0.5, 0) and vertex (i, j) sits at (i + j/2, j). Lattice lines are p = x - y/2,
q = x + y/2 and y at integers; a triangle is the cell (a, b, r) = floor of (p, q, y), pointing down
when b - a == r. The six triangles around vertex V = (0, 1) at (0.5, 1), by the direction (angle
in the (u, v) plane, counter-clockwise from +u) in which they lie seen from V:
    60-120 T0 = (0,0,0) [(0,0) (1,0) (0,1)]      120-180 (-1,0,0) [(0,0) (-1,1) (0,1)]
    180-240 (-1,0,1) [(-1,1) (-1,2) (0,1)]       240-300 (-1,1,1) [(0,1) (-1,2) (0,2)]
    300-360 (0,1,1) [(0,1) (0,2) (1,1)]          0-60 (0,1,0) [(1,0) (0,1) (1,1)]
A curve offset infinitesimally to its right keeps every vertex it touches on its LEFT, so at a
vertex it always sweeps counter-clockwise (increasing angle) from where it arrives to where it
leaves. Folds: the bracket rung is A = (1, 0) (left, away from the wall), B = (0, 0); the corner of
a triangle is the end of its entry rung that its exit edge shares: 'L' if A (next rung (A, third)),
'R' if B (next rung (third, B)).
"""

from __future__ import annotations

import numpy as np
import pytest
from reference_walk import reference_plan
from support.walk_lattice import EDGE, curve, polar_xy, triangles_uv, vertex_xy

import chainfold.planner as planner_package


def _fast(points, edge_length):
    return planner_package.plan_curve(points, edge_length)


@pytest.fixture(params=["reference", "fast"])
def plan(request):
    """Both walkers must give every hand-worked plan."""
    return {"reference": reference_plan, "fast": _fast}[request.param]


def assert_plan(result, folds: str, vertex_triples=None) -> None:
    assert "".join(result.folds) == folds
    assert np.asarray(result.triangles).shape == (len(folds), 3, 2)
    if vertex_triples is not None:
        np.testing.assert_allclose(result.triangles, triangles_uv(vertex_triples), atol=1e-9)


# Straight drop along x = 0.5 (offset to x = 0.5 - eps, the wall side): it passes the vertices
# (0,1), (-1,3), ... at odd y (three crossings each: p, then y, then q, sweeping 90 -> 270 deg
# through the three left triangles) and edge midpoints at even y (one crossing).
# Drop of 2.5 h: T0 -> (-1,0,0) -> (-1,0,1) -> (-1,1,1) -> [y=2] (-1,1,2) where it ends.
#   T0: rung A=(1,0) B=(0,0), third (0,1), exits to (-1,0,0) over (0,0)-(0,1): corner B -> R.
#   (-1,0,0): rung A=(0,1) B=(0,0), third (-1,1), exit (-1,1)-(0,1): corner A -> L.
#   (-1,0,1): rung A=(0,1) B=(-1,1), third (-1,2), exit (0,1)-(-1,2): corner A -> L.
#   (-1,1,1): rung A=(0,1) B=(-1,2), third (0,2), exit (-1,2)-(0,2): corner B -> R.
DROP_TRIANGLES = [
    ((1, 0), (0, 0), (0, 1)),
    ((0, 1), (0, 0), (-1, 1)),
    ((0, 1), (-1, 1), (-1, 2)),
    ((0, 1), (-1, 2), (0, 2)),
]


def test_straight_drop_of_two_and_a_half_rows(plan):
    assert_plan(plan(curve([(0.5, 0), (0.5, 2.5)]), EDGE), "RLLR", DROP_TRIANGLES)


def test_straight_drop_of_twenty_rows(plan):
    # Triangles entered before y = 20: T0, 3 at each of the 10 vertices y = 1, 3, .., 19 and 1 at
    # each of the 9 edges y = 2, .., 18: 40. The crossing of y = 20 is at the last point and does
    # not count; the 40th is the end triangle, so 39 are planned. Every two rows repeat the 2.5 h
    # pattern shifted by the lattice vector (-1, 2): R, then LLRR per vertex, ending with LL.
    result = plan(curve([(0.5, 0), (0.5, 20)]), EDGE)
    assert_plan(result, "R" + "LLRR" * 9 + "LL")
    assert len(result.folds) == 39


def test_drop_ending_exactly_on_a_vertex_ends_in_the_triangle_above_it(plan):
    # (0.5, 3) is vertex (-1, 3). The crossings p = -1, y = 3, q = 2 all happen at the last point,
    # so the walk ends in (-1,1,2), the triangle it arrived from: the same 4 as the 2.5 h drop.
    assert_plan(plan(curve([(0.5, 0), (0.5, 3)]), EDGE), "RLLR", DROP_TRIANGLES)


def test_drop_through_vertex_then_turn_left_at_half_a_row(plan):
    # Through V = (0,1) as in the straight drop (T0, (-1,0,0), (-1,0,1), (-1,1,1)), then at y = 1.5
    # towards +u: p = x - 0.75 = 0 at x = 0.75 -> (0,1,1); q = x + 0.75 = 2 at x = 1.25 -> (0,2,1);
    # p = 1 at x = 1.75 -> (1,2,1), where it ends (x = 2).
    #   (-1,1,1): rung A=(0,1) B=(-1,2), exit (0,1)-(0,2) shares A -> L; next rung (0,1),(0,2).
    #   (0,1,1) [(0,1) (0,2) (1,1)]: exit (0,2)-(1,1) shares B -> R; next rung (1,1),(0,2).
    #   (0,2,1) [(1,1) (0,2) (1,2)]: exit (1,1)-(1,2) shares A -> L.
    result = plan(curve([(0.5, 0), (0.5, 1.5), (2.0, 1.5)]), EDGE)
    assert_plan(
        result,
        "RLLLRL",
        DROP_TRIANGLES[:3]
        + [((0, 1), (-1, 2), (0, 2)), ((0, 1), (0, 2), (1, 1)), ((1, 1), (0, 2), (1, 2))],
    )


def test_drop_to_vertex_then_turn_left_sweeps_the_long_way_round(plan):
    # Arrive at V from 90 deg, leave towards 330 deg (a left turn): the right offset sweeps 90 ->
    # 330 counter-clockwise: T0, (-1,0,0), (-1,0,1), (-1,1,1), then (0,1,1) where it ends (0.5 l
    # from V, short of its far edge at h). (-1,1,1) exits over (0,1)-(0,2), sharing A -> L.
    end = polar_xy(vertex_xy(0, 1), 0.5, 330.0)
    result = plan(curve([(0.5, 0), (0.5, 1), end]), EDGE)
    assert_plan(result, "RLLL", DROP_TRIANGLES[:3] + [((0, 1), (-1, 2), (0, 2))])


def test_drop_to_vertex_then_turn_right_takes_the_short_way(plan):
    # Leave V towards 210 deg (a right turn): 90 -> 210 counter-clockwise crosses only the lines
    # at 120 and 180 deg: T0, (-1,0,0), then it ends in (-1,0,1) (0.4 l from V; far edge at h).
    end = polar_xy(vertex_xy(0, 1), 0.4, 210.0)
    result = plan(curve([(0.5, 0), (0.5, 1), end]), EDGE)
    assert_plan(result, "RL", DROP_TRIANGLES[:2])


def test_x_case_dip_into_a_neighbour_and_back_over_the_same_edge(plan):
    # S0 -> (0.2, 0.6): p = x - y/2 goes 0.5 -> -0.1, crossing p = 0 into (-1,0,0);
    # -> (0.5, 0.7): p back to 0.15, over the same edge into T0 again (held: (-1,0,0) dropped);
    # -> (0.9, 0.6): q = 0.85 -> 1.2, into (0,1,0) [(1,0) (0,1) (1,1)];
    # -> (0.9, 1.5): y = 1 into (0,1,1), where it ends.
    # T0 exits over (1,0)-(0,1), sharing A -> L (next rung (1,0),(0,1)); (0,1,0) exits over
    # (0,1)-(1,1), sharing B -> R.
    points = curve([(0.5, 0), (0.2, 0.6), (0.5, 0.7), (0.9, 0.6), (0.9, 1.5)])
    result = plan(points, EDGE)
    assert_plan(result, "LR", [((1, 0), (0, 0), (0, 1)), ((1, 0), (0, 1), (1, 1))])
    neighbour = triangles_uv([((0, 0), (-1, 1), (0, 1))])[0]
    for triangle in np.asarray(result.triangles):
        assert not np.allclose(np.sort(triangle, axis=0), np.sort(neighbour, axis=0))


@pytest.mark.parametrize(
    "angles", [(90, 150, 210, 270, 330, 30, 90), (90, 30, 330, 270, 210, 150, 90)]
)
def test_loop_once_around_a_vertex_is_erased(plan, angles):
    # A hexagon of radius 0.4 l around V = (0,1) (its chords stay 0.35 l from V, and every other
    # lattice line is h = 0.87 l away), one corner inside each of the six triangles around V: the
    # walk visits all six and re-enters T0, which drops the loop. Then it drops from the top corner
    # through V to y = 1.69, exactly the straight drop: T0, (-1,0,0), (-1,0,1), end in (-1,1,1).
    loop = [polar_xy(vertex_xy(0, 1), 0.4, a) for a in angles]
    end = polar_xy(vertex_xy(0, 1), 0.6, 270.0)
    result = plan(curve([(0.5, 0), *loop, end]), EDGE)
    assert_plan(result, "RLL", DROP_TRIANGLES[:3])


def test_reference_walk_of_the_loop_visits_all_six_triangles_around_the_vertex():
    loop = [polar_xy(vertex_xy(0, 1), 0.4, a) for a in (90, 150, 210, 270, 330, 30, 90)]
    raw = reference_plan(curve([(0.5, 0), *loop]), EDGE).raw_walk
    assert raw == ((0, 0, 0), (-1, 0, 0), (-1, 0, 1), (-1, 1, 1), (0, 1, 1), (0, 1, 0), (0, 0, 0))


def test_hairpin_narrower_than_an_edge(plan):
    # Down x = 0.45 to y = 3.8 (crossings at y = 0.9 p, 1 y, 1.1 q, 2 y, 2.9 p, 3 y, 3.1 q):
    # T0, (-1,0,0), (-1,0,1), (-1,1,1), (-1,1,2), (-2,1,2), (-2,1,3), (-2,2,3); across to x = 0.55
    # (no crossing); up x = 0.55: y = 3.1 p = -1 -> (-1,2,3), y = 3 -> (-1,2,2), y = 2.9 q = 2 ->
    # (-1,1,2), held, so the four after it are dropped; it ends there at y = 2.5. The plan is the
    # 2.5 h drop's: the hairpin (0.1 l wide) leaves no trace.
    points = curve([(0.5, 0), (0.45, 0.3), (0.45, 3.8), (0.55, 3.8), (0.55, 2.5)])
    assert_plan(plan(points, EDGE), "RLLR", DROP_TRIANGLES)


def test_run_along_a_horizontal_edge_towards_plus_u(plan):
    # To V, then along y = 1 to x = 2 (the midpoint of edge (1,1)-(2,1)). Its right offset runs
    # just below the edge: at V it sweeps 90 -> 360 deg: T0, (-1,0,0), (-1,0,1), (-1,1,1), (0,1,1);
    # at vertex (1,1) (x = 1.5) it clips the tip of the up triangle below it, (0,2,1), into
    # (1,2,1) where it ends. Same triangles and folds as the turn at y = 1.5 above.
    result = plan(curve([(0.5, 0), (0.5, 1), (2.0, 1)]), EDGE)
    assert_plan(result, "RLLLRL")


def test_run_along_a_horizontal_edge_towards_minus_u(plan):
    # To V, then along y = 1 towards -u to x = -1 (midpoint of (-2,1)-(-1,1)): the right offset
    # runs just above the edge: at V it sweeps 90 -> 180: T0, (-1,0,0); at (-1,1) (x = -0.5) it
    # sweeps 0 -> 180 through (-1,-1,0) [(-1,0) (-1,1) (0,0)] into (-2,-1,0), where it ends.
    #   T0 -> R (rung (0,1),(0,0)); (-1,0,0) exits over (0,0)-(-1,1), sharing B -> R (rung
    #   (-1,1),(0,0)); (-1,-1,0) exits over (-1,0)-(-1,1), sharing A -> L.
    result = plan(curve([(0.5, 0), (0.5, 1), (-1.0, 1)]), EDGE)
    assert_plan(
        result,
        "RRL",
        [((1, 0), (0, 0), (0, 1)), ((0, 1), (0, 0), (-1, 1)), ((-1, 1), (0, 0), (-1, 0))],
    )


def test_run_along_an_oblique_edge(plan):
    # To V, then along the edge p = 0 (direction -60 deg) through vertex (0,2) to (1.25, 2.5), the
    # midpoint of edge (0,2)-(0,3). The right offset lies on the lower-left side: at V it sweeps
    # 90 -> 300: T0, (-1,0,0), (-1,0,1), (-1,1,1); at (0,2) 120 -> 300: (-1,1,2), (-1,2,2) where it
    # ends. (-1,1,1) exits over (-1,2)-(0,2) sharing B -> R (rung (0,2),(-1,2)); (-1,1,2)
    # [(-1,2) (-1,3) (0,2)] exits over (0,2)-(-1,3) sharing A -> L.
    result = plan(curve([(0.5, 0), (0.5, 1), (1.0, 2), (1.25, 2.5)]), EDGE)
    assert_plan(result, "RLLRL", DROP_TRIANGLES + [((0, 2), (-1, 2), (-1, 3))])


def test_reversal_on_an_edge_away_from_vertices_crosses_it(plan):
    # Along y = 1 towards +u (below the edge, in (0,1,1) after V) to x = 1, the midpoint of
    # (0,1)-(1,1), then back towards -u to x = 0.7: the right offset turns round the tip and
    # returns above the edge, in (0,1,0), where it ends. (0,1,1) [(0,1) (0,2) (1,1)] with rung
    # (0,1),(0,2) exits over (0,1)-(1,1), sharing A -> L.
    result = plan(curve([(0.5, 0), (0.5, 1), (1.0, 1), (0.7, 1)]), EDGE)
    assert_plan(result, "RLLLL")


def test_reversal_on_an_edge_met_head_on_comes_back(plan):
    # Straight down through V to y = 2 (midpoint of (-1,2)-(0,2)), then back up to y = 1.5: the
    # offset's cap dips into (-1,1,2) and returns to (-1,1,1), held: the end triangle.
    result = plan(curve([(0.5, 0), (0.5, 2), (0.5, 1.5)]), EDGE)
    assert_plan(result, "RLL", DROP_TRIANGLES[:3])


def test_curve_that_ends_in_the_first_triangle_plans_nothing(plan):
    result = plan(curve([(0.5, 0), (0.6, 0.5)]), EDGE)
    assert tuple(result.folds) == ()
    assert np.asarray(result.triangles).shape == (0, 3, 2)


def test_first_segment_along_the_rung_towards_plus_u_is_fine(plan):
    # Its right offset lies below the rung: T0, then at vertex (1,0) (x = 1) it clips the tip of
    # (0,1,0) and ends in (1,1,0) [(1,0) (1,1) (2,0)] at x = 1.5.
    #   T0 exits over (1,0)-(0,1): A -> L (rung (1,0),(0,1)); (0,1,0) [(1,0) (0,1) (1,1)] exits
    #   over (1,0)-(1,1): A -> L.
    result = plan(curve([(0.5, 0), (1.5, 0)]), EDGE)
    assert_plan(result, "LL", [((1, 0), (0, 0), (0, 1)), ((1, 0), (0, 1), (1, 1))])


def test_touching_the_rung_line_from_below_keeps_its_right_offset_below(plan):
    # Up to (2.3, 0) on the rung's line (between vertices (2,0) and (3,0)) and down again, walked
    # towards +u: a right turn, whose right offset is the inner side, below the line, so the line
    # is not crossed. Seg 1 crosses q = 1, p = 1, q = 2: (0,1,0), (1,1,0), (1,2,0); seg 2 p = 2:
    # (2,2,0) [(2,0) (3,0) (2,1)]; seg 3 q = 3: (2,3,0), the end.
    #   T0 -> L (rung (1,0),(0,1)); (0,1,0) exits over (1,0)-(1,1): A -> L; (1,1,0) [(1,0) (2,0)
    #   (1,1)] exits over (2,0)-(1,1): B -> R (rung (2,0),(1,1)); (1,2,0) [(2,0) (1,1) (2,1)] exits
    #   over (2,0)-(2,1): A -> L; (2,2,0) exits over (3,0)-(2,1): B -> R.
    # Both walkers read "exactly on a lattice line" by the right offset everywhere, touches too.
    result = plan(curve([(0.5, 0), (2.0, 0.8), (2.3, 0), (2.7, 0.8)]), EDGE)
    assert_plan(result, "LLRLR")


# ---------------------------------------------------------------- rejected curves

REJECTED = {
    # The right offset of a first segment running along the rung towards -u lies above it.
    "first segment along the rung towards -u": (
        curve([(0.5, 0), (0.2, 0), (0.2, 1)]),
        EDGE,
        r"(?i)rung|-u|above",
    ),
    # Back up to the rung's line at x = 2.3 and along it towards -u: right offset above it.
    "walk enters a triangle above the rung": (
        curve([(0.5, 0), (1.5, 1), (2.3, 0), (2.1, 0), (2.1, 1)]),
        EDGE,
        r"(?i)above|rung",
    ),
    # The same touch of the rung's line as above, walked towards -u: a left turn, whose right
    # offset is the outer side, above the line: it enters (2,2,-1) above the rung.
    "touch of the rung's line with the right offset above it": (
        curve([(0.5, 0), (2.7, 0.8), (2.3, 0), (2.0, 0.8)]),
        EDGE,
        r"(?i)above|rung",
    ),
    # (1, 2) is vertex (0, 2); the curve turns back by 180 degrees there.
    "reversal at a lattice vertex": (
        curve([(0.5, 0), (1.0, 2.0), (0.75, 1.0)]),
        EDGE,
        r"(?i)revers|vertex",
    ),
    "a single point": (curve([(0.5, 0)]), EDGE, r"(?i)2 points|two points|fewer|at least"),
    "no points": (np.zeros((0, 2)), EDGE, r"(?i)2 points|two points|fewer|at least|empty"),
    "a point higher than the first": (
        curve([(0.5, 0), (0.6, 1), (0.7, -0.05)]),
        EDGE,
        r"(?i)higher|above",
    ),
    "NaN": (np.array([[30.0, 0.0], [np.nan, -10.0]]), EDGE, r"(?i)nan|finite"),
    "infinity": (np.array([[30.0, 0.0], [30.0, -np.inf]]), EDGE, r"(?i)inf|finite"),
    "zero edge length": (curve([(0.5, 0), (0.5, 1)]), 0.0, r"(?i)edge|positive"),
    "negative edge length": (curve([(0.5, 0), (0.5, 1)]), -30.0, r"(?i)edge|positive"),
    "NaN edge length": (curve([(0.5, 0), (0.5, 1)]), float("nan"), r"(?i)edge|positive"),
    "infinite edge length": (curve([(0.5, 0), (0.5, 1)]), float("inf"), r"(?i)edge|positive"),
}


@pytest.mark.parametrize("name", list(REJECTED))
def test_rejected_curve(plan, name):
    points, edge, message = REJECTED[name]
    with pytest.raises(ValueError, match=message):
        plan(points, edge)


def test_fast_planner_rejects_with_planning_error():
    from chainfold.planner.errors import PlanningError

    points, edge, _ = REJECTED["reversal at a lattice vertex"]
    with pytest.raises(PlanningError):
        _fast(points, edge)
