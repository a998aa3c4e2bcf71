"""The automatic up axis and facing (docs/frames.md "Up and front")."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh
from support.meshes import ABSENT, MESHES, REAL_MESHES

from chainfold.assets import bundled_path
from chainfold.planner.display.placement import Placement, orientation
from chainfold.planner.files import load_mesh

# Y-up -> Z-up: (x, y, z) -> (x, -z, y) is a +90 degree turn about X.
Y_UP_TO_Z_UP = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])


def _as_file(mesh: trimesh.Trimesh, suffix: str, matrix=None):
    mesh = mesh.copy()
    if matrix is not None:
        mesh.apply_transform(matrix)
    out = io.BytesIO()
    mesh.export(out, file_type=suffix)
    return load_mesh(out.getvalue(), name=f"model.{suffix}")


def _building() -> trimesh.Trimesh:
    """The bundled building (Z-up: it stands on its ground floor)."""
    return load_mesh(bundled_path("examples", "building")).mesh


@pytest.mark.parametrize("suffix", ["obj", "ply", "stl", "off"])
def test_a_z_up_building_stands_up_whatever_the_format(suffix):
    turn = orientation(_as_file(_building(), suffix), Placement())
    assert turn.up == "+z"
    assert "flat base" in turn.up_from


def _tower() -> trimesh.Trimesh:
    """A round tower with a pointed roof, Z-up: one flat base, no flat side."""
    body = trimesh.creation.cylinder(radius=40.0, height=120.0, sections=48)
    body.apply_translation([0, 0, 60.0])
    roof = trimesh.creation.cone(radius=45.0, height=50.0, sections=48)
    roof.apply_translation([0, 0, 120.0])
    return trimesh.util.concatenate([body, roof])


@pytest.mark.parametrize("suffix", ["obj", "ply", "stl", "off"])
@pytest.mark.parametrize("written_up", ["+y", "+z"])
def test_a_tower_stands_up_whatever_the_format(suffix, written_up):
    matrix = np.linalg.inv(Y_UP_TO_Z_UP) if written_up == "+y" else None
    assert orientation(_as_file(_tower(), suffix, matrix), Placement()).up == written_up


def test_a_flat_backed_relief_keeps_the_formats_usual_axis():
    # The bundled building has a flat back as large as its base: ambiguous, so the
    # format's usual axis decides (Z-up for STL, Y-up for OBJ).
    z_to_y = np.linalg.inv(Y_UP_TO_Z_UP)
    assert orientation(_as_file(_building(), "stl", z_to_y), Placement()).up == "+z"
    assert orientation(_as_file(_building(), "obj", z_to_y), Placement()).up == "+y"


def test_without_a_flat_base_the_formats_usual_axis_stays():
    ball = trimesh.creation.icosphere(subdivisions=3, radius=50.0)
    assert orientation(_as_file(ball, "obj"), Placement()).up == "+y"
    assert orientation(_as_file(ball, "stl"), Placement()).up == "+z"
    assert "no flatter base" in orientation(_as_file(ball, "obj"), Placement()).up_from


def test_a_stated_up_axis_wins_over_the_geometry():
    # glTF is Y-up by its specification: a Z-up building written as glTF lies on its back.
    turn = orientation(_as_file(_building(), "glb"), Placement())
    assert turn.up == "+y" and "GLB" in turn.up_from


def test_the_users_choice_is_kept_and_said():
    turn = orientation(_as_file(_building(), "obj"), Placement(up="-x", front="+y"))
    assert (turn.up, turn.front, turn.up_from, turn.front_from) == ("-x", "+y", "chosen", "chosen")


# What a person calls up, from looking at each model (and the meshes' own README):
# the scans (PLY, OBJ) are Y-up, glTF is Y-up, the rest Z-up.
TRUE_UP = {
    "bunny.ply": "+y",
    "lps_head.OBJ": "+y",
    "CesiumMilkTruck.glb": "+y",
    "no_indices_3storybuilding.glb": "+y",
    "face_illusion_vase.stl": "+z",
    "cube_gears.3mf": "+z",
    "house_1.dae": "+z",
    "truss_bridge.dae": "+z",
    "radio_tower.dae": "+z",
    "cafe.dae": "+z",
}


@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)
@pytest.mark.parametrize("name", sorted(TRUE_UP))
def test_every_real_model_stands_up(name):
    if not (MESHES / name).is_file():
        pytest.skip(f"{name} is not in {MESHES}")
    assert orientation(load_mesh(MESHES / name), Placement()).up == TRUE_UP[name]


@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)
def test_the_head_scan_faces_the_viewer():
    # lps_head.OBJ looks towards +Z (its nose is the frontmost point).
    loaded = load_mesh(MESHES / "lps_head.OBJ")
    turn = orientation(loaded, Placement())
    assert turn.front == "+z"
    vertices = np.asarray(loaded.mesh.vertices)
    nose = vertices[np.argmax(vertices[:, 2])]
    # The frontmost point is in the upper part of the bust (the face), not the chest.
    low, high = vertices[:, 1].min(), vertices[:, 1].max()
    assert nose[1] > low + 0.55 * (high - low)


# A facade relief with a flat back, written as a CAD tool (Z-up) or a scanner and most OBJ
# exporters (Y-up, lying on its back) write it: (format, up written, out of the wall).
RELIEFS = [("stl", "+z", "+y"), ("obj", "+z", "+y"), ("stl", "+y", "+z"), ("obj", "+y", "+z")]


@pytest.mark.parametrize(("suffix", "written_up", "out"), RELIEFS)
def test_a_wall_relief_hangs_from_its_flat_back(tmp_path, suffix, written_up, out):
    from support.built_models import relief_file

    path = relief_file(tmp_path / f"relief.{suffix}", up=written_up)
    turn = orientation(load_mesh(path), Placement())
    assert (turn.up, turn.front) == (written_up, out)
    assert "hangs from its flat back" in turn.up_from
    assert turn.front_from.startswith("away from its flat back")


def test_a_plain_slab_has_no_back():
    slab = trimesh.creation.box(extents=[300.0, 20.0, 200.0])
    turn = orientation(_as_file(slab, "stl"), Placement())
    assert "hangs" not in turn.up_from and "flat back" not in turn.front_from
