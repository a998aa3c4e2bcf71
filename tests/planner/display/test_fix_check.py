"""Checked fixes (planner.display.fix_check): a candidate change is offered only when its dry
run is better, by the rule of the module (fewer problems of its kind, no new overflow,
the front miss and the visible relief not much worse), and the check keeps its budget.

The hand-worked cases plan with a stand-in planner whose figures are set by hand (so the
expected figures are known without the planner); the last cases dry-run the real planner
on a bundled example and compare against plans made here directly.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from chainfold.planner.display import chain_plans, sections
from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design
from chainfold.planner.display.fix_check import (
    FRONT_SLACK,
    Budget,
    Figures,
    candidates,
    checked_fixes,
    figures,
    judge,
)
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import plan_design
from chainfold.planner.display.summary import all_warnings
from chainfold.planner.files.models import read_example
from chainfold.planner.notices import Notice
from chainfold.planner.plan_figures import ChainFidelity, Relief
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings

L = 10.0  # the edge length of the hand-worked plans


def _chain(j: int, n: int, need: int, front: float) -> ChainPlan:
    """Chain j of n particles whose curve needs ``need``; it misses its front by ``front``."""
    status = "ok" if need <= n else "overflow"
    warnings = ()
    if status == "overflow":
        warnings = (Notice("overflow", "chain {chain} overflows", chain=j, k=need, n=n),)
    return ChainPlan(
        index=j,
        x=20.0 * j,
        status=status,
        curve=np.zeros((2, 2)),
        folds=("S",) * n,
        roles=("curve",) * n,
        vertices=(),
        error_mm=front,
        warnings=warnings,
        curve_particles=need,
        fidelity=ChainFidelity(front_miss_mm=front, curve_miss_mm=front),
    )


def _plan(n: int, needs, fronts, relief: float | None = None) -> DisplayPlan:
    recorded = None
    if relief is not None:  # the plan's recorded relief: its front stands out by ``relief``
        recorded = Relief(front_mm=15.0 + relief, typical_mm=15.0, straight_mm=15.0, edge_mm=L)
    chains = tuple(_chain(j, n, k, f) for j, (k, f) in enumerate(zip(needs, fronts, strict=True)))
    return DisplayPlan(edge_length=L, chains=chains, relief=recorded)


class Planner:
    """A stand-in planner: the plan of each particle count N, set by hand; counts its runs."""

    def __init__(self, plans: dict[int, DisplayPlan]) -> None:
        self.plans, self.runs = plans, []

    def __call__(self, design: Design) -> DisplayPlan:
        n = design.settings.particles_per_chain
        self.runs.append(design)
        return self.plans[n]


def _design(n: int = 100) -> Design:
    return Design(model=None, settings=DisplaySettings(chains=3, particles_per_chain=n))


def test_a_fix_that_helps_is_offered_with_its_figures():
    # 2 of 3 chains need 120 of 100 particles; at 120 every chain fits and misses by 20 mm.
    now = _plan(100, (90, 120, 110), (5.0, 66.0, 40.0))
    planner = Planner({120: _plan(120, (90, 120, 110), (5.0, 20.0, 12.0))})
    check = checked_fixes(_design(), now, planner)
    (kind,) = check.kinds
    assert kind.kind == "overflow" and kind.before == Figures(2, 2, 66.0)
    fix = kind.fix
    assert fix.candidate.label == "Raise Particles per chain to 120"
    assert fix.after == Figures(0, 0, 20.0)
    assert fix.design.settings.particles_per_chain == 120 and check.runs == 1


def test_a_fix_that_makes_the_front_miss_much_worse_is_not_offered():
    # The overflows go, but the front miss grows from 66 to 171 mm (> 66 + 25 %).
    now = _plan(100, (90, 120, 110), (5.0, 66.0, 40.0))
    planner = Planner({120: _plan(120, (90, 120, 110), (5.0, 171.0, 12.0))})
    (kind,) = checked_fixes(_design(), now, planner).kinds
    assert kind.fix is None and kind.complete
    (trial,) = kind.trials
    assert (trial.helps, trial.reason, trial.after) == (False, "front_miss", Figures(0, 0, 171.0))


def test_a_fix_that_flattens_the_display_is_not_offered():
    # The overflows go and the front miss drops, but the display stands out 40 mm, not 100.
    now = _plan(100, (90, 120, 110), (5.0, 66.0, 40.0), relief=100.0)
    planner = Planner({120: _plan(120, (90, 120, 110), (5.0, 6.0, 4.0), relief=40.0)})
    (kind,) = checked_fixes(_design(), now, planner).kinds
    assert kind.fix is None and kind.trials[0].reason == "relief"
    assert (kind.before.relief_mm, kind.trials[0].after.relief_mm) == (100.0, 40.0)


def test_the_rule_allows_a_quarter_or_one_edge_whichever_is_more():
    before = Figures(2, 2, 66.0)
    edge = 66.0 + FRONT_SLACK * 66.0  # 82.5 mm: a quarter more is the limit
    assert judge(before, Figures(0, 0, edge), L) == (True, "")
    assert judge(before, Figures(0, 0, edge + 0.1), L) == (False, "front_miss")
    small = Figures(1, 1, 4.0)  # under 4 l, one edge is the allowance
    assert judge(small, Figures(0, 0, 4.0 + L), L)[0]
    assert judge(small, Figures(0, 0, 4.0 + L + 0.1), L) == (False, "front_miss")
    assert judge(before, Figures(2, 0, 1.0), L) == (False, "count")  # no fewer of its kind
    assert judge(Figures(3, 0, 1.0), Figures(0, 1, 1.0), L) == (False, "overflows")
    flat = Figures(0, 0, 0.0, relief_mm=100.0)  # the display flattened: relief 100 -> 60 mm
    assert judge(Figures(1, 0, 0.0, 100.0), replace(flat, relief_mm=60.0), L) == (False, "relief")
    assert judge(Figures(1, 0, 0.0, 100.0), replace(flat, relief_mm=75.0), L)[0]


def test_more_particles_that_overflow_more_chains_are_not_offered():
    # The reported kind of case: more particles let the fit grow the model; more chains
    # then overflow, and the next fix would ask for more particles again.
    now = _plan(100, (90, 120, 110), (5.0, 41.0, 40.0))
    worse = _plan(120, (130, 140, 125), (157.0, 150.0, 90.0))
    (kind,) = checked_fixes(_design(), now, Planner({120: worse})).kinds
    assert kind.fix is None and kind.trials[0].reason == "count"
    assert kind.trials[0].after.count == 3


def test_the_budget_holds_and_candidates_run_cheapest_first():
    loaded = read_example("pyramid")
    design = Design(
        model=loaded,
        placement=Placement(fit="size"),
        adjust=Adjust(),
        settings=DisplaySettings(chains=3, particles_per_chain=100),
    )
    now = _plan(100, (90, 200, 110), (5.0, 66.0, 40.0))
    options = candidates(design, now, all_warnings(now))
    labels = [c.label for c in options]
    # depth and scale plan the same particles as now; more particles and the budget
    # search cost more (the search plans several probes)
    assert labels == [
        "Set Depth scale to 0.5",
        "Lower Scale to 0.5",
        "Raise Particles per chain to 200",
        "Set Fit to budget",
    ]
    assert [c.cost for c in options] == sorted(c.cost for c in options)
    worse = _plan(100, (90, 200, 110), (5.0, 66.0, 40.0))  # nothing helps
    ticks = iter(range(100))

    def clock() -> float:  # one second per reading of the clock
        return float(next(ticks))

    planned = []

    def planner(d):
        planned.append(d)
        return (
            worse
            if d.settings.particles_per_chain == 100
            else _plan(200, (90, 200, 110), (5, 9, 9))
        )

    check = checked_fixes(design, now, planner, Budget(seconds=5.0, runs=8), clock=clock)
    (kind,) = check.kinds
    # the clock reads 0 at the start, then once before each run and twice around it
    # (1, 2, 3; 4, 5, 6): a third run would start at 7 s, past the 5 s of the budget
    assert len(planned) == check.runs == 2 and not kind.complete and kind.fix is None
    check = checked_fixes(design, now, planner, Budget(seconds=1e9, runs=3))
    assert check.runs == 3 and check.kinds[0].fix.candidate.label.startswith("Raise Particles")


def test_a_newer_design_cancels_the_check_before_its_next_dry_run():
    now = _plan(100, (90, 120, 110), (5.0, 66.0, 40.0))
    planner = Planner({120: _plan(120, (90, 120, 110), (5.0, 20.0, 12.0))})
    check = checked_fixes(_design(), now, planner, cancelled=lambda: True)
    assert check.cancelled and check.runs == 0 and planner.runs == []


def test_a_check_made_stale_by_its_dry_run_runs_no_analysis_of_it():
    """The fold analysis costs about as much as a dry run: a check made stale while its
    dry run ran stops before analysing it."""
    now = _plan(100, (90, 90, 90), (5.0, 5.0, 5.0))
    problems = [Notice("thread_force", "f", chain=0, f=100.0, limit=30.0)]
    planner, analysed = Planner({100: now, 51: now}), []
    check = checked_fixes(
        _design(),
        now,
        planner,
        analyse=lambda plan: analysed.append(plan) or [],
        notices=problems,
        cancelled=lambda: bool(planner.runs),  # a newer design came during the first
    )
    assert check.cancelled and len(planner.runs) == 1 and analysed == []


class _Stale(Exception):
    """What the app's progress callback raises once a dry run is stale."""


