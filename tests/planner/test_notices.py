"""Notices: the planner's warnings carry their kind and figures (planner/notices.py).

The app words warnings by their code (app/web/panels/guidance.py), so each producer must
set the code and the figures its text shows; the text itself stays what the plan file and
the command line have always shown.
"""

from __future__ import annotations

import copy
import json
import pickle

import numpy as np
import pytest
from shapely.geometry import box

from chainfold.planner.display.chain_plans import ChainCurve, display_warnings, plan_chains
from chainfold.planner.files import dumps_plan, plan_from_dict, plan_to_dict
from chainfold.planner.notices import CODES, Notice, code_of
from chainfold.planner.plan_model import DisplaySettings


def test_a_notice_is_its_text_with_a_code_and_figures():
    notice = Notice("overflow", "chain {chain}: needs {k} of {n}", chain=3, k=170, n=160)
    assert notice == "chain 3: needs 170 of 160" and isinstance(notice, str)
    assert notice.code == "overflow" and dict(notice.fields) == {"chain": 3, "k": 170, "n": 160}
    assert code_of(notice) == "overflow" and code_of("plain text") is None
    for again in (copy.deepcopy(notice), pickle.loads(pickle.dumps(notice))):
        assert again == notice and again.code == "overflow" and again.fields == notice.fields
    assert json.loads(json.dumps([notice])) == ["chain 3: needs 170 of 160"]
    with pytest.raises(ValueError, match="unknown notice code"):
        Notice("no such kind", "text")
    with pytest.raises(TypeError):
        notice.fields["k"] = 1  # the figures are read-only


def test_every_code_says_what_it_means():
    assert all(isinstance(about, str) and about for about in CODES.values())


def test_a_standoff_below_half_an_edge():
    (notice,) = display_warnings(DisplaySettings(edge_length=10.0, standoff=2.0))
    assert notice == (
        "standoff 2 mm is less than l/2 = 5 mm: particles of a straight descent reach behind "
        "the wall"
    )
    assert notice.code == "standoff" and dict(notice.fields) == {"s": 2.0, "half": 5.0}


def test_an_overflow_carries_what_it_needs_and_has():
    curve = np.array([[10.0, 0.0], [10.0, -100.0]])
    settings = DisplaySettings(chains=1, height=100.0, particles_per_chain=5)
    plan = plan_chains([ChainCurve(4, 0.0, curve, (), box(-10, -100, 10, 0))], settings)
    (chain,) = plan.chains
    assert chain.status == "overflow"
    (notice,) = chain.warnings
    assert notice.code == "overflow"
    assert notice.fields["chain"] == 4 and notice.fields["n"] == 5
    assert notice.fields["k"] == chain.curve_particles > 5
    assert notice.startswith(f"chain 4: overflow: its curve needs {chain.curve_particles} ")
    # a plan file keeps the text, not the kind
    again = plan_from_dict(json.loads(dumps_plan(plan_to_dict(plan)))).chains[0].warnings
    assert again == chain.warnings and code_of(again[0]) is None


def test_a_miss_at_a_thin_feature_carries_how_far():
    # a sheet 1 mm thick, planned by the paper's walk, which erases it (tests/planner/display/
    # test_fidelity.py works the figures by hand)
    region = box(-10, -100, 10, 0).union(box(10, -21, 60, -20))
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -100]], float)
    settings = DisplaySettings(chains=1, height=100.0, particles_per_chain=80)
    plan = plan_chains([ChainCurve(0, 0.0, curve, (), region)], settings, planner="paper")
    (chain,) = plan.chains
    (notice,) = chain.warnings
    assert notice.code == "miss_thin" and notice.fields["chain"] == 0
    worst = max(chain.fidelity.front_miss_mm, chain.fidelity.curve_miss_mm)
    assert notice.fields["mm"] == pytest.approx(worst, rel=1e-9) and worst > 4 * 10.0
    assert notice.fields["ls"] == pytest.approx(notice.fields["mm"] / 10.0)
    assert f"misses its section by {notice.fields['mm']:.1f} mm" in notice
