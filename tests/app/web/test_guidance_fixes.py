"""Checked fixes in the guidance (panels.guidance, panels.fixes): a kind's fix is worded
with its dry run's figures, a refused one says what it did and what to try, and the app
checks in the background and applies a checked fix with one click."""

from __future__ import annotations

import time

import pytest

from chainfold.app.web.app import WebApp
from chainfold.app.web.panels.fixes import SETTLE_S, FixChecker
from chainfold.app.web.panels.guidance import (
    advice_markdown,
    advise,
    checked_fix_text,
    fix_groups,
    kind_check_text,
)
from chainfold.planner.display.design import Design
from chainfold.planner.display.fix_check import Candidate, Figures, FixCheck, KindCheck, Trial
from chainfold.planner.display.stages import plan_design
from chainfold.planner.display.summary import summarize
from chainfold.planner.errors import InputError
from chainfold.planner.files.models import read_example
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import DisplaySettings

OVERFLOW = Notice("overflow", "overflow", chain=3, k=175, n=160)
RAISE = Candidate("overflow", "Raise Particles per chain to 175", lambda d: d, 1.0)
BEFORE = Figures(5, 5, 66.0)
DESIGN = Design(model=None)


def _check(*trials: Trial, complete: bool = True) -> FixCheck:
    return FixCheck(DESIGN, (KindCheck("overflow", BEFORE, trials, complete),), len(trials), 1.0)


def test_a_checked_fix_is_worded_with_its_figures():
    trial = Trial(RAISE, DESIGN, Figures(0, 0, 40.0), True)
    text = advice_markdown(advise([OVERFLOW]), check=_check(trial))
    assert (
        "**Fix:** Raise Particles per chain to 175: overflows 5 → 0, front miss 66 → 40 mm " in text
    )
    assert text.endswith("(checked)")
    assert "Raise *Particles per chain* to 175 or more" not in text  # the unchecked advice


def test_a_fix_that_made_things_worse_is_not_offered_and_says_what_to_try():
    trial = Trial(RAISE, DESIGN, Figures(0, 0, 171.0), False, "front_miss")
    text = advice_markdown(advise([OVERFLOW]), check=_check(trial))
    assert "**Fix:**" not in text
    assert (
        "**No checked fix found** (tried: Raise Particles per chain to 175: front miss 66 → 171 mm)"
        in text
    )
    assert "; try: Raise *Particles per chain* to 175 or more" in text  # the advice, as a try
    more = Trial(RAISE, DESIGN, Figures(8, 8, 60.0), False, "count")
    assert "overflows 5 → 8" in kind_check_text(_check(more).kinds[0], "")


def test_a_check_out_of_time_says_so():
    text = kind_check_text(_check(complete=False).kinds[0], "fewer chains")
    assert text == "**No checked fix found in time**; try: fewer chains"


def test_while_the_check_runs_no_fix_is_offered_and_kinds_without_a_setting_keep_their_advice():
    bridged = Notice("bridged", "bridged", chain=7, pieces=1)
    text = advice_markdown(advise([OVERFLOW, bridged]), check=True)
    first, second = text.splitlines()
    assert first.endswith("**Fix:** being checked by a dry run...")
    assert "Change:** Keep *Fill: bridge*" in second  # a choice, not a problem: not checked
    # without a checker (None) the advice is as it always was
    assert "**Change:** Raise *Particles per chain*" in advice_markdown(advise([OVERFLOW]))


SETTINGS = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=30)


@pytest.fixture(scope="module")
def app():
    """The app on the head example with too few particles: every chain overflows."""
    app = WebApp(port=0, model=read_example("head"), settings=SETTINGS)
    assert app.wait_idle(60)
    yield app
    app.stop()


def _checked(app, timeout: float = 60.0) -> FixCheck:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = app.session.result
        check = app.ctx.fixes_of(result) if result is not None else None
        if isinstance(check, FixCheck) and app.wait_idle(0):
            return check
        time.sleep(0.05)
    raise AssertionError("no fix check within the timeout")


def test_the_app_checks_in_the_background_and_applies_a_checked_fix(app):
    check = _checked(app)
    kind = check.of("overflow")
    fix = kind.fix
    assert fix is not None and fix.after.overflows == 0 < kind.before.overflows
    # the figures shown are the plan's: the current one, and the fixed design planned here
    now = summarize(app.session.result.plan)
    assert kind.before.overflows == now.overflows
    direct = summarize(plan_design(fix.design))
    assert fix.after.overflows == direct.overflows
    text, button = app.fixes.slots[0]
    assert text.visible and button.visible and text.content.endswith("(checked)")
    assert f"overflows {now.overflows} → 0" in text.content
    assert button.label == f"Apply: {fix.candidate.label}"
    assert "(checked)" in app.summary.warnings.content
    assert "**Fix:**" not in app.summary.text.content  # no unchecked fix in the summary

    class Click:
        client = None

    app.fixes._apply(Click(), 0)
    assert app.wait_idle(60)
    assert app.session.design == fix.design
    assert summarize(app.session.result.plan).overflows == 0
    assert app.display_panel.particles.value == fix.design.settings.particles_per_chain
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)


