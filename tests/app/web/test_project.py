"""Project files: save and open a design; bad files are refused with a reason."""

import json

import pytest

from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import BrushStroke, CurveDrag, CurveOverride
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import InputError
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.files.project import project_from_bytes, project_from_dict, project_to_bytes
from chainfold.planner.plan_model import DisplaySettings


def _design(model=None):
    return Design(
        model=model,
        placement=Placement(up="+z", front="-y", fit=True, depth_scale=0.5),
        adjust=Adjust(offset=(1, 2, 3), rotation_deg=(0, 0, 30), scale=1.5),
        settings=DisplaySettings(chains=7, pitch=15.0, standoff=8.0),
        fill="relief",
        edits=(
            BrushStroke(1, 20, -30, 10, -4),
            CurveDrag(0, 0.5, 2, -1, 0.2),
            CurveOverride(15, [[10, 0], [20, -40]]),
        ),
    )


def test_round_trip_without_a_model():
    design = project_from_bytes(project_to_bytes(_design()))
    assert design.settings == DisplaySettings(chains=7, pitch=15.0, standoff=8.0)
    assert design.adjust == Adjust(offset=(1, 2, 3), rotation_deg=(0, 0, 30), scale=1.5)
    assert (design.placement.up, design.placement.front, design.placement.depth_scale) == (
        "+z",
        "-y",
        0.5,
    )
    assert design.fill == "relief" and design.model is None
    assert design.edits[:2] == _design().edits[:2]
    assert design.edits[2].points.tolist() == [[10, 0], [20, -40]]


@pytest.mark.skipif(not example_names(), reason="no bundled example models")
@pytest.mark.parametrize("embed", [True, False])
def test_round_trip_with_a_bundled_model(embed):
    model = read_example(example_names()[0])
    data = json.loads(project_to_bytes(_design(model), embed_model=embed))
    assert ("data_base64" in data["model"]) is embed
    design = project_from_dict(data)
    assert design.model.name == model.name and design.model.sha256 == model.sha256


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="chainfold-plan"), "not a chainfold project"),
        (lambda d: d.update(version=7), "version 7"),
        (lambda d: d["display"].update(chains=0), "chains must be"),
        (lambda d: d.update(fill="foam"), "unknown fill mode"),
        (lambda d: d["edits"].append({"type": "smudge"}), "unknown edit type"),
        (lambda d: d["edits"].append({"type": "brush", "x": 1}), "needs u, v, radius"),
        (lambda d: d.update(model={"name": "x.stl"}), "neither embedded"),
        (lambda d: d.update(model={"name": "x.stl", "data_base64": "@@"}), "not valid base64"),
    ],
)
def test_bad_projects_are_refused(change, message):
    data = json.loads(project_to_bytes(_design()))
    change(data)
    with pytest.raises(InputError, match=message):
        project_from_dict(data)


def test_not_json():
    with pytest.raises(InputError, match="not (valid )?JSON"):
        project_from_bytes(b"\x00\x01")
