"""Small files that expand: the triangles a scene places are counted from its graph before
any instance is copied (docs/limits.md), so an instancing bomb is one line, at once."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
import trimesh

from chainfold.planner import limits
from chainfold.planner.files import load_mesh


def _instanced(copies: int, file_type: str) -> bytes:
    """One 1,280-face ball placed by ``copies`` scene nodes."""
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.icosphere(subdivisions=3), geom_name="ball", node_name="n0")
    for i in range(1, copies):
        scene.graph.update(
            frame_to=f"n{i}", frame_from=scene.graph.base_frame, geometry="ball", matrix=np.eye(4)
        )
    return scene.export(file_type=file_type)


def test_a_node_instanced_thousands_of_times_is_refused_before_it_is_read(monkeypatch):
    monkeypatch.setenv("CHAINFOLD_MAX_TRIANGLES", "1000000")
    start = time.perf_counter()
    with pytest.raises(limits.LimitError, match="bomb.glb places 5,120,000 triangles"):
        load_mesh(_instanced(4_000, "glb"), name="bomb.glb")
    assert time.perf_counter() - start < 2


def test_a_nested_node_tree_is_counted_without_walking_every_path(monkeypatch):
    """Each level lists the next one ten times: 10**12 placements in a 3 KB file."""
    doc = {
        "asset": {"version": "2.0"},
        "accessors": [{"count": 3}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}] + [{"children": [k] * 10} for k in range(12)],
        "scenes": [{"nodes": [12]}],
    }
    start = time.perf_counter()
    with pytest.raises(limits.LimitError, match="places 1,000,000,000,000 triangles"):
        load_mesh(json.dumps(doc).encode(), name="tree.gltf")
    assert time.perf_counter() - start < 1


def test_many_primitives_over_one_buffer_are_counted(monkeypatch):
    monkeypatch.setenv("CHAINFOLD_MAX_TRIANGLES", "50000")
    doc = {
        "asset": {"version": "2.0"},
        "accessors": [{"count": 300}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}] * 1000}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
    }
    with pytest.raises(limits.LimitError, match="places 100,000 triangles"):
        load_mesh(json.dumps(doc).encode(), name="many.gltf")


def test_a_scene_within_the_limit_still_loads_every_instance():
    loaded = load_mesh(_instanced(3, "glb"), name="three.glb")
    assert len(loaded.mesh.faces) == 3 * 1280


def test_nested_ifc_mapped_items_are_counted_before_tessellation(tmp_path):
    """Ten maps of ten, eight deep: 10**8 walls from a file of a few kilobytes."""
    pytest.importorskip("ifcopenshell", reason="IFC needs the ifc extra")
    from support.hostile_cases import _mapped_ifc

    small = tmp_path / "small.ifc"
    small.write_text(_mapped_ifc(3, 2))  # 9 boxes of 12 triangles: expanded, not refused
    assert len(load_mesh(small).mesh.faces) == 9 * 12
    bomb = tmp_path / "bomb.ifc"
    bomb.write_text(_mapped_ifc(10, 8))
    start = time.perf_counter()
    with pytest.raises(limits.LimitError, match="bomb.ifc places 100,000,000 items"):
        load_mesh(bomb)
    assert time.perf_counter() - start < 1
