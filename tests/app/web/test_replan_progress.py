"""A re-plan longer than a second shows its stage, a bar and an ETA (panels.replan_progress)."""

import time

import pytest

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.panels.replan_progress import SHOW_AFTER_S, ReplanProgress, replan_text
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings


def test_the_text_says_stage_share_time_left_and_that_the_old_plan_shows():
    text = replan_text(0.6, "planning", 6.0)
    assert text == (
        "Re-planning: planning, 60 % — 6.0 s, about 4.0 s left (the plan shown is the previous one)"
    )
    assert "left" not in replan_text(0.0, "slicing", 2.0)


def test_a_short_re_plan_shows_nothing_a_long_one_shows_progress(server):
    progress = ReplanProgress(server.gui)
    progress.start()
    progress.report(0.3, "chain curves")
    time.sleep(SHOW_AFTER_S / 2)
    assert not progress.bar.visible and not progress.text.visible
    time.sleep(SHOW_AFTER_S)
    assert progress.bar.visible and progress.bar.value == pytest.approx(30.0)
    first = progress.text.content
    assert first.startswith("Re-planning: chain curves, 30 % — ")
    progress.report(0.8, "planning")
    time.sleep(0.6)
    assert progress.text.content.startswith("Re-planning: planning, 80 % — ")
    progress.stop()
    assert not progress.bar.visible and not progress.text.visible


@pytest.mark.skipif(not example_names(), reason="no bundled example models")
def test_the_pipeline_reports_every_stage_in_order():
    design = Design(
        model=read_example(example_names()[0]),
        placement=Placement(),
        settings=DisplaySettings(chains=8, particles_per_chain=60, height=120.0),
    )
    seen = []
    MeshPipeline().compute(design, lambda fraction, stage: seen.append((fraction, stage)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
    stages = list(dict.fromkeys(s for _, s in seen))
    # Slicing reports too when the pipeline sections the model itself; the budget fit
    # (the default placement) sections while it fits, before the planning stage.
    assert stages[0] == "placing the model" and stages[-2:] == ["planning", "done"], stages
