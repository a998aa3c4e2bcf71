"""IFC models as BIM viewers show them: the default choice of elements, the user's
choice of classes and storeys, the record in the plan and the project, and a house that
plans with the defaults (planner.files.ifc)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("ifcopenshell")

from support import built_models  # noqa: E402

from chainfold.app.cli import main  # noqa: E402
from chainfold.planner.display.design import Design  # noqa: E402
from chainfold.planner.display.placement import Placement  # noqa: E402
from chainfold.planner.display.stages import plan_display  # noqa: E402
from chainfold.planner.errors import InputError  # noqa: E402
from chainfold.planner.files import load_mesh  # noqa: E402
from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions, read_ifc  # noqa: E402
from chainfold.planner.files.models import read_model_file  # noqa: E402
from chainfold.planner.files.project import project_from_bytes, project_to_bytes  # noqa: E402
from chainfold.planner.plan_checks import schema_problems  # noqa: E402
from chainfold.planner.plan_model import DisplaySettings  # noqa: E402

# the IFC house is built and tessellated: the slow tier
pytestmark = pytest.mark.slow


def test_the_built_house_is_an_architects_export(house_ifc_path):
    assert 2.0e6 < house_ifc_path.stat().st_size < 3.0e6
    counts = built_models.HOUSE_COUNTS
    assert counts["IfcWall"] >= 10 and counts["IfcOpeningElement"] >= 20
    assert counts["IfcFurniture"] >= 50 and counts["IfcSpace"] == 8


def test_by_default_the_house_is_the_house(house_ifc_path):
    report = read_ifc(house_ifc_path).report
    counts = built_models.HOUSE_COUNTS  # what the builder made, not what the loader saw
    with_body = {c: n for c, n in counts.items() if c not in ("IfcBuildingStorey", "IfcRoof")}
    assert report.classes == dict(sorted(with_body.items(), key=lambda kv: (-kv[1], kv[0])))
    assert set(report.left_out) == set(DEFAULT_EXCLUDED)
    assert {"IfcWall", "IfcSlab", "IfcWindow", "IfcDoor", "IfcFurniture", "IfcStair"} <= set(
        report.shown
    )
    assert report.elements == sum(n for c, n in with_body.items() if c not in DEFAULT_EXCLUDED)
    # per storey: slab, 6 walls, 11 openings and their 11 windows and doors, 4 rooms, 28
    # pieces of furniture (and the stair below; the ceiling, 2 roof panes, 2 gables above)
    assert report.storeys == (("Level 0", 0.0, 62), ("Level 1", 3.0, 66))
    loaded = load_mesh(house_ifc_path)
    lower, upper = loaded.mesh.bounds
    # no terrain plate 1 m under the house and 3 m in front of it, no trees beside it
    assert lower[2] == pytest.approx(-0.2) and lower[1] == pytest.approx(-0.5)
    assert upper[0] == pytest.approx(built_models.WIDTH + 0.5)
    assert loaded.ifc == report


def test_openings_stay_holes(house_ifc_path):
    """The opening solids are cut out of the walls, not drawn over the holes."""
    plain = load_mesh(house_ifc_path).mesh
    filled = load_mesh(house_ifc_path, ifc=IfcOptions(include=("IfcOpeningElement",))).mesh

    # an opening solid sticks out 5 cm in front of its wall; nothing else there below the roof
    def in_front(mesh):
        v = np.asarray(mesh.vertices)
        return np.count_nonzero((v[:, 1] < -0.01) & (v[:, 1] > -0.1) & (v[:, 2] < 5.5))

    assert in_front(plain) == 0 and in_front(filled) > 0


def test_choices_of_classes_and_storeys(house_ifc_path):
    counts = built_models.HOUSE_COUNTS
    default = read_ifc(house_ifc_path).report.elements
    no_furniture = read_ifc(house_ifc_path, IfcOptions(exclude=("IfcFurnishingElement",)))
    assert "IfcFurniture" in no_furniture.report.left_out
    assert no_furniture.report.elements == default - counts["IfcFurniture"]
    spaces = read_ifc(house_ifc_path, IfcOptions(include=("ifcspace", "IfcSite")))
    assert {"IfcSpace", "IfcSite"} <= set(spaces.report.shown)
    assert spaces.vertices[:, 2].min() == pytest.approx(-built_models.PLOT[2])
    ground = read_ifc(house_ifc_path, IfcOptions(storeys=("Level 0",)))
    assert ground.vertices[:, 2].max() <= built_models.STOREY + 1e-6
    assert ground.report.elements == 62 - 11 - 4  # without its openings and rooms
    assert ground.report.to_source()["storeys"] == ["Level 0"]


def test_one_thread_reads_the_same_geometry(house_ifc_path):
    one = read_ifc(house_ifc_path, IfcOptions(threads=1))
    every = read_ifc(house_ifc_path)
    assert len(one.faces) == len(every.faces)
    np.testing.assert_allclose(one.vertices.min(axis=0), every.vertices.min(axis=0))
    np.testing.assert_allclose(one.vertices.max(axis=0), every.vertices.max(axis=0))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (IfcOptions(include=("IfcFoo",)), "'IfcFoo' is not an IFC class of the file's schema IFC4"),
        (IfcOptions(storeys=("Attic",)), "no storey 'Attic'; its storeys are 'Level 0', 'Level 1'"),
        (
            IfcOptions(exclude=("IfcBuildingElement", "IfcFurnishingElement", "IfcStair")),
            "nothing left to show",
        ),
    ],
)
def test_bad_choices_are_one_line(house_ifc_path, options, message):
    with pytest.raises(InputError, match=message):
        read_ifc(house_ifc_path, options, name="house.ifc")


def test_a_class_both_included_and_excluded_is_refused():
    with pytest.raises(InputError, match="both included and excluded: ifcspace"):
        IfcOptions(include=("IfcSpace",), exclude=("ifcspace",))


def test_the_house_plans_with_the_defaults(house_ifc_path):
    """No overflow, at least half the display's width or height, every chain's front
    profile within 1 l (docs/defaults.md)."""
    settings = DisplaySettings()
    plan = plan_display(load_mesh(house_ifc_path, weld=False), settings)
    assert all(c.status != "overflow" for c in plan.chains)
    assert plan.fit.scale >= 0.5
    l = settings.edge_length
    assert max(c.fidelity.front_miss_mm for c in plan.chains) <= 1.0 * l
    assert max(c.fidelity.outside_mm for c in plan.chains) <= 1.5 * l


def test_cli_records_the_choice_in_the_plan(house_ifc_path, tmp_path, capsys):
    out = tmp_path / "plan.json"
    args = ["plan", str(house_ifc_path), "--ifc-exclude", "IfcFurniture", "--ifc-storey", "Level 0"]
    assert main([*args, "-o", str(out)]) == 0
    assert "IFC IFC4: " in capsys.readouterr().err
    data = json.loads(out.read_text())
    record = data["source"]["ifc"]
    assert record["choice"] == {"include": [], "exclude": ["IfcFurniture"], "storeys": ["Level 0"]}
    assert "IfcFurniture" in record["left_out"] and record["storeys"] == ["Level 0"]
    assert schema_problems(data) == []


def test_cli_ifc_options_need_an_ifc_model(tmp_path, capsys):
    model = tmp_path / "b.obj"
    model.write_text("v 0 0 0\nv 10 0 0\nv 0 0 10\nf 1 2 3\n")
    assert main(["plan", str(model), "--ifc-exclude", "IfcSpace"]) == 2
    assert "need an IFC model" in capsys.readouterr().err


def test_project_files_keep_the_choice(house_ifc_path):
    options = IfcOptions(exclude=("IfcFurniture",), storeys=("Level 1",))
    model = read_model_file(house_ifc_path, ifc=options)
    design = Design(model=model, placement=Placement(fit="size"))
    again = project_from_bytes(project_to_bytes(design))
    assert again.model.loaded.ifc.options == options
    assert again.model.loaded.ifc.elements == model.loaded.ifc.elements


def test_progress_says_what_the_file_holds_then_every_element(house_ifc_path):
    heard = []
    geometry = read_ifc(house_ifc_path, progress=lambda f, m: heard.append((f, m)))
    elements = geometry.report.elements
    assert heard[0] == (0.0, geometry.report.describe())
    assert "elements shown; left out IfcOpeningElement (22)" in heard[0][1]
    assert len(heard) == elements + 1
    assert heard[-1] == (1.0, f"{elements} of {elements} elements")
