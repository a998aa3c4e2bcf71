"""Fit to the particle budget (docs/frames.md "Fit"): the largest uniform scale at which
every chain fits its N particles, found on the actual plans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.meshes import ABSENT, MESHES, REAL_MESHES

from chainfold.assets import bundled_path
from chainfold.planner import tolerances as tol
from chainfold.planner.display.fit import fit_to_budget
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import place_model, plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.plan_checks import geometry_problems
from chainfold.planner.plan_model import DisplaySettings

# --- the search alone, on a probe with a known answer -------------------------------------


def _synthetic(profile, wall, xs):
    """K_j(s) = ceil(wall + s * (profile(x_j / s) - wall)): a model whose section at x
    needs profile(x) particles at the size fit (the linear law the search predicts by)."""

    def k(scale, j):
        return math.ceil(wall + scale * (profile(xs[j] / scale) - wall) - 1e-9)

    def probe(scale, chains, stop):
        out = {}
        for j in range(len(xs)) if chains is None else chains:
            out[j] = k(scale, j)
            if stop and out[j] > 100:
                break
        return out

    return probe, k


def _run(peak, width, offset, n=100, wall=40):
    xs = np.linspace(-230, 230, 24)

    def profile(x):
        return wall + (peak - wall) * max(0.0, 1 - ((x - offset) / width) ** 2)

    probe, k = _synthetic(profile, wall, xs)
    counts = probe(1.0, None, False)
    scale, every, report = fit_to_budget(
        probe, n, xs=xs, size_counts=counts, wall_particles=wall, size_limit="width"
    )

    def worst(s):
        return max(k(s, j) for j in range(len(xs)))

    return scale, every, report, worst, counts


@settings(max_examples=60, deadline=None)
@given(
    peak=st.floats(110, 400),
    width=st.floats(20, 200),
    offset=st.floats(-100, 100),
)
def test_the_search_returns_a_fitting_scale_with_an_overflow_just_above(peak, width, offset):
    # K_j need not be monotonic in the scale (a plane crosses a narrow peak, or moves
    # towards an off-centre one), so the search promises a scale that fits with an
    # overflowing one within FIT_SCALE_TOL above it, not the global largest.
    n = 100
    scale, every, report, worst, counts = _run(peak, width, offset, n)
    if max(counts.values()) <= n:
        assert scale == 1.0 and report.binding == "width"
        return
    assert report.binding == "particles" and report.probes <= 16
    if scale == tol.FIT_MIN_FILL and worst(scale) > n:
        assert not report.fits  # even half the size overflows: said, not hidden
        return
    assert worst(scale) <= n and max(every.values()) <= n and report.fits
    above = np.linspace(scale, min(1.0, scale + tol.FIT_SCALE_TOL + 1e-9), 200)[1:]
    assert any(worst(s) > n for s in above)


def test_on_a_broad_centred_peak_the_search_finds_the_largest_fitting_scale():
    # Here K_j falls with the scale for every chain: brute force knows the answer.
    n = 100
    scale, _, report, worst, _ = _run(peak=150.0, width=150.0, offset=0.0, n=n)
    grid = np.linspace(tol.FIT_MIN_FILL, 1.0, 4001)
    largest = max(s for s in grid if worst(s) <= n)
    assert worst(scale) <= n
    assert largest - tol.FIT_SCALE_TOL - 1e-9 <= scale <= largest + 1e-9
    assert report.probes <= 8


# --- on real plans ------------------------------------------------------------------------

SMALL = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=60)


def _head():
    return load_mesh(bundled_path("examples", "head"))


def test_budget_fit_plans_every_chain_and_is_the_largest_that_does():
    loaded = _head()
    size = plan_display(loaded, SMALL, placement=Placement(fit="size"))
    assert any(c.status == "overflow" for c in size.chains), "the example must overflow at size"
    plan = plan_display(loaded, SMALL)
    assert all(c.status == "ok" for c in plan.chains)
    assert geometry_problems(plan) == []
    fit = plan.fit
    assert fit.mode == "budget" and fit.binding == "particles"
    scale = fit.scale
    assert tol.FIT_MIN_FILL <= scale < 1
    # Ground truth: plans at a few larger scales (made without the search) overflow.
    larger = [scale + d for d in (0.02, 0.04, 0.08) if scale + d < 1]
    for s in larger:
        placed = place_model(loaded, Placement(fit="size"), SMALL, relative_scale=s)
        trial = plan_display(loaded, SMALL, transform=placed.transform)
        assert any(c.status == "overflow" for c in trial.chains), f"scale {s:.3f} fits too"


def test_budget_fit_keeps_the_size_fit_when_it_fits():
    roomy = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=400)
    loaded = _head()
    budget = plan_display(loaded, roomy)
    size = plan_display(loaded, roomy, placement=Placement(fit="size"))
    np.testing.assert_allclose(budget.source.transform, size.source.transform)
    assert budget.fit.binding in ("width", "height")
    assert budget.fit.scale == 1.0


def test_budget_fit_never_shrinks_below_half_and_says_why():
    tiny = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=30)
    plan = plan_display(_head(), tiny)
    fit = plan.fit
    assert fit.scale == tol.FIT_MIN_FILL
    assert any(c.status == "overflow" for c in plan.chains)
    assert "even at 50%" in fit.note


def test_fit_size_and_none_are_todays_placements():
    loaded = _head()
    old_size = place_model(loaded, Placement(fit=True), SMALL)
    assert Placement(fit=True).fit == "size" and Placement(fit=False).fit == "none"
    plan = plan_display(loaded, SMALL, placement=Placement(fit="size"))
    np.testing.assert_allclose(plan.source.transform, old_size.transform)
    assert plan.fit.mode == "size"
    none = plan_display(loaded, SMALL, placement=Placement(fit="none"))
    assert none.fit.mode == "none" and none.fit.binding is None


def test_depth_scale_lets_the_budget_fit_keep_more_size():
    loaded = _head()
    full = plan_display(loaded, SMALL).fit.scale
    relief = plan_display(loaded, SMALL, placement=Placement(depth_scale=0.3))
    assert relief.fit.scale > full
    assert all(c.status == "ok" for c in relief.chains)


@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)
@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_every_real_model_plans_without_overflow_by_default(name):
    plan = plan_display(load_mesh(MESHES / name), DisplaySettings())
    overflowing = [c.index for c in plan.chains if c.status == "overflow"]
    assert overflowing == [], plan.fit.note
    assert plan.fit.scale >= tol.FIT_MIN_FILL


def test_the_paper_planner_changes_the_walk_not_the_placement():
    loaded = _head()
    default = plan_display(loaded, SMALL)
    paper = plan_display(loaded, SMALL, planner="paper")
    np.testing.assert_allclose(paper.source.transform, default.source.transform)
    assert paper.extra["planner"] == "paper" and default.extra["planner"] != "paper"
    assert paper.fit.scale == default.fit.scale


def test_the_users_adjustment_goes_on_top_of_the_budget_fit():
    from chainfold.planner.display.adjust import Adjust, adjust_matrix

    loaded = _head()
    auto = place_model(loaded, Placement(), SMALL)
    bigger = Adjust(scale=1.5, offset=(5.0, 0.0, -10.0))
    adjusted = place_model(loaded, Placement(), SMALL, bigger)
    np.testing.assert_allclose(
        adjusted.transform, adjust_matrix(bigger, auto.centre) @ auto.transform, atol=1e-9
    )
    assert adjusted.fit.scale == auto.fit.scale and adjusted.curves is None
    # The plan is of the adjusted model: 1.5 times the fitted size may overflow.
    plan = plan_display(loaded, SMALL, transform=adjusted.transform)
    assert max(c.curve_particles for c in plan.chains) > max(
        c.curve_particles for c in plan_display(loaded, SMALL).chains
    )