def _stale_from_first(monkeypatch, module, name: str):
    """Count the calls of ``module.name`` (one chain's unit of a plan's work); the plan is
    stale from the first on. Returns (calls, a progress that raises _Stale once stale)."""
    calls, real = [], getattr(module, name)

    def counted(*args, **kwargs):
        calls.append(name)
        return real(*args, **kwargs)

    def progress(fraction: float, stage: str) -> None:
        if calls:
            raise _Stale

    monkeypatch.setattr(module, name, counted)
    return calls, progress


_OVERFLOWING = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=60)


def test_a_stale_budget_search_stops_within_one_chain(head, monkeypatch):
    """The budget search's probes section and plan many chain curves before the plan's
    first chain: made stale at its first chain curve, a dry run stops at the next."""
    design = Design(model=head, placement=Placement(fit="budget"), settings=_OVERFLOWING)
    calls, progress = _stale_from_first(monkeypatch, sections, "chain_curve")
    with pytest.raises(_Stale):
        plan_design(design, progress=progress)
    assert len(calls) == 1


def test_a_stale_plan_stops_within_one_chains_figures(head, monkeypatch):
    """The chains' figures (fidelity, kinematics) come after every chain's walk: made stale
    at the first chain's, a dry run stops before the second's."""
    design = Design(model=head, placement=Placement(fit="size"), settings=_OVERFLOWING)
    calls, progress = _stale_from_first(monkeypatch, chain_plans, "_chain_plan")
    with pytest.raises(_Stale):
        plan_design(design, progress=progress)
    assert len(calls) == 1


