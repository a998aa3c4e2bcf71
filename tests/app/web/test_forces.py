"""The Forces panel's content: F_w per run of a chain, the verdict, outlines of blocked chains."""

import numpy as np
import pytest

from chainfold.app.web.panels.forces_chart import blocked_chain_boxes, force_series, force_summary
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplaySettings

SETTINGS = DisplaySettings(chains=3, pitch=20, edge_length=10, particles_per_chain=40, height=150)
PROTOTYPE = HardwareProfile().with_(spool_max_torque_nmm=None)  # the straps alone, not the motor


def plan_and_analysis(profile=PROTOTYPE):
    s0 = SETTINGS.start_point
    curves = [
        np.array([s0, [s0[0], -150.0]]),
        np.array([s0, [60.0, -40.0], [60.0, -150.0]]),  # a long overhang: the heaviest chain
        np.array([s0, [30.0, -80.0], [s0[0], -150.0]]),
    ]
    plan = plan_chains(curves, SETTINGS)
    return plan, analyze_plan(plan, profile, "bottom-to-top")


def test_series_of_a_chain_and_of_the_worst_chain():
    plan, analysis = plan_and_analysis()
    series = force_series(analysis, 0)
    assert series.chain == 0
    assert len(series.runs) == len(series.force_n) == len(analysis.schedule)
    assert np.all(series.limit_n == analysis.thread_force_limit_n)
    assert series.peak_n == pytest.approx(series.force_n.max())
    worst = force_series(analysis, None)
    assert worst.peak_n == max(c.peak_force_n for c in analysis.chains)


def test_no_analysis_yet():
    assert force_series(None, 0) is None
    assert "once the fold analysis is ready" in force_summary(None, None)


def test_blocked_chains_are_named_and_outlined():
    # A profile whose straps unlock almost nothing: every folding chain is blocked.
    weak = HardwareProfile().with_(sma_force_n=0.001)
    plan, analysis = plan_and_analysis(weak)
    series = force_series(analysis, 1)
    text = force_summary(analysis, series)
    assert "**cannot fold**" in text and "3 chain(s) cannot fold" in text
    boxes = blocked_chain_boxes(plan, analysis)
    assert [b[0] for b in boxes] == [0, 1, 2]
    index, centre, size = boxes[1]
    assert centre[0] == pytest.approx(plan.chains[1].x)
    uv = np.vstack(plan.chains[1].vertices)
    assert size[1] == pytest.approx(np.ptp(uv[:, 0])) and size[2] == pytest.approx(np.ptp(uv[:, 1]))


def test_feasible_display_outlines_nothing():
    plan, analysis = plan_and_analysis()
    assert analysis.feasible
    assert blocked_chain_boxes(plan, analysis) == []
    assert "Every chain that fits can fold" in force_summary(analysis, force_series(analysis, 0))


def test_summary_shows_a_rated_wire_side_by_side():
    from chainfold.planner.files import bundled_profiles
    from chainfold.planner.mechanics.verdict import thread_verdict

    plan, analysis = plan_and_analysis()
    rated = [p for p in bundled_profiles() if p.sma_force_n < 14.7]
    others = [thread_verdict(plan, analysis, p) for p in rated]
    text = force_summary(analysis, force_series(analysis, 0), others)
    assert "rated 100 um NiTi wire" in text and "limit 31.9 N" in text
