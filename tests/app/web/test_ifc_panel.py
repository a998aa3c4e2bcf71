"""The Model panel with an IFC house: the checklist of its element classes and storeys, a
tick that reads the model again, the one-click turn of a flat-backed relief, and the
summary's and inspector's mark of chains planned on their seen region."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

pytest.importorskip("ifcopenshell")

from support.built_models import house_ifc, relief_file  # noqa: E402

from chainfold.app.web.app import WebApp  # noqa: E402
from chainfold.app.web.panels.ifc_checklist import checklist_labels  # noqa: E402
from chainfold.app.web.panels.inspector import chain_markdown  # noqa: E402
from chainfold.app.web.panels.summary_text import summary_markdown  # noqa: E402
from chainfold.planner.display.placement import Placement, orientation, other_way  # noqa: E402
from chainfold.planner.files import load_mesh  # noqa: E402
from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions, read_ifc  # noqa: E402
from chainfold.planner.plan_model import DisplaySettings  # noqa: E402

# the IFC house is built and tessellated: the slow tier
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def house(tmp_path_factory):
    return house_ifc(tmp_path_factory.mktemp("house") / "house.ifc")


@pytest.fixture(scope="module")
def app(house):
    app = WebApp(port=0, settings=DisplaySettings(chains=6, particles_per_chain=80, height=150.0))
    assert app.wait_idle(60)
    assert app.model_panel.load(house.read_bytes(), "house.ifc", None)
    assert app.wait_idle(60)
    yield app
    app.stop()


class _Client:
    """Stands in for a browser: the panel notifies it."""

    def add_notification(self, *args, **kwargs):
        return SimpleNamespace(remove=lambda: None)


def test_the_checklist_lists_every_class_with_its_count(app):
    report = app.session.design.model.loaded.ifc
    boxes = app.model_panel.ifc.classes
    assert set(boxes) == set(report.classes)
    assert boxes["IfcWall"].label == f"IfcWall ({report.classes['IfcWall']})"
    assert boxes["IfcWall"].value and not boxes["IfcSpace"].value
    assert set(app.model_panel.ifc.storeys) == {"Level 0", "Level 1"}


def test_a_tick_reads_the_model_again(app):
    panel = app.model_panel.ifc
    before = app.session.design.model
    panel.classes["IfcFurniture"].value = False
    panel.storeys["Level 1"].value = False
    panel._changed(SimpleNamespace(client=_Client()))
    assert app.wait_idle(60)
    now = app.session.design.model.loaded.ifc
    assert now.options == IfcOptions(exclude=("IfcFurniture",), storeys=("Level 0",))
    assert app.session.design.model is not before
    assert "IfcFurniture" in app.session.result.plan.source.extra["ifc"]["left_out"]


def test_checklist_labels_and_choice_agree(house):
    report = read_ifc(house).report
    classes, storeys = checklist_labels(report)
    assert {c for c, _, ticked in classes if not ticked} == set(DEFAULT_EXCLUDED)
    assert all(ticked for _, _, ticked in storeys)
    ticked = {c for c, _, on in classes if on} | {"IfcSpace"}
    assert report.choice(ticked, ["Level 0", "Level 1"]) == IfcOptions(include=("IfcSpace",))


def test_one_click_turns_a_relief_between_hanging_and_standing(tmp_path):
    loaded = load_mesh(relief_file(tmp_path / "relief.stl"))
    auto = orientation(loaded, Placement())
    stood, why = other_way(loaded, Placement())
    assert (auto.up, auto.front) == ("+z", "+y") and orientation(loaded, stood).up == "+y"
    assert "stood on its flat -y side" in why
    hung, why = other_way(loaded, stood)
    assert (hung.up, hung.front) == ("+z", "+y") and "hung from" in why


def test_seen_region_chains_are_marked_in_the_app(house):
    everything = IfcOptions(include=tuple(c for c in DEFAULT_EXCLUDED if c != "IfcAnnotation"))
    from chainfold.planner.display.stages import plan_display

    plan = plan_display(load_mesh(house, ifc=everything, weld=False), DisplaySettings())
    seen = [c for c in plan.chains if c.follows == "seen_region"]
    assert seen
    assert "Seen region only" in summary_markdown("house.ifc", plan)
    assert "seen region" in chain_markdown(seen[0])


def test_the_loading_notification_shows_the_contents_then_the_elements(house):
    from chainfold.app.web.panels.model import _shown_on

    notes = [SimpleNamespace(body="")]
    seen = []

    def remember(fraction, message):
        progress(fraction, message)
        seen.append(notes[0].body)

    progress = _shown_on(notes, every_s=0.0)
    read_ifc(house, progress=remember)
    assert seen[0].startswith("IFC IFC4: ") and seen[-1].endswith("elements (100%)")
    throttled = _shown_on(notes, every_s=60.0)
    throttled(0.0, "contents")
    throttled(0.5, "half")
    assert notes[0].body == "contents"
