"""placement_transform: every up and front option, fit, depth scale, explicit transform."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from support.meshes import box

from chainfold.planner.display.placement import (
    AXES,
    Placement,
    placement_transform,
    transform_vertices,
)
from chainfold.planner.errors import InputError
from chainfold.planner.files import load_mesh
from chainfold.planner.plan_model import DisplaySettings

DISPLAY = DisplaySettings(chains=10, pitch=20.0, height=100.0)  # 200 mm wide, 100 high


def _placed(mesh, placement, settings=DISPLAY):
    matrix = placement_transform(mesh, placement, settings)
    return transform_vertices(mesh.vertices, matrix), matrix


def _marked_box():
    """A 40 x 20 x 10 box (x, y, z) with a 10 mm nub on its +Y face (its 'front')."""
    return trimesh.util.concatenate(
        [box([-20, -10, -5], [20, 10, 5]), box([-2, 10, -2], [2, 20, 2])]
    )


def test_fit_width_bound_back_flush_centred():
    # box 40 wide (x), 20 deep (y), 10 high (z), front +y by its nub: uniform scale
    # min(200/40, 100/10) = 5; back at Y = 0; centred on X = 0 and on Z = -H/2
    v, _ = _placed(_marked_box(), Placement(up="+z", front="+y"))
    np.testing.assert_allclose(v.min(axis=0), [-100, 0, -75])
    np.testing.assert_allclose(v.max(axis=0), [100, 150, -25])


def test_fit_height_bound():
    tall = box([0, 0, 0], [10, 10, 200])  # min(200/10, 100/200) = 0.5
    v, _ = _placed(tall, Placement(front="+y"))
    np.testing.assert_allclose(np.ptp(v, axis=0), [5, 5, 100])
    np.testing.assert_allclose(v[:, 2].max(), 0.0)


@pytest.mark.parametrize("front", ["+x", "-x", "+y", "-y"])
def test_every_front_faces_the_viewer(front):
    # the nub points along the model's 'front' axis; after placement it must point to +Y
    nub_direction = np.array(AXES[front])
    body = box([-10, -10, -10], [10, 10, 10])
    nub = box(
        *(
            np.sort(
                np.stack(
                    [
                        nub_direction * 10 - 2 * (1 - abs(nub_direction)),
                        nub_direction * 20 + 2 * (1 - abs(nub_direction)),
                    ]
                ),
                axis=0,
            )
        )
    )
    mesh = trimesh.util.concatenate([body, nub])
    v, matrix = _placed(mesh, Placement(front=front, fit=False))
    nub_centre = transform_vertices(nub.vertices, matrix).mean(axis=0)
    body_centre = transform_vertices(body.vertices, matrix).mean(axis=0)
    direction = (nub_centre - body_centre) / np.linalg.norm(nub_centre - body_centre)
    np.testing.assert_allclose(direction, [0, 1, 0], atol=1e-9)
    assert np.linalg.det(matrix[:3, :3]) > 0  # a rotation, never a mirror


@pytest.mark.parametrize("up", ["+x", "-x", "+y", "-y", "+z", "-z"])
def test_every_up_axis_becomes_display_z(up):
    up_vector = np.array(AXES[up])
    front = "+y" if abs(up_vector[1]) < 0.5 else "+z"
    mesh = box([-1, -1, -1], [1, 1, 1])
    matrix = placement_transform(mesh, Placement(up=up, front=front, fit=False), DISPLAY)
    np.testing.assert_allclose(matrix[:3, :3] @ up_vector, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(matrix[:3, :3] @ np.array(AXES[front]), [0, 1, 0], atol=1e-12)


def test_auto_up_is_y_for_gltf_and_z_otherwise():
    tall_in_y = box([0, 0, 0], [10, 100, 10])
    glb = load_mesh(tall_in_y.export(file_type="glb"), name="t.glb")
    stl = load_mesh(tall_in_y.export(file_type="stl"), name="t.stl")
    v_glb = transform_vertices(
        glb.mesh.vertices, placement_transform(glb, Placement(fit=False), DISPLAY)
    )
    v_stl = transform_vertices(
        stl.mesh.vertices, placement_transform(stl, Placement(fit=False), DISPLAY)
    )
    assert np.ptp(v_glb[:, 2]) == pytest.approx(100_000.0)  # glTF metres -> mm, Y up
    assert np.ptp(v_stl[:, 2]) == pytest.approx(10.0)


def test_auto_front_picks_the_largest_projected_area_and_the_protruding_side():
    v, _ = _placed(_marked_box(), Placement(front="auto"))
    # 40 x 10 faces -Y/+Y beat 20 x 10 faces -X/+X; the nub side (+y) sticks out
    assert np.ptp(v[:, 0]) == pytest.approx(200.0)
    assert v[:, 1].max() == pytest.approx(150.0)  # nub in front: 20 + 10 deep, x5


def test_auto_front_of_an_open_sheet_is_the_side_it_faces():
    sheet = trimesh.Trimesh(
        [[0, 0, 0], [10, 0, 0], [10, 0, 10], [0, 0, 10]], [[0, 2, 1], [0, 3, 2]]
    )
    normal = sheet.face_normals[0]
    matrix = placement_transform(sheet, Placement(front="auto"), DISPLAY)
    np.testing.assert_allclose(
        matrix[:3, :3] @ normal / np.linalg.norm(matrix[:3, :3] @ normal), [0, 1, 0], atol=1e-12
    )


def test_depth_scale_compresses_y_only():
    full, _ = _placed(_marked_box(), Placement(front="+y"))
    half, _ = _placed(_marked_box(), Placement(front="+y", depth_scale=0.5))
    np.testing.assert_allclose(half[:, 1], full[:, 1] * 0.5)
    np.testing.assert_allclose(half[:, [0, 2]], full[:, [0, 2]])


def test_explicit_transform_is_used_exactly_after_units():
    matrix = np.eye(4)
    matrix[:3, 3] = [1, 2, 3]
    stl = load_mesh(box([0, 0, 0], [1, 1, 1]).export(file_type="stl"), name="b.stl", units="cm")
    result = placement_transform(stl, Placement(transform=matrix), DISPLAY)
    np.testing.assert_allclose(result, matrix @ np.diag([10, 10, 10, 1]))


def test_no_fit_keeps_millimetres():
    v, _ = _placed(_marked_box(), Placement(front="+y", fit=False))
    np.testing.assert_allclose(np.ptp(v, axis=0), [40, 30, 10])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"up": "up"}, r"unknown up axis 'up'; choose one of auto, \+x"),
        ({"front": "front"}, "unknown front 'front'"),
        ({"depth_scale": 0.0}, "depth scale 0.0 is outside 0.01 to 1"),
        ({"depth_scale": 1.5}, "depth scale"),
        ({"transform": np.eye(3)}, r"4x4 matrix, got shape \(3, 3\)"),
        ({"transform": np.diag([0.0, 0.0, 0.0, 1.0])}, "singular"),
        ({"transform": np.full((4, 4), np.nan)}, "NaN or infinite"),
    ],
)
def test_bad_placements(kwargs, message):
    with pytest.raises(InputError, match=message):
        Placement(**kwargs)


def test_front_along_up_is_refused():
    with pytest.raises(InputError, match=r"front \+z must be across the up axis \+z"):
        placement_transform(box([0, 0, 0], [1, 1, 1]), Placement(up="+z", front="+z"), DISPLAY)


def test_flat_model_cannot_be_fitted():
    point_like = trimesh.Trimesh([[0, 0, 0], [0, 1, 0], [0, 2, 0]], [[0, 1, 2]], process=False)
    with pytest.raises(InputError, match="no extent across the display"):
        placement_transform(point_like, Placement(front="+y"), DISPLAY)