def _outcome(check):
    """A FixCheck without its timings: what was tried (the label says the design: a
    Placement compares by identity), its figures and verdicts."""
    kinds = [
        (
            k.kind,
            k.before,
            k.complete,
            [(t.candidate.label, t.after, t.helps, t.reason, t.error) for t in k.trials],
        )
        for k in check.kinds
    ]
    return kinds, check.runs, check.cancelled


def test_a_check_not_interrupted_is_the_same_with_the_progress_told(head):
    """The cancellation points change nothing when nothing cancels: dry runs told their
    progress (as the app's are) give the same check as without, the budget search's
    probes told as well. (30 particles overflow every chain even at the budget fit's
    smallest scale: each dry run is a budget search.)"""
    settings = replace(_OVERFLOWING, particles_per_chain=30)
    design = Design(model=head, placement=Placement(fit="budget"), settings=settings)
    plan = plan_design(design)
    budget = Budget(seconds=1e9, runs=3)
    stages: list[str] = []

    def told(d):
        return plan_design(d, progress=lambda fraction, stage: stages.append(stage))

    plain = checked_fixes(design, plan, plan_design, budget)
    assert _outcome(checked_fixes(design, plan, told, budget)) == _outcome(plain)
    assert plain.runs > 0 and "fitting to the particle budget" in stages


