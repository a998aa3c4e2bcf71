"""The plan's figures stay typed (planner.plan_figures): a chain's fidelity, the fit, the
visible relief; they become JSON objects only in the plan file and read back equal, and a
file written before a figure was recorded still reads (docs/plan-file.md "Older files")."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from chainfold.planner.display.fit import FitReport
from chainfold.planner.display.stages import plan_display
from chainfold.planner.display.summary import placement_lines
from chainfold.planner.errors import InputError
from chainfold.planner.files import dumps_plan, plan_from_dict, plan_to_dict
from chainfold.planner.files.models import read_example
from chainfold.planner.plan_figures import ChainFidelity, PlanFit, Relief
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings


@pytest.fixture(scope="module")
def bound():
    """The building with too few particles: the particles bind, seven chains follow their
    seen region, the display has a relief (docs/frames.md "Fit")."""
    loaded = read_example("building").loaded
    return plan_display(loaded, DisplaySettings(particles_per_chain=40))


def test_a_chains_fidelity_reads_back_equal_and_without_its_location():
    f = ChainFidelity(1.25, 2.5, None, 0.0, worst_point=np.array([3.0, -4.0]), worst_thick=True)
    data = f.as_dict()
    assert data == {
        "front_miss_mm": 1.25,
        "curve_miss_mm": 2.5,
        "thick_miss_mm": None,
        "outside_mm": 0.0,
    }
    back = ChainFidelity.from_dict(data)
    assert back == f and back.worst_point is None and back.worst_thick is None
    assert ChainFidelity.from_dict(None) is None
    # figures on the file's grid: written as they are; others rounded to 1e-6 mm
    assert ChainFidelity(1 / 3, 0.0).as_dict()["front_miss_mm"] == 0.333333


def test_an_older_or_odd_fidelity_object_reads_and_a_bad_one_is_named():
    older = ChainFidelity.from_dict({"front_miss_mm": 1.0, "curve_miss_mm": 2.0, "x": "?"})
    assert older == ChainFidelity(1.0, 2.0, None, None)
    assert older.shown_miss_mm == 2.0 and older.worst_mm == 2.0
    assert ChainFidelity.from_dict({}).shown_miss_mm is None
    with pytest.raises(InputError, match=r"chains\[3\]\.fidelity\.outside_mm"):
        ChainFidelity.from_dict({"outside_mm": "far"}, "chains[3].fidelity")
    with pytest.raises(InputError, match="must be a JSON object"):
        ChainFidelity.from_dict([1.0])


def test_the_fit_reads_back_equal_and_an_older_source_takes_the_defaults():
    report = FitReport("budget", 0.5, "height", "particles", 8, 79, 40, 4, 79, 3, 0.0, (8, 9))
    fit = report.plan_fit()
    assert fit.note == report.describe() and fit.seen_chains == (8, 9)
    assert PlanFit.from_dict(fit.as_dict()) == fit
    assert PlanFit.from_dict({"name": "a.stl"}) is None
    older = PlanFit.from_dict({"fit": "size", "fit_scale": 1.0, "fit_binding": "width"})
    assert older == PlanFit("size", 1.0, "width", "", 0.0, ())
    for key, bad in (("fit_scale", "half"), ("fit_seen_chains", [-1]), ("fit_note", 3)):
        with pytest.raises(InputError, match=f"source.{key}"):
            PlanFit.from_dict({**fit.as_dict(), key: bad})


def test_the_relief_reads_back_equal_and_a_malformed_one_is_none():
    relief = Relief(55.0, 50.930807, 15.0, 10.0, (163.0, 49.5, 150.0), 40.0, 20.0)
    assert Relief.from_dict(relief.as_dict(), 10.0) == relief
    assert relief.as_dict()["stands_out_mm"] == 40.0  # derived, written for readers
    assert Relief.from_dict({"front_mm": 1.0}, 10.0) is None
    assert Relief.from_dict({**relief.as_dict(), "front_mm": "deep"}, 10.0) is None
    assert Relief.from_dict(None, 10.0) is None


def test_a_plan_carries_its_figures_typed_and_its_file_reads_back_to_the_same_text(bound):
    assert all(isinstance(c.fidelity, ChainFidelity) for c in bound.chains)
    assert isinstance(bound.fit, PlanFit) and isinstance(bound.relief, Relief)
    assert bound.fit.binding == "particles" and bound.fit.seen_chains
    assert not any(k.startswith("fit") for k in bound.source.extra)
    assert "relief" not in bound.extra
    data = plan_to_dict(bound)
    assert data["source"]["fit_seen_chains"] == list(bound.fit.seen_chains)
    assert data["relief"] == bound.relief.as_dict()
    assert list(data)[-1] == "relief"  # written last, as before the figures were typed
    back = plan_from_dict(copy.deepcopy(data))  # the figures on the file's 1e-6 mm grid
    assert back.fit.as_dict() == bound.fit.as_dict()
    assert back.relief.as_dict() == bound.relief.as_dict()
    again = plan_from_dict(plan_to_dict(back))  # typed -> dict -> typed: equal
    assert again.fit == back.fit and again.relief == back.relief
    assert [c.fidelity for c in again.chains] == [c.fidelity for c in back.chains]
    assert dumps_plan(plan_to_dict(back)) == dumps_plan(data)


def test_a_plan_file_written_before_the_newer_figures_still_reads(bound):
    data = plan_to_dict(bound)
    del data["relief"]
    del data["source"]["fit_shift_mm"], data["source"]["fit_seen_chains"]
    del data["chains"][0]["fidelity"]["thick_miss_mm"]
    data["chains"][1]["fidelity"] = None
    old = plan_from_dict(data)
    assert old.relief is None and old.fit.seen_chains == () and old.fit.shift_mm == 0.0
    assert old.fit.note == bound.fit.note
    assert old.chains[0].fidelity.thick_miss_mm is None and old.chains[1].fidelity is None
    assert placement_lines(old) == placement_lines(bound)


def test_a_fit_needs_the_source_it_is_written_with():
    with pytest.raises(ValueError, match="source"):
        DisplayPlan(edge_length=10.0, chains=(), fit=PlanFit("none"))
