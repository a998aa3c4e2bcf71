"""load_mesh: every supported format, scenes merged with node transforms, units, every bad file."""

from __future__ import annotations

import io
import json
import struct

import numpy as np
import pytest
import trimesh
from support.meshes import box

from chainfold.planner.errors import InputError
from chainfold.planner.files import MESH_FORMATS, load_mesh


def _export(mesh_or_scene, file_type: str) -> bytes:
    data = mesh_or_scene.export(file_type=file_type)
    return data.encode() if isinstance(data, str) else data


@pytest.mark.parametrize(
    "file_type", ["stl", "stl_ascii", "obj", "ply", "glb", "off", "dae", "3mf"]
)
def test_every_trimesh_format_loads_a_box(file_type):
    data = _export(box([0, 0, 0], [10, 20, 30]), file_type)
    suffix = "stl" if file_type == "stl_ascii" else file_type
    loaded = load_mesh(data, name=f"box.{suffix}")
    assert len(loaded.mesh.faces) == 12
    # the box's extents survive every format (glTF and COLLADA state metres, 3MF mm)
    np.testing.assert_allclose(np.ptp(loaded.mesh.vertices, axis=0), [10, 20, 30], atol=1e-5)
    assert loaded.name == f"box.{suffix}"
    assert len(loaded.sha256) == 64


def test_gltf_with_embedded_buffer_loads():
    files = box([0, 0, 0], [1, 2, 3]).export(file_type="gltf", embed_buffers=True)
    data = files["model.gltf"]
    loaded = load_mesh(data, name="box.gltf")
    assert len(loaded.mesh.faces) == 12
    assert loaded.default_up == "+y"
    assert loaded.unit_scale == 1000.0  # glTF is metres by specification


def test_scene_is_merged_with_node_transforms():
    scene = trimesh.Scene()
    unit = trimesh.creation.box(extents=[1, 1, 1])
    scene.add_geometry(
        unit, node_name="a", transform=trimesh.transformations.translation_matrix([10, 0, 0])
    )
    scene.add_geometry(
        unit, node_name="b", transform=trimesh.transformations.translation_matrix([-10, 0, 0])
    )
    loaded = load_mesh(_export(scene, "glb"), name="two.glb")
    assert loaded.parts == 2
    assert len(loaded.mesh.faces) == 24
    np.testing.assert_allclose(loaded.mesh.bounds, [[-10.5, -0.5, -0.5], [10.5, 0.5, 0.5]])


def test_path_input_and_default_up(tmp_path):
    path = tmp_path / "b.stl"
    path.write_bytes(_export(box([0, 0, 0], [1, 1, 1]), "stl"))
    loaded = load_mesh(path)
    assert (loaded.name, loaded.format, loaded.default_up) == ("b.stl", "stl", "+z")


def test_units_option_for_formats_without_one():
    data = _export(box([0, 0, 0], [1, 1, 1]), "stl")
    assert load_mesh(data, name="a.stl").unit_scale == 1.0  # default mm
    loaded = load_mesh(data, name="a.stl", units="in")
    assert (loaded.unit_scale, loaded.units_from) == (25.4, "option")
    assert load_mesh(data, name="a.stl", units="cm").unit_scale == 10.0


def test_the_files_unit_wins_over_the_option_with_a_warning():
    data = _export(box([0, 0, 0], [1, 1, 1]), "glb")
    loaded = load_mesh(data, name="a.glb", units="cm")
    assert loaded.unit_scale == 1000.0 and loaded.units_from == "file"
    assert any("--units cm ignored" in w for w in loaded.warnings)


def test_unknown_unit_is_refused():
    with pytest.raises(InputError, match="unknown unit 'yard'"):
        load_mesh(_export(box([0, 0, 0], [1, 1, 1]), "stl"), name="a.stl", units="yard")


def test_non_watertight_and_multipart_meshes_are_fine():
    sheet = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    two = trimesh.util.concatenate([sheet, box([5, 5, 5], [6, 6, 6])])
    loaded = load_mesh(_export(two, "ply"), name="open.ply")
    assert len(loaded.mesh.faces) == 13 and not loaded.mesh.is_watertight


BINARY_STL = _export(box([0, 0, 0], [1, 1, 1]), "stl")


