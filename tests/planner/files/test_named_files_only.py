"""A project, a plan or a browser names only what the user chose: bundled examples by
name, never by a path (a project naming ``/etc/...`` or ``../`` used to load that file)."""

from __future__ import annotations

import json

import pytest

from chainfold.assets import bundled_path
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import InputError
from chainfold.planner.files.models import read_example
from chainfold.planner.files.project import project_from_bytes, project_to_bytes

PATHS = [
    "/etc/hostname",
    "/etc/passwd",
    "../profiles/prototype.json",
    "../../README.md",
    "examples/building.stl",
    "..",
    "",
    "building.stl\0.txt",
]


@pytest.mark.parametrize("name", PATHS)
def test_a_path_names_no_bundled_file(name):
    assert bundled_path("examples", name) is None
    assert bundled_path("profiles", name) is None


@pytest.mark.parametrize("name", PATHS)
def test_read_example_refuses_a_path(name):
    with pytest.raises(InputError, match="no bundled example"):
        read_example(name)


@pytest.mark.parametrize("name", PATHS)
def test_a_project_naming_a_path_as_its_example_is_refused(name):
    design = Design(model=read_example("pyramid"), placement=Placement())
    data = json.loads(project_to_bytes(design, embed_model=False))
    assert data["model"]["example"] == "pyramid.stl"
    data["model"]["example"] = name
    with pytest.raises(InputError, match="no bundled example"):
        project_from_bytes(json.dumps(data).encode())


def test_bundled_names_still_work():
    assert bundled_path("examples", "building").name == "building.stl"
    assert bundled_path("examples", "building.stl").name == "building.stl"
    assert bundled_path("profiles", "prototype").name == "prototype.json"
    assert bundled_path("nonsense", "building") is None