def test_a_fix_of_an_older_design_is_not_applied(app):
    check = _checked(app)
    assert check.of("overflow").fix is not None
    app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=31)))
    assert app.wait_idle(60)
    app.fixes._fixes = [(check, check.of("overflow").fix)]  # as if the old one were shown

    class Click:
        client = None

    before = app.session.design
    app.fixes._apply(Click(), 0)
    assert app.session.design is before  # refused: the design changed since the check
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)


def test_kinds_fixed_by_the_same_change_are_one_fix():
    lighter = Design(model=None, settings=DisplaySettings(particle_mass_g=0.5))
    mass = Candidate("thread_force", "Lower Particle mass (g) to 0.5", lambda d: d, 1.0)
    force = KindCheck(
        "thread_force", Figures(24, 0, 3.0), (Trial(mass, lighter, Figures(0, 0, 3.0), True),)
    )
    strength = KindCheck(
        "thread_strength", Figures(20, 0, 3.0), (Trial(mass, lighter, Figures(0, 0, 3.0), True),)
    )
    check = FixCheck(DESIGN, (force, strength), 1, 1.0)
    ((first, also),) = fix_groups(check)
    assert checked_fix_text(first.kind, first.before, first.fix, also) == (
        "Lower Particle mass (g) to 0.5: chains the straps cannot unlock 24 → 0, chains over "
        "the thread's strength 20 → 0, front miss 3 → 3 mm (checked)"
    )


def test_a_newer_design_stops_the_check_of_an_older_one(app):
    _checked(app)
    old = app.session.result
    assert not app.fix_checker._stale(old)
    app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=32)))
    assert app.wait_idle(60)
    assert app.fix_checker._stale(old)  # its check stops before its next dry run
    assert app.ctx.fixes_of(old) is None  # and is never shown with the newer plan
    # a check asked to stop runs no dry run
    planned = []
    check = app.fix_checker._check.__func__  # the same check, with a stand-in pipeline

    class Pipeline:
        def compute(self, design):
            planned.append(design)
            raise AssertionError("a stopped check planned")

        def analyse(self, plan):
            return app.pipeline.analyse(plan)

    stand_in = _stand_in(app, Pipeline(), lambda result: True)
    _, stopped = check(stand_in, app.session.result)
    assert stopped.cancelled and planned == []
    assert isinstance(_checked(app), FixCheck)  # the newest design gets its own check
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)


def test_a_dry_run_in_flight_stops_at_its_next_stage(app):
    """The user's re-plan goes first: a dry run stops once a newer design is asked for."""
    calls = []

    def stale(result) -> bool:  # fresh when settled and before the first dry run
        calls.append(result)
        return len(calls) > 2

    stand_in = _stand_in(app, app.pipeline, stale)
    _, stopped = app.fix_checker._check.__func__(stand_in, app.session.result)
    assert stopped.cancelled and len(calls) == 3


def _stand_in(app, pipeline, stale, settle_s: float = 0.0):
    """A FixChecker of ``app`` with ``pipeline`` and ``stale`` (result -> bool) standing in."""
    checker = type(
        "Checker",
        (),
        {"budget": app.fix_checker.budget, "_settled": FixChecker._settled},
    )()
    checker.pipeline, checker._stale, checker.settle_s = pipeline, stale, settle_s
    return checker


def test_the_dry_runs_wait_until_the_design_has_settled(app):
    """A user changing a setting is likely to change it again: the check's dry runs start
    once the shown design has stayed for SETTLE_S, and a design changed within it (stale)
    runs none."""
    started = []

    class Pipeline:
        def compute(self, design, progress=None):
            started.append(time.monotonic())
            raise InputError("stand-in")

        def analyse(self, plan):
            return app.pipeline.analyse(plan)

    asked = time.monotonic()
    check = app.fix_checker._check.__func__
    _, done = check(_stand_in(app, Pipeline(), lambda r: False, 0.3), app.session.result)
    assert started and started[0] - asked >= 0.3 and not done.cancelled
    started.clear()
    stale_at = asked = time.monotonic()
    stale_at += 0.1  # the user changes the design 0.1 s after this check was asked for

    def stale(result) -> bool:
        return time.monotonic() >= stale_at

    _, done = check(_stand_in(app, Pipeline(), stale, 0.3), app.session.result)
    assert done.cancelled and started == [] and time.monotonic() - asked < 0.3
    assert SETTLE_S > 0  # the app's own waits


def test_a_newer_design_that_fails_to_plan_leaves_the_shown_plan_checked(app, monkeypatch):
    """The failed design stopped the shown plan's check; the plan stays on screen, so its
    fixes are checked again rather than read "being checked" for ever."""
    _checked(app)
    shown = app.session.result
    real = app.pipeline.compute

    def compute(design, progress=None):
        if design.settings.particles_per_chain == 33:
            raise InputError("no plan with 33 particles")
        return real(design, progress)

    monkeypatch.setattr(app.pipeline, "compute", compute)
    app.ctx.checking_fixes(shown)  # its check as if just started, then stopped by the change
    app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=33)))
    check = _checked(app, timeout=30)
    assert app.session.result.generation == shown.generation  # still the plan shown
    assert not check.cancelled and check.of("overflow") is not None
    monkeypatch.undo()
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)