@pytest.mark.parametrize(
    ("data", "name", "message"),
    [
        (b"", "e.stl", r"e\.stl: the file is empty"),
        (b"   \n", "e.obj", r"e\.obj: the file is empty"),
        (BINARY_STL[:-20], "t.stl", r"t\.stl: truncated STL: its header announces 12 triangles"),
        (BINARY_STL[:50], "t.stl", r"t\.stl: not an STL file \(50 bytes"),
        (b"this is not a model\n" * 10, "n.ply", r"n\.ply: not a readable PLY file"),
        (b"\x00\x01garbage" * 10, "n.glb", r"n\.glb: not a readable glTF binary file"),
        (b"<html></html>", "n.dae", r"n\.dae: not a readable COLLADA file"),
        (b"not a zip", "n.3mf", r"n\.3mf: not a readable 3MF file"),
        (b"hello\n", "n.obj", r"n\.obj: the file holds no triangles"),
        (b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "z.obj", r"z\.obj: the file holds no triangles"),
        (
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "nan.obj",
            r"nan\.obj: 1 vertex/vertices have NaN",
        ),
        (b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", "inf.obj", r"NaN or infinite"),
        (b"v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n", "d.obj", r"d\.obj: every face is degenerate"),
        (b"solid x\nendsolid x\n", "s.stl", r"s\.stl: the file holds no triangles"),
        (b"anything", "model.xyz", r"model\.xyz: '\.xyz' is not a model format chainfold reads"),
        (b"anything", "model", r"a file without suffix is not a model format"),
    ],
)
def test_bad_files_give_one_clear_error(data, name, message):
    with pytest.raises(InputError, match=message):
        load_mesh(data, name=name)


def test_size_limit(tmp_path):
    path = tmp_path / "big.stl"
    path.write_bytes(BINARY_STL)
    with pytest.raises(InputError, match=r"big\.stl: .* MB is over the 0\.0001 MB limit"):
        load_mesh(path, max_bytes=100)
    with pytest.raises(InputError, match="over the"):
        load_mesh(BINARY_STL, name="big.stl", max_bytes=100)


def test_missing_file_and_bytes_without_name(tmp_path):
    with pytest.raises(InputError, match="no such (model )?file"):
        load_mesh(tmp_path / "nope.stl")
    with pytest.raises(InputError, match="needs a file name"):
        load_mesh(BINARY_STL)


def test_supported_formats_are_listed():
    assert set(MESH_FORMATS) >= {"stl", "obj", "ply", "glb", "gltf", "off", "3mf", "dae", "ifc"}


def _ifc_wall_bytes() -> bytes:
    """A one-wall IFC model built with ifcopenshell's API (2 m x 0.2 m x 3 m)."""
    ifcopenshell = pytest.importorskip("ifcopenshell")
    api = pytest.importorskip("ifcopenshell.api")

    model = ifcopenshell.file(schema="IFC4")
    project = api.run("root.create_entity", model, ifc_class="IfcProject", name="p")
    api.run("unit.assign_unit", model)
    context = api.run("context.add_context", model, context_type="Model")
    body = api.run(
        "context.add_context",
        model,
        context_type="Model",
        context_identifier="Body",
        target_view="MODEL_VIEW",
        parent=context,
    )
    site = api.run("root.create_entity", model, ifc_class="IfcSite", name="s")
    api.run("aggregate.assign_object", model, relating_object=project, products=[site])
    wall = api.run("root.create_entity", model, ifc_class="IfcWall", name="w")
    api.run("geometry.edit_object_placement", model, product=wall)
    shape = api.run(
        "geometry.add_wall_representation",
        model,
        context=body,
        length=2.0,
        height=3.0,
        thickness=0.2,
    )
    api.run("geometry.assign_representation", model, product=wall, representation=shape)
    api.run("spatial.assign_container", model, relating_structure=site, products=[wall])
    return model.to_string().encode()


def test_ifc_through_ifcopenshell():
    loaded = load_mesh(_ifc_wall_bytes(), name="wall.ifc")
    assert loaded.unit_scale == 1000.0  # the geometry iterator gives metres
    np.testing.assert_allclose(
        sorted(np.ptp(loaded.mesh.vertices, axis=0)), [0.2, 2.0, 3.0], atol=1e-6
    )


def test_bad_ifc():
    pytest.importorskip("ifcopenshell")
    with pytest.raises(InputError, match=r"x\.ifc: not a readable IFC file"):
        load_mesh(b"ISO-10303-21;\nnonsense", name="x.ifc")


def test_json_is_not_a_mesh():
    with pytest.raises(InputError, match=r"j\.gltf: not a readable glTF file"):
        load_mesh(json.dumps({"asset": 1}).encode(), name="j.gltf")


def test_struct_header_of_empty_binary_stl():
    data = b"\0" * 80 + struct.pack("<I", 0)
    with pytest.raises(InputError, match="holds no triangles"):
        load_mesh(io.BytesIO(data).getvalue(), name="zero.stl")
