"""The Forces panel in a running app (no browser): chart and text follow the selection."""

import numpy as np

from chainfold.planner.plan_model import DisplaySettings

#: The display of this module's app (the ``app`` fixture, conftest.py).
APP_SETTINGS = DisplaySettings(chains=3, particles_per_chain=60, height=120)


def wait_for_analysis(app, timeout=30.0):
    import time

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        result = app.session.result
        if result is not None and result.analysis is not None:
            return result
        time.sleep(0.05)
    raise AssertionError("no analysis within the time limit")


def test_chart_shows_the_selected_chain_against_the_limit(app):
    result = wait_for_analysis(app)
    app.forces_panel.show(result)
    app.ctx.select(1)
    runs, forces, limit = app.forces_panel.chart.data
    expected = next(c for c in result.analysis.chains if c.index == 1).unlock_step_n
    np.testing.assert_allclose(forces, expected)
    assert np.all(limit == result.analysis.thread_force_limit_n)
    assert len(runs) == len(forces)
    first, chain_line = app.forces_panel.text.content.split("\n\n")[:2]
    # the profile the plan is checked against is named before any verdict
    assert first == f"**Checked against: {app.pipeline.profile.name}**"
    assert chain_line.startswith("Chain 1: F_w at unlock up to")


def test_outlines_drawn_already_are_not_drawn_again(app):
    """An analysis follows every plan and a selection shows the panel again: chains still
    blocked keep their outlines (not removed and added again: no flicker in the scene)."""
    from types import SimpleNamespace

    from chainfold.planner.mechanics.profile import HardwareProfile

    from .test_forces import plan_and_analysis

    wait_for_analysis(app)  # the app's own first analysis is shown
    plan, analysis = plan_and_analysis(HardwareProfile().with_(sma_force_n=0.001))
    names = [f"/forces/blocked/{index:03d}" for index in (0, 1, 2)]
    scene = app.server.scene
    app.forces_panel._outline(SimpleNamespace(plan=plan, analysis=analysis))
    drawn = [scene.get_handle_by_name(name) for name in names]
    assert all(handle is not None for handle in drawn)
    app.forces_panel._outline(SimpleNamespace(plan=plan, analysis=analysis))
    assert all(scene.get_handle_by_name(n) is h for n, h in zip(names, drawn, strict=True))
    app.forces_panel._outline(SimpleNamespace(plan=plan, analysis=None))  # none blocked
    assert all(scene.get_handle_by_name(name) is None for name in names)
