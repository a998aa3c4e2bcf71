"""The display as meshes (planner/display/display_mesh.py, chainfold export), checked
against the plan's own polygons: counts, closed plates, volumes, the surface's front."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh
from shapely.geometry import Polygon

from chainfold.app.cli import main
from chainfold.assets import bundled_path
from chainfold.planner.display.display_mesh import (
    display_surface,
    front_profile,
    particle_plates,
    plate_thickness,
)
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh, write_plan
from chainfold.planner.files.display_files import display_mesh_bytes
from chainfold.planner.plan_model import DisplaySettings


@pytest.fixture(scope="module")
def plan():
    settings = DisplaySettings(chains=6, particles_per_chain=50)
    return plan_display(load_mesh(bundled_path("examples", "building")), settings)


def test_every_particle_is_one_closed_outward_plate(plan):
    mesh = particle_plates(plan)
    shape = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    plates = shape.split(only_watertight=False)
    assert len(plates) == sum(len(c.folds) for c in plan.chains)
    assert all(p.is_watertight and p.is_winding_consistent for p in plates)
    # each plate's volume is its polygon's area times the thickness (shapely's area)
    areas = sorted(Polygon(v).area for c in plan.chains for v in c.vertices)
    volumes = sorted(p.volume / plate_thickness(plan) for p in plates)
    assert np.allclose(volumes, areas, rtol=1e-9, atol=1e-9)


def test_plates_sit_in_their_chain_planes(plan):
    mesh = particle_plates(plan)
    xs = {round(c.x, 6) for c in plan.chains}
    half = plate_thickness(plan) / 2
    assert {round(x, 6) for x in mesh.vertices[:, 0]} <= {
        round(x + d, 6) for x in xs for d in (-half, half)
    }


def test_the_surface_faces_the_viewer_and_follows_each_chain_s_front(plan):
    mesh = display_surface(plan)
    shape = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert (shape.face_normals[:, 1] > -1e-9).all()
    for chain in plan.chains:
        column = mesh.vertices[np.isclose(mesh.vertices[:, 0], chain.x)]
        # the front at every sampled height, against shapely's own cut of the particles
        for z, u in column[::7, 1:][:, ::-1]:
            line = [(-1e6, z), (1e6, z)]
            cuts = [Polygon(v).intersection(_line(line)) for v in chain.vertices]
            reach = max((c.bounds[2] for c in cuts if not c.is_empty), default=0.0)
            assert u == pytest.approx(reach, abs=1e-6)


def _line(points):
    from shapely.geometry import LineString

    return LineString(points)


def test_front_profile_by_hand():
    triangle = np.array([[0.0, 0.0], [4.0, -2.0], [0.0, -4.0]])
    assert front_profile([triangle], np.array([0.0, -1.0, -2.0, -3.0, -5.0])).tolist() == [
        0.0,
        2.0,
        4.0,
        2.0,
        0.0,
    ]


def test_the_glb_loads_back_with_the_plan_s_particles(plan):
    scene = trimesh.load(io.BytesIO(display_mesh_bytes(plan, "glb")), file_type="glb")
    assert set(scene.geometry) == {"particles", "surface"}
    plates = scene.geometry["particles"].split(only_watertight=False)
    assert len(plates) == sum(len(c.folds) for c in plan.chains)


@pytest.mark.parametrize("suffix", ["stl", "ply", "obj"])
def test_single_mesh_formats_hold_the_part_asked_for(plan, suffix):
    data = display_mesh_bytes(plan, suffix, "particles")
    loaded = trimesh.load(io.BytesIO(data), file_type=suffix, process=False)
    assert len(loaded.faces) == len(particle_plates(plan).faces)


def test_chainfold_export_writes_a_glb_and_refuses_other_suffixes(plan, tmp_path, capsys):
    path = tmp_path / "plan.json"
    write_plan(plan, path)
    assert main(["export", str(path), "-o", str(tmp_path / "display.glb")]) == 0
    assert trimesh.load(tmp_path / "display.glb").geometry["particles"].faces.size
    assert main(["export", str(path), "-o", str(tmp_path / "display.xyz")]) == 2
    assert "not 'xyz'" in capsys.readouterr().err
