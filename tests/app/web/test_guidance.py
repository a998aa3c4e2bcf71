"""Warnings in plain words with what to change (panels.guidance), keyed on the planner's
notice codes (planner/notices.py), never on their wording."""

import pytest
from support.meshes import real_mesh

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.panels.guidance import (
    SLOW_PARTICLES,
    Advice,
    advice_markdown,
    advise,
    model_size_line,
    slow_settings_caution,
)
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.summary import all_warnings
from chainfold.planner.files.models import read_model_file
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import DisplaySettings


def _notice(code: str, **fields) -> Notice:
    """A notice whose text is only its code: guidance must not need the wording."""
    return Notice(code, code, **fields)


def test_overflows_of_many_chains_become_one_line_with_the_fix():
    texts = [
        _notice("overflow", chain=3, k=170, n=160, mm=40.0, ls=4.0),
        _notice("overflow", chain=5, k=181, n=160, mm=52.0, ls=5.2),
    ]
    (advice,) = advise(texts)
    assert advice.chains == (3, 5)
    assert advice.what == (
        "The curve of chains 3 and 5 is longer than the chain: it needs up to 181 particles, "
        "a chain has 160."
    )
    assert "Particles per chain* to 181 or more" in advice.fix


def test_bridged_pieces_say_what_happened_and_which_fill_to_choose():
    (advice,) = advise([_notice("bridged", chain=7, pieces=1)])
    assert "bridged" not in advice.what and "float free of the wall" in advice.what
    assert "*relief*" in advice.fix and "*solid*" in advice.fix


def test_an_infeasible_fold_names_the_force_and_the_settings_that_lower_it():
    problem = _notice(
        "thread_force",
        chain=2,
        run=40,
        particle=12,
        f=412.5,
        limit=319.4,
        sma_needed=30.1,
        sma=25.46,
    )
    (advice,) = advise([problem])
    assert "412.5 N" in advice.what and "319.4 N" in advice.what
    assert "Particle mass (g)" in advice.fix and "Particles per chain" in advice.fix


def test_an_unknown_text_is_kept_as_it_is():
    advice = advise(["something new the planner says", "something new the planner says"])
    assert [(a.what, a.fix) for a in advice] == [("something new the planner says", "")]
    assert advice_markdown(advice) == "- something new the planner says"


def test_the_kind_is_the_code_not_the_wording():
    # The overflow's old wording as plain text (say from a plan file) is not parsed ...
    old = "chain 3: overflow: its curve needs 170 particles, the chain has 160"
    assert advise([old]) == [Advice(old, "")]
    # ... and a notice is worded by its code whatever its text; a code the app does not
    # word (the strip planner's fallback) is shown as the planner wrote it.
    reworded = Notice("overflow", "chain {chain} is too short", chain=3, k=170, n=160)
    fallback = Notice("strip_fallback", "chain {chain}: planned by the paper's walk", chain=1)
    (worded, shown) = advise([reworded, fallback])
    assert worded.chains == (3,) and "needs up to 170 particles, a chain has 160" in worded.what
    assert shown == Advice("chain 1: planned by the paper's walk", "")


def test_the_markdown_caps_the_list():
    texts = [f"novel warning {k}" for k in range(12)]
    text = advice_markdown(advise(texts), limit=8)
    assert text.count("\n- ") == 8 and text.endswith("... and 4 more kinds of warning")


def test_a_caution_only_above_the_slow_size():
    assert slow_settings_caution(DisplaySettings(chains=24)) is None
    caution = slow_settings_caution(DisplaySettings(chains=500, particles_per_chain=160))
    assert SLOW_PARTICLES < 500 * 160
    assert caution.startswith("500 chains × 160 particles = 80,000 particles") and "Undo" in caution


def test_the_size_line():
    assert model_size_line((0.12, 0.08, 0.2), "m", 1000.0, "file") == (
        "Size: 120 × 80 × 200 mm (units: m, from the file)"
    )
    assert model_size_line((5, 5, 5), "mm", 1.0, "default").endswith(
        "(units: mm, assumed: the file does not say)"
    )


@pytest.mark.slow  # a real model
def test_every_warning_of_a_real_model_is_worded_with_a_fix():
    path = real_mesh("bunny.ply")
    design = Design(model=read_model_file(path), placement=Placement(), settings=DisplaySettings())
    result = MeshPipeline().compute(design)
    texts = all_warnings(result.plan)
    assert texts, "the bunny at the default settings has warnings"
    advice = advise(texts)
    unmatched = [a.what for a in advice if not a.fix]
    assert not unmatched, unmatched  # a planner text the app does not word yet
    over = [c.index for c in result.plan.chains if c.status == "overflow"]
    if over:
        assert any(a.chains == tuple(over) for a in advice)


def test_misses_say_what_the_particles_cannot_show():
    texts = [
        _notice("miss_thin", chain=7, mm=13.4, ls=1.34, u=10.0, v=-134.0),
        _notice("miss_thin", chain=8, mm=12.0, ls=1.2, u=10.0, v=-125.0),
        _notice("miss_erased", chain=15, mm=43.3, ls=4.33, u=10.0, v=-199.0),
    ]
    thin, erased = advise(texts)
    assert thin.chains == (7, 8) and "up to 13.4 mm" in thin.what
    assert "Edge length" in thin.fix
    assert erased.chains == (15,) and "up to 43.3 mm" in erased.what
    assert "Rotate XYZ" in erased.fix


def test_a_supply_problem_names_the_current_and_what_lowers_it():
    problem = _notice("supply", run=3, count=24, straps=6, amps=14.4, supply=10.0, most=4)
    (advice,) = advise([problem])
    assert advice.what == (
        "A motor run heats 6 straps on each of the 24 chains at once and draws 14.4 A; "
        "the supply delivers 10 A."
    )
    assert "fewer chains" in advice.fix
