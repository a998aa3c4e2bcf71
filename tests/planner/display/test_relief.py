"""The visible relief (planner.display.relief), its warning, and where it goes: the summary,
the plan file, ``chainfold plan``, projects and the app's pipeline (docs/planning.md
"Visible relief").

Ground truth is the geometry the tests build (a box's depth, hand-placed particles), never
the planner's own figures."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.app.cli import main
from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.relief import display_relief, plan_relief, relief_warning
from chainfold.planner.display.stages import plan_design, plan_display, wall_curves
from chainfold.planner.display.summary import summarize, summary_table
from chainfold.planner.files import plan_from_dict, plan_to_dict
from chainfold.planner.files.models import read_model
from chainfold.planner.files.project import project_from_dict, project_to_dict
from chainfold.planner.notices import code_of
from chainfold.planner.plan_figures import LOW_RELIEF_EDGES, Relief
from chainfold.planner.plan_model import DisplaySettings

L = 10.0
SETTINGS = DisplaySettings(chains=12, pitch=20.0, edge_length=L, particles_per_chain=120)


def _stl(extents, name="plate.stl") -> bytes:
    """A box of ``extents`` (x, y, z) mm as binary STL: the test's own model."""
    return trimesh.creation.box(extents=extents).export(file_type="stl")


@pytest.fixture(scope="module")
def plate():
    """The reported cut-out: a flat 200 x 2 x 260 mm box."""
    return read_model(_stl((200.0, 2.0, 260.0)), "plate.stl")


def _codes(plan) -> list[str]:
    return [code_of(w) for w in plan.extra.get("warnings", [])]


# -- the figure, worked by hand -------------------------------------------------------


def test_a_straight_particle_stands_out_nothing():
    square = np.array([[5.0, 0.0], [15.0, 0.0], [15.0, -10.0], [5.0, -10.0]])
    r = display_relief([[square]], height=10.0, edge_length=L, standoff=5.0)
    assert (r.front_mm, r.typical_mm, r.straight_mm, r.stands_out_mm) == (15.0, 15.0, 15.0, 0.0)
    assert r.low


def test_a_triangle_pointing_out_by_hand():
    """Apex at u = 35 halfway down a 10 mm display: the front at height v is
    10 + 25 (1 - |v + 5| / 5); sampled every l / 8 at mid-steps."""
    triangle = np.array([[10.0, 0.0], [10.0, -10.0], [35.0, -5.0]])
    r = display_relief([[triangle]], height=10.0, edge_length=L, standoff=5.0)
    v = -10.0 * (np.arange(8) + 0.5) / 8
    front = 10 + 25 * (1 - np.abs(v + 5) / 5)
    assert r.front_mm == 35.0  # the apex itself, between two sampled heights
    assert r.typical_mm == pytest.approx(np.percentile(front, 90))
    assert r.stands_out_mm == 20.0 and not r.low


def test_a_particle_below_the_display_does_not_count():
    below = np.array([[5.0, -12.0], [95.0, -12.0], [95.0, -20.0], [5.0, -20.0]])
    inside = np.array([[5.0, 0.0], [15.0, 0.0], [15.0, -10.0], [5.0, -10.0]])
    r = display_relief([[inside, below]], height=10.0, edge_length=L, standoff=5.0)
    assert r.front_mm == 15.0


def test_degenerate_plans():
    none = display_relief([], height=100.0, edge_length=L, standoff=5.0)
    assert (none.front_mm, none.typical_mm, none.stands_out_mm) == (0.0, 0.0, 0.0)
    empty = display_relief([[], []], height=100.0, edge_length=L, standoff=5.0)
    assert empty.front_mm == 0.0
    # without a model there is nothing to warn about; with one, a flat display warns
    assert relief_warning(none) is None
    flat = Relief(15.0, 14.5, 15.0, L, model_mm=(200.0, 2.0, 260.0))
    assert code_of(relief_warning(flat)) == "low_relief"


def test_all_straight_chains_stand_out_nothing_and_without_a_model_do_not_warn():
    plan = plan_chains(wall_curves(SETTINGS), SETTINGS)
    relief = plan_relief(plan)
    assert relief.front_mm == pytest.approx(SETTINGS.bracket_standoff + L)
    assert relief.stands_out_mm == 0.0 and relief.model_mm is None
    no_model = plan_design(Design(model=None, settings=SETTINGS))
    assert "low_relief" not in _codes(no_model)
    assert no_model.relief.stands_out_mm == 0.0


def test_a_box_of_known_depth_stands_out_by_its_depth():
    """A 100 x 60 x 200 box against the wall at its size in mm (fit none): the front is
    the box's 60 mm within a particle, the model's box is the box."""
    box = trimesh.creation.box(extents=(100.0, 60.0, 200.0))
    box.apply_translation((0.0, 30.0, -150.0))  # back on the wall, in the display frame
    plan = plan_display(box, SETTINGS.with_(height=300.0))
    relief = summarize(plan).relief
    assert abs(relief.front_mm - 60.0) <= L
    assert relief.stands_out_mm == pytest.approx(relief.front_mm - 15.0)
    np.testing.assert_allclose(relief.model_mm, (100.0, 60.0, 200.0))
    assert "low_relief" not in _codes(plan)


