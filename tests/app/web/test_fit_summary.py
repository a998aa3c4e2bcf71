"""The app's summary of placement and fit, and chains coloured by how far they miss."""

from dataclasses import replace

import numpy as np

from chainfold.app.web.panels.fit_text import one_fix
from chainfold.app.web.panels.summary_text import summary_markdown
from chainfold.app.web.scene import geometry as geo
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files.models import read_example
from chainfold.planner.plan_model import DisplaySettings

SMALL = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=60)


def _plans():
    loaded = read_example("head").loaded
    return (
        plan_display(loaded, SMALL, placement=Placement(fit="size")),
        plan_display(loaded, SMALL),
    )


def test_the_summary_names_the_worst_chain_the_binding_limit_and_the_fix():
    size, budget = _plans()
    text = summary_markdown("head.ply", size)
    over = [c for c in size.chains if c.status == "overflow"]
    worst = max(over, key=lambda c: c.curve_particles)
    assert f"Worst chain: {worst.index} overflows (needs {worst.curve_particles} of 60" in text
    assert "Fit size (100% of the size fit): particles bind" in text
    # the fix is offered only once a dry run checked it (panels.fixes), not in the summary
    assert "**Fix:**" not in text and one_fix(size).startswith("Fit: budget")
    assert "Up +z:" in text and "Front" in text
    text = summary_markdown("head.ply", budget)
    assert "Fit budget" in text and "particles bind" in text
    assert "overflows (needs" not in text and "Worst chain:" in text


def test_the_fix_when_even_half_size_overflows_is_more_particles():
    loaded = read_example("head").loaded
    tiny = plan_display(loaded, SMALL.with_(particles_per_chain=30))
    need = max(c.curve_particles for c in tiny.chains if c.status == "overflow")
    assert one_fix(tiny).startswith(f"more particles per chain (at least {need})")
    # ... and that many particles does fit it, at the same size.
    placed = tiny.source.transform
    more = plan_display(loaded, SMALL.with_(particles_per_chain=need), transform=placed)
    assert all(c.status == "ok" for c in more.chains)


def test_chains_are_coloured_by_how_far_they_miss():
    size, budget = _plans()
    l = size.edge_length
    over = next(c for c in size.chains if c.status == "overflow")
    keep = list(range(len(over.folds)))
    colors = geo.chain_colors(over, keep, "miss", l)
    purple = {geo.MISS_COLORS["overflow"]["L"], geo.MISS_COLORS["overflow"]["R"]}
    assert {tuple(c) for c in colors} <= purple
    ok = next(c for c in budget.chains if c.status == "ok")
    keep = list(range(len(ok.folds)))
    for error, grade in ((0.5 * l, "close"), (1.5 * l, "off"), (3 * l, "far")):
        chain = replace(ok, error_mm=error, fidelity=None)
        assert geo.miss_grade(chain, l) == grade
        colors = geo.chain_colors(chain, keep, "miss", l)
        by_fold = geo.chain_colors(chain, keep, "fold", l)
        curve = [k for k in keep if chain.roles[k] == "curve"]
        if grade == "close":
            assert np.array_equal(colors, by_fold)
        else:
            expected = [geo.MISS_COLORS[grade][chain.folds[k]] for k in curve]
            assert colors[curve].tolist() == [list(c) for c in expected]
        others = [k for k in keep if chain.roles[k] != "curve"]
        assert np.array_equal(colors[others], by_fold[others])
