"""Forward kinematics: full folds, partial folds and the straight particle (docs/planning.md)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.planner.errors import InputError
from chainfold.planner.lattice.kinematics import bracket_rung, forward

L = 10.0
H = L * np.sqrt(3) / 2
S0 = np.array([10.0, 0.0])


def test_bracket_rung_left_end_is_away_from_the_wall():
    # A = S0 + (l/2, 0) (away from the wall), B = S0 - (l/2, 0).
    np.testing.assert_allclose(bracket_rung(S0, L), [[15, 0], [5, 0]])


def test_single_left_fold_by_hand():
    # 'L': corner A = (15, 0); B' = A + rot(+60)(B - A) = (15, 0) + rot60(-10, 0)
    #      = (15 - 5, -8.66) = (10, -h). Vertices (A, B, B').
    pose = forward("L", L, S0)
    np.testing.assert_allclose(pose.contract_vertices()[0], [[15, 0], [5, 0], [10, -H]], atol=1e-12)
    np.testing.assert_allclose(pose.rungs[1], [[15, 0], [10, -H]], atol=1e-12)


def test_single_right_fold_by_hand():
    # 'R': corner B = (5, 0); A' = B + rot(-60)(A - B) = (5, 0) + rot-60(10, 0) = (10, -h).
    pose = forward("R", L, S0)
    np.testing.assert_allclose(pose.contract_vertices()[0], [[15, 0], [5, 0], [10, -H]], atol=1e-12)
    np.testing.assert_allclose(pose.rungs[1], [[10, -H], [5, 0]], atol=1e-12)


def test_straight_particle_is_a_square_below_the_rung():
    # 'S': w = (0, -1) on the bracket, A' = A + l w, B' = B + l w; [A, B, B', A'].
    pose = forward("SS", L, S0)
    np.testing.assert_allclose(
        pose.contract_vertices()[1], [[15, -10], [5, -10], [5, -20], [15, -20]], atol=1e-12
    )


def test_straight_particle_below_a_fold_hangs_plumb():
    # After 'L' the rung is (A, B') = ((15, 0), (10, -h)), tilted by 60 degrees. 'S' is a
    # hinged parallelogram: A'' = A + (0, -l), B'' = B' + (0, -l), the rung keeps its
    # direction (docs/planning.md "Forward kinematics"); [A, B, B', A'].
    pose = forward("LSS", L, S0)
    np.testing.assert_allclose(
        pose.contract_vertices()[1], [[15, 0], [10, -H], [10, -H - 10], [15, -10]], atol=1e-12
    )
    np.testing.assert_allclose(pose.rungs[3], [[15, -20], [10, -H - 20]], atol=1e-12)


def test_partial_fold_zero_is_straight_and_sixty_is_full():
    for fold in "LR":
        flat = forward(fold, L, S0, phi=0.0)
        np.testing.assert_allclose(flat.quads, forward("S", L, S0).quads, atol=1e-12)
        full = forward(fold, L, S0, phi=60.0)
        np.testing.assert_allclose(full.quads, forward(fold, L, S0).quads, atol=1e-12)


def test_partial_left_fold_by_hand():
    # 'L' at phi = 30: B' = B + rot(+15)(l w) with w = (0, -1); A' = B' + rot(+30)(A - B).
    phi = np.deg2rad(30)
    b_new = np.array([5, 0]) + L * np.array([np.sin(phi / 2), -np.cos(phi / 2)])
    a_new = b_new + L * np.array([np.cos(phi), np.sin(phi)])
    quad = forward("L", L, S0, phi=30).quads[0]
    np.testing.assert_allclose(quad, [[15, 0], [5, 0], b_new, a_new], atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    folds=st.lists(st.sampled_from("LRS"), min_size=1, max_size=40),
    phi=st.floats(0, 60),
)
def test_rungs_keep_their_length_and_flexible_edges_behave(folds, phi):
    pose = forward(folds, L, S0, phi=phi)
    rung_len = np.linalg.norm(pose.rungs[:, 0] - pose.rungs[:, 1], axis=1)
    np.testing.assert_allclose(rung_len, L, atol=1e-9)
    for fold, quad in zip(folds, pose.quads, strict=True):
        a, b, b2, a2 = quad
        straight, collapsing = {"L": (b2 - b, a2 - a), "R": (a2 - a, b2 - b)}.get(
            fold, (b2 - b, a2 - a)
        )
        assert np.linalg.norm(straight) == pytest.approx(L, abs=1e-9)
        assert np.linalg.norm(collapsing) <= L + 1e-9


@pytest.mark.parametrize("fold", "LR")
def test_collapsing_edge_shortens_from_l_to_zero(fold):
    phis = np.linspace(0, 60, 61)
    pose_edges = [forward(fold, L, S0, phi=p) for p in phis]
    # 'L' collapses the left edge A -> A' (quad corners 0 -> 3), 'R' the right B -> B' (1 -> 2)
    start, end = (0, 3) if fold == "L" else (1, 2)
    lengths = np.array([np.linalg.norm(p.quads[0, end] - p.quads[0, start]) for p in pose_edges])
    assert lengths[0] == pytest.approx(L)
    assert lengths[-1] == pytest.approx(0, abs=1e-9)
    assert np.all(np.diff(lengths) < 0)


def test_bad_folds_and_angles_are_refused():
    with pytest.raises(InputError, match="fold must be"):
        forward("LX", L, S0)
    with pytest.raises(InputError, match="between 0 and 60"):
        forward("L", L, S0, phi=61)
    with pytest.raises(InputError, match="edge length"):
        forward("L", 0, S0)