# -- the reported failure: a flat cut-out -----------------------------------------------


def test_a_flat_plate_face_on_warns_and_counts_in_the_warnings(plate):
    plan = plan_design(Design(model=plate, settings=SETTINGS))
    assert all(np.ptp(c.curve[:, 0]) == 0 for c in plan.chains)  # every chain straight
    assert "low_relief" in _codes(plan)
    summary = summarize(plan)
    assert summary.warnings >= 1 and summary.relief.low
    assert summary.relief.model_mm[1] < LOW_RELIEF_EDGES * L
    rows = [line.split() for line in summary_table(plan).splitlines()]
    assert rows[1][:2] == ["visible", "relief"]  # a row near the top
    assert ["warnings", str(summary.warnings)] in rows


def test_the_same_plate_with_a_silhouette_of_40_mm_stands_out_40_mm(plate):
    flat = plan_design(Design(model=plate, settings=SETTINGS))
    plan = plan_design(Design(model=plate, settings=SETTINGS, silhouette=40.0))
    relief = summarize(plan).relief
    assert abs(relief.front_mm - 40.0) <= L
    assert relief.silhouette_mm == 40.0 and not relief.low
    assert "low_relief" not in _codes(plan)
    assert plan.source.extra["silhouette_mm"] == 40.0
    # the model is placed where it was: same transform, same size
    np.testing.assert_allclose(plan.source.transform, flat.source.transform)
    np.testing.assert_allclose(relief.model_mm, summarize(flat).relief.model_mm)
    # the particles' own extent is the ground truth of the front
    us = [v[:, 0].max() for c in plan.chains for v in c.vertices if v[:, 1].max() >= -300]
    assert max(us) == pytest.approx(relief.front_mm)


def test_a_shallow_silhouette_still_warns_and_asks_for_more_depth(plate):
    plan = plan_design(Design(model=plate, settings=SETTINGS, silhouette=12.0))
    warning = next(w for w in plan.extra["warnings"] if code_of(w) == "low_relief")
    assert warning.fields["silhouette"] == 12.0 and "raise its depth" in warning


# -- properties --------------------------------------------------------------------------

_polygon = st.lists(st.tuples(st.floats(0, 200), st.floats(-120, 10)), min_size=3, max_size=4).map(
    np.array
)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(_polygon, max_size=4), min_size=1, max_size=3), st.floats(-50, 50))
def test_relief_moves_with_the_particles_and_never_drops_when_one_is_added(chains, shift):
    kw = dict(height=100.0, edge_length=L, standoff=5.0)
    r = display_relief(chains, **kw)
    assert r.typical_mm <= r.front_mm + 1e-9
    if any(len(c) for c in chains) and np.isfinite(_fronts_reached(chains)):
        moved = [[p + (shift, 0.0) for p in c] for c in chains]
        m = display_relief(moved, **kw)
        assert m.front_mm == pytest.approx(r.front_mm + shift, abs=1e-9)
        assert m.typical_mm == pytest.approx(r.typical_mm + shift, abs=1e-6)
    far = np.array([[300.0, -40.0], [301.0, -40.0], [300.0, -41.0]])
    more = display_relief([[*chains[0], far], *chains[1:]], **kw)
    assert more.front_mm == 301.0  # its corner, in front of every other particle
    assert more.typical_mm >= r.typical_mm - 1e-9


def _fronts_reached(chains) -> float:
    """The largest corner u inside the display (finite when some corner lies in it)."""
    us = [p[k, 0] for c in chains for p in c for k in range(len(p)) if -100 <= p[k, 1] <= 0]
    return max(us) if us else -np.inf


# -- where it goes ---------------------------------------------------------------------


def test_the_plan_file_carries_it_and_older_plans_still_read(plate):
    plan = plan_design(Design(model=plate, settings=SETTINGS, silhouette=40.0))
    data = json.loads(json.dumps(plan_to_dict(plan)))
    assert data["relief"]["silhouette_mm"] == 40.0
    assert data["relief"]["model_mm"]["depth"] == pytest.approx(2.0 * 300 / 260)
    back = summarize(plan_from_dict(data)).relief
    assert back.front_mm == pytest.approx(summarize(plan).relief.front_mm)
    del data["relief"]  # a plan written before the relief: measured from its particles
    old = summarize(plan_from_dict(data)).relief
    assert old.front_mm == pytest.approx(back.front_mm) and old.model_mm is None


def test_the_project_keeps_the_silhouette(plate):
    design = Design(model=plate, settings=SETTINGS, silhouette=40.0)
    data = json.loads(json.dumps(project_to_dict(design)))
    assert data["silhouette_mm"] == 40.0
    assert project_from_dict(data).silhouette == 40.0
    del data["silhouette_mm"]  # an older project: off
    assert project_from_dict(data).silhouette is None
    for bad in ("40", True, -1.0, 1e9):
        data["silhouette_mm"] = bad
        with pytest.raises(Exception, match="silhouette"):
            project_from_dict(data)