def test_kinds_of_the_fold_analysis_share_one_lighter_particle():
    # The straps cannot unlock (300 N of 30 N) and the thread breaks (300 N of 60 N):
    # one particle light enough for both is tried once, for both kinds.
    now = _plan(100, (90, 90, 90), (5.0, 5.0, 5.0))
    problems = [
        Notice("thread_force", "f", chain=0, f=100.0, limit=30.0),
        Notice("thread_strength", "s", chain=0, f=100.0, limit=60.0),
    ]
    design = _design()
    planned = []

    def planner(d):
        planned.append(d)
        n = d.settings.particles_per_chain
        return _plan(n, (90, 90, 90) if n >= 90 else (n + 1,) * 3, (5.0, 5.0, 5.0))

    def analyse(plan):
        last = planned[-1].settings  # the design just planned
        return [] if last.particle_mass_g < 1.5 or last.particles_per_chain < 90 else problems

    check = checked_fixes(design, now, planner, analyse=analyse, notices=problems)
    force, strength = check.kinds
    # fewer particles (sqrt(0.3 x 0.9) of 100 = 51) overflow every chain: refused
    assert force.trials[0].candidate.label == "Lower Particles per chain to 51"
    assert force.trials[0].reason == "overflows"
    # 4.5 g x 0.3 x 0.9 = 1.215 -> 1.2 g, for both kinds, planned once
    assert (
        force.fix.candidate.label
        == strength.fix.candidate.label
        == ("Lower Particle mass (g) to 1.2")
    )
    assert strength.fix.seconds == 0.0 and check.runs == 2


def test_without_the_analysis_its_kinds_are_not_checked():
    now = _plan(100, (90, 90, 90), (5.0, 5.0, 5.0))
    problems = [Notice("thread_force", "f", chain=0, f=100.0, limit=30.0)]
    check = checked_fixes(_design(), now, Planner({}), notices=problems)
    assert check.kinds == () and check.runs == 0


def test_a_change_out_of_range_is_refused_without_a_dry_run():
    # 3 chains x 2 000 000 particles is over the display's limit (planner.limits)
    now = _plan(100, (90, 2_000_000, 110), (5.0, 66.0, 40.0))
    check = checked_fixes(_design(), now, Planner({}))
    (trial,) = check.kinds[0].trials
    assert trial.reason == "refused" and trial.after is None and check.runs == 0


@pytest.fixture(scope="module")
def head():
    return read_example("head")


def test_on_the_real_planner_the_offered_figures_are_the_plans_own(head):
    """A dry run of the real planner, against plans made here: an overflowing display gets
    a checked fix, and its figures are those of planning the fixed design directly."""
    settings = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=60)
    design = Design(model=head, placement=Placement(fit="size"), settings=settings)
    plan = plan_design(design)
    before = figures("overflow", plan, all_warnings(plan))
    assert before.overflows > 0
    check = checked_fixes(design, plan, plan_design, Budget(seconds=60, runs=8))
    kind = check.of("overflow")
    fix = kind.fix
    assert fix is not None and kind.before == before
    direct = plan_design(fix.design)
    assert fix.after == figures("overflow", direct, all_warnings(direct))
    assert fix.after.overflows < before.overflows
    # every refused trial is refused by the rule, on the figures of its own plan
    for trial in kind.trials:
        if trial.after is not None:
            assert judge(before, trial.after, plan.edge_length) == (trial.helps, trial.reason)


def test_the_reported_case_more_particles_as_told_is_refused():
    """The reported kind of case on the bundled building: with the fit to the particle
    budget and the model scaled up by hand, raising the particles to what the overflowing
    chains need lets the fit grow the model again, and more chains overflow (20 -> 26 on
    the development machine). The dry run refuses that change; what is offered helps."""
    building = read_example("building")
    settings = DisplaySettings(
        chains=32, pitch=10.0, edge_length=15.0, particles_per_chain=80, height=500.0
    )
    design = Design(building, Placement(), Adjust(scale=1.5), settings, fill="solid")
    plan = plan_design(design)
    notices = all_warnings(plan)
    before = figures("overflow", plan, notices)
    need = max(c.curve_particles for c in plan.chains if c.status == "overflow")
    (more,) = [c for c in candidates(design, plan, notices) if c.label.startswith("Raise")]
    assert more.label == f"Raise Particles per chain to {need}"
    told = plan_design(more.change(design))
    after = figures("overflow", told, all_warnings(told))
    assert after.overflows > before.overflows > 0
    assert judge(before, after, plan.edge_length) == (False, "count")
    check = checked_fixes(design, plan, plan_design, Budget(seconds=60, runs=8))
    kind = check.of("overflow")
    assert all(t.candidate.label != more.label or not t.helps for t in kind.trials)
    if kind.fix is not None:
        assert kind.fix.after.overflows < before.overflows
        assert judge(before, kind.fix.after, plan.edge_length) == (True, "")
