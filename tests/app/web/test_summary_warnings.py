"""The Summary's "Warnings: N" and the Warnings folder count the same warnings: the plan's,
and the fold analysis's problems when the fold is not feasible (panels.guidance.warning_texts)."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import pytest

from chainfold.app.web.panels.guidance import advise, warning_texts
from chainfold.app.web.panels.summary import ANALYSING_LABEL
from chainfold.app.web.panels.summary_text import summary_markdown, warnings_label
from chainfold.planner.display.stages import plan_display
from chainfold.planner.errors import InputError
from chainfold.planner.files.models import read_example
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import DisplaySettings


@pytest.fixture(scope="module")
def plan():
    return plan_display(read_example("building").loaded, DisplaySettings(particles_per_chain=40))


def test_the_summary_and_the_warnings_folder_count_the_same_warnings(plan):
    """The Summary's count was the plan's warnings alone while the folder grouped the fold
    analysis's problems too: a fold that is not feasible showed more below than above."""
    problem = Notice("thread_force", "chain {chain}: too heavy", chain=3, f=9.0, limit=5.0)
    analysis = SimpleNamespace(feasible=False, problems=[problem], total_time_ms=1000.0)
    texts = warning_texts(plan, analysis)
    assert len(texts) == len(warning_texts(plan)) + 1 > 1
    assert f"Warnings: {len(texts)}\n" in summary_markdown("building.stl", plan, analysis)
    advice = advise(texts)
    label = warnings_label(texts, advice)
    kinds = "1 kind" if len(advice) == 1 else f"{len(advice)} kinds"
    assert label == f"Warnings: {len(texts)} ({kinds}), what to change (click)"
    # a feasible fold adds nothing: the plan's warnings alone, above and below
    fine = SimpleNamespace(feasible=True, problems=[], total_time_ms=1000.0)
    alone = warning_texts(plan, fine)
    assert f"Warnings: {len(alone)}\n" in summary_markdown("building.stl", plan, fine)
    assert warnings_label(alone, advise(alone)).startswith(f"Warnings: {len(alone)} (")


def test_the_warnings_folder_stays_while_the_next_plans_fold_is_analysed(app):
    """A folder whose warnings all came from the fold analysis was hidden by each re-plan
    until its analysis came, and viser shows a hidden folder again closed: a user who
    had opened it saw it fold shut at every change."""
    result = app.session.result
    assert not warning_texts(result.plan)  # the wall lines: the plan has no warnings
    problem = Notice("thread_force", "chain {chain}: too heavy", chain=1, f=9.0, limit=5.0)
    heavy = SimpleNamespace(feasible=False, problems=[problem], total_time_ms=1000.0)
    folder = app.summary.warnings_folder
    app.summary.show(replace(result, analysis=heavy))
    assert folder.visible and folder.label.startswith("Warnings: 1 (")
    app.summary.show(replace(result, analysis=None))  # the next plan, its fold pending
    assert folder.visible and folder.label == ANALYSING_LABEL
    app.summary.show(replace(result, analysis=heavy))  # ... and its analysis
    assert folder.visible and folder.label.startswith("Warnings: 1 (")
    fine = SimpleNamespace(feasible=True, problems=[], total_time_ms=1000.0)
    app.summary.show(replace(result, analysis=None))
    app.summary.show(replace(result, analysis=fine))  # nothing to warn of: it goes
    assert not folder.visible
    app.summary.show(replace(result, analysis=None))  # a closed-and-hidden folder stays so
    assert not folder.visible
    app.summary.show(replace(result, analysis=heavy))
    app.summary.show(replace(result, analysis=None))
    app.summary.analysis_failed(result)  # no analysis is coming
    assert not folder.visible


def test_a_plan_whose_analysis_a_failed_design_skipped_is_analysed(app, monkeypatch):
    """A design asked for while a plan is published skips that plan's fold analysis (the
    newer plan's comes instead); when the newer design fails to plan, the plan stays shown
    and is analysed then, so its Warnings folder does not say the fold is being checked
    for ever (and the forces and fixes get their analysis)."""
    real_compute, real_show = app.pipeline.compute, app.view.show_plan

    def compute(design, progress=None):
        if design.settings.particles_per_chain == 33:
            raise InputError("no plan with 33 particles")
        return real_compute(design, progress)

    def show_plan(plan):  # a newer design asked for while this plan is published
        real_show(plan)
        if plan.display.particles_per_chain == 9:
            app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=33)))

    problem = Notice("thread_force", "chain {chain}: too heavy", chain=1, f=9.0, limit=5.0)
    heavy = SimpleNamespace(feasible=False, problems=[problem], total_time_ms=1000.0)
    folder = app.summary.warnings_folder
    app.summary.show(replace(app.session.result, analysis=heavy))  # the folder open
    assert folder.visible
    monkeypatch.setattr(app.pipeline, "compute", compute)
    monkeypatch.setattr(app.view, "show_plan", show_plan)
    app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=9)))
    assert app.wait_idle(60)
    shown = app.session.result
    assert app.session.design.settings.particles_per_chain == 33  # asked for, failed
    assert shown.design.settings.particles_per_chain == 9 and shown.analysis is not None
    assert not (folder.visible and folder.label == ANALYSING_LABEL)
    monkeypatch.undo()
    app.session.undo()
    app.session.undo()
    assert app.wait_idle(60)
