"""The fold animation: which particle folds in which run, and partial poses."""

import numpy as np
import pytest

from chainfold.app.web.scene.animation import chain_pose, fold_timeline
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.plan_model import DisplaySettings

from .synthetic import bump_curve, synthetic_plan


@pytest.fixture(scope="module")
def plan():
    return synthetic_plan(DisplaySettings(chains=3, pitch=25.0, height=100.0), depth=30.0)


def test_default_order_folds_the_bottom_particle_first(plan):
    timeline = fold_timeline(plan)
    k_star = plan.folded_per_chain
    assert timeline.runs == k_star
    # Run r folds particle K*-1-r of every chain that has it (docs/plan-file.md "Schedule").
    chain = plan.chains[0]
    k = len(chain.folds)
    assert timeline.run_of[0][k - 1] == k_star - k and timeline.run_of[0][0] == k_star - 1
    assert timeline.elapsed_ms(1.0) is None


def test_angles_swing_during_their_run(plan):
    timeline = fold_timeline(plan)
    last = len(plan.chains[0].folds) - 1
    r = int(timeline.run_of[0][last])
    assert timeline.phi(0, r)[last] == 0.0
    assert timeline.phi(0, r + 0.5)[last] == pytest.approx(30.0)
    assert timeline.phi(0, r + 1)[last] == 60.0


def test_poses_start_straight_and_end_as_planned(plan):
    timeline = fold_timeline(plan)
    chain = plan.chains[1]
    straight = chain_pose(plan, 1, timeline.phi(1, 0.0))
    # Straight: every particle a square of side l below the bracket.
    assert np.allclose(straight[:, 0, 0], straight[0, 0, 0])
    assert np.allclose(np.diff(straight[:, 0, 1]), -plan.edge_length)
    folded = chain_pose(plan, 1, timeline.phi(1, float(timeline.runs)))
    for quad, verts, fold in zip(folded, chain.vertices, chain.folds, strict=False):
        # 'L' keeps [A, B, B'], 'R' keeps [A, B, A'] (docs/plan-file.md).
        corners = quad[[0, 1, 2]] if fold == "L" else quad[[0, 1, 3]]
        assert np.allclose(corners, verts, atol=1e-9)


def test_spares_hang_plumb_below_the_lowest_rung_while_folding():
    settings = DisplaySettings(chains=3, pitch=25.0, height=100.0, particles_per_chain=40)
    curves = [bump_curve(settings, float(x), 30.0) for x in settings.chain_x()]
    plan = plan_chains(curves, settings)
    timeline = fold_timeline(plan)
    chain = plan.chains[1]
    spares = [k for k, role in enumerate(chain.roles) if role == "spare"]
    assert spares
    for s in (0.0, timeline.runs / 2, float(timeline.runs)):
        quads = chain_pose(plan, 1, timeline.phi(1, s), include_spare=True)
        assert len(quads) == len(chain.folds)
        for k in spares:
            a, b, b2, a2 = quads[k]
            assert np.allclose(b2 - b, [0, -plan.edge_length]) and np.allclose(a2 - a, b2 - b)
    # Fully folded, the spares are where the plan file puts them.
    for k in spares:
        assert np.allclose(quads[k], chain.vertices[k], atol=1e-9)