def test_a_new_model_starts_without_the_silhouette(plate):
    design = Design(model=plate, settings=SETTINGS).with_silhouette(40.0)
    assert design.with_model(plate, Placement()).silhouette is None


def test_the_app_pipeline_passes_it_through_and_caches_by_it(plate):
    pipeline = MeshPipeline()
    design = Design(model=plate, settings=SETTINGS)
    flat = pipeline.compute(design)
    raised = pipeline.compute(design.with_silhouette(40.0))
    assert raised.placed is not flat.placed and raised.placed.silhouette == 40.0
    assert "low_relief" in _codes(flat.plan) and "low_relief" not in _codes(raised.plan)
    assert abs(summarize(raised.plan).relief.front_mm - 40.0) <= L
    again = pipeline.compute(design.with_silhouette(40.0))
    assert again.placed is raised.placed


# -- the command line --------------------------------------------------------------------


def test_chainfold_plan_prints_the_relief_and_the_warning(tmp_path, capsys):
    model = tmp_path / "plate.stl"
    model.write_bytes(_stl((200.0, 2.0, 260.0)))
    out = tmp_path / "plan.json"
    assert main(["plan", str(model), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    rows = [line.strip() for line in err.splitlines()]
    assert "warning: the display stands out only 0.0 mm" in err and "--silhouette 45" in err
    assert any(r.startswith("visible relief") and "0.0 mm = 0.0 l beyond" in r for r in rows)
    assert any(r.split() == ["warnings", "1"] for r in rows)

    assert main(["plan", str(model), "--silhouette", "40", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    rows = [line.strip() for line in err.splitlines()]
    assert any(r.split() == ["warnings", "0"] for r in rows)
    assert "silhouette 40 mm" in err and "warning:" not in err
    data = json.loads(out.read_text())
    assert abs(data["relief"]["front_mm"] - 40.0) <= L
    assert main(["validate", str(out)]) == 0


@pytest.mark.parametrize("depth", ["0", "-5", "nan", "inf", "1e9"])
def test_chainfold_plan_refuses_a_silhouette_out_of_range_in_one_line(tmp_path, capsys, depth):
    model = tmp_path / "plate.stl"
    model.write_bytes(_stl((200.0, 2.0, 260.0)))
    assert main(["plan", str(model), "--silhouette", depth, "-o", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert "silhouette depth" in err and "Traceback" not in err and len(err.splitlines()) == 1


def test_a_display_3_mm_high_says_the_model_is_too_small_not_flat():
    """The "3OO" typo read as a 3 mm Height: a deep model then shows nothing either."""
    box = read_model(_stl((100.0, 60.0, 200.0)), "box.stl")
    plan = plan_design(Design(model=box, settings=SETTINGS.with_(height=3.0)))
    warning = next(w for w in plan.extra["warnings"] if code_of(w) == "low_relief")
    assert not warning.fields["flat"] and "too small" in warning
    plate = read_model(_stl((200.0, 2.0, 260.0)), "plate.stl")
    flat = plan_design(Design(model=plate, settings=SETTINGS))
    assert next(w for w in flat.extra["warnings"] if code_of(w) == "low_relief").fields["flat"]


def test_chainfold_plan_of_a_project_keeps_its_silhouette_and_the_option_overrides_it(
    tmp_path, capsys, plate
):
    project = tmp_path / "flat.json"
    design = Design(model=plate, settings=SETTINGS, silhouette=40.0)
    project.write_text(json.dumps(project_to_dict(design)))
    out = tmp_path / "plan.json"
    assert main(["plan", str(project), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["source"]["silhouette_mm"] == 40.0
    assert main(["plan", str(project), "--silhouette", "60", "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["source"]["silhouette_mm"] == 60.0
    assert abs(data["relief"]["front_mm"] - 60.0) <= L
    capsys.readouterr()


def test_the_app_summary_says_nothing_shows_and_words_the_fix_once(plate):
    from chainfold.app.web.panels.guidance import advise
    from chainfold.app.web.panels.summary_text import low_relief, summary_markdown

    flat = plan_design(Design(model=plate, settings=SETTINGS))
    text = summary_markdown("plate.stl", flat)
    assert "Visible relief: front 15.0 mm" in text
    assert "**Nothing of the model shows:**" in text and "(e.g. 45)" in text
    assert low_relief(flat).fields["flat"]
    worded = [a for a in advise(flat.extra["warnings"]) if "*Silhouette depth (mm)*" in a.fix]
    assert len(worded) == 1 and "45 or more" in worded[0].fix
    assert "hardly anything of the model shows" in worded[0].what
    raised = plan_design(Design(model=plate, settings=SETTINGS, silhouette=40.0))
    text = summary_markdown("plate.stl", raised)
    assert "silhouette 40 mm" in text and "Nothing of the model shows" not in text
    assert low_relief(raised) is None
