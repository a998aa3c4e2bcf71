"""Clicking a chain in the scene, and the summary's wording."""

import numpy as np

from chainfold.app.web.panels.inspector import chain_markdown
from chainfold.app.web.panels.summary_text import summary_markdown
from chainfold.app.web.scene.picking import closest_point_on_polyline, pick_chain
from chainfold.planner.plan_model import DisplaySettings

from .synthetic import synthetic_plan

CURVE = np.array([[10.0, 0.0], [10.0, -100.0]])


def test_closest_point_on_a_segment():
    p, d = closest_point_on_polyline([13.0, -40.0], CURVE)
    assert p.tolist() == [10.0, -40.0] and d == 3.0


def test_a_ray_picks_the_first_chain_it_meets_near_a_curve():
    # Chains at x = -20, 0, 20. A ray from x = 100 along -X at (u, v) = (12, -50) meets
    # x = 20 first (t = 80), 2 mm from its curve: that chain is picked.
    pick = pick_chain([100.0, 12.0, -50.0], [-1.0, 0.0, 0.0], [-20.0, 0.0, 20.0], [CURVE] * 3, 5.0)
    assert (pick.index, pick.x, pick.u, pick.v, pick.distance) == (2, 20.0, 10.0, -50.0, 80.0)


def test_a_ray_far_from_every_curve_picks_nothing():
    assert pick_chain([100.0, 80.0, -50.0], [-1.0, 0, 0], [0.0], [CURVE], 5.0) is None
    assert pick_chain([0.0, 12.0, -50.0], [0.0, 0.0, -1.0], [0.0], [CURVE], 5.0) is None


def test_summary_names_the_model_and_the_chain_count():
    plan = synthetic_plan(DisplaySettings(chains=24, pitch=10.0, height=100.0))
    text = summary_markdown("bunny.ply", plan)
    assert "**bunny.ply**" in text and "24 chains" in text and "Overflows: 0" in text


def test_chain_figures():
    chain = synthetic_plan().chains[1]
    text = chain_markdown(chain)
    assert f"Chain 1** at x = {chain.x:.1f} mm" in text and "Error: 0.00 mm" in text
