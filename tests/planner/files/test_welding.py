"""weld_vertices against numpy's row-wise unique; the STL soup path of load_mesh against trimesh;
the section of a welded and an unwelded mesh (they must be bit-identical)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from support.meshes import ABSENT, MESHES

from chainfold.planner.display.slicing import section_segments
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import dumps_plan, load_mesh, plan_to_dict, welding
from chainfold.planner.plan_model import DisplaySettings


def _reference_weld(vertices, faces):
    """Ground truth: numpy's unique over the referenced rows (-0.0 taken as 0.0)."""
    vertices = np.asarray(vertices, dtype=np.float64) + 0.0
    faces = np.asarray(faces)
    used = np.unique(faces)
    rows, inverse = np.unique(vertices[used], axis=0, return_inverse=True)
    lookup = np.full(len(vertices), -1)
    lookup[used] = inverse.ravel()
    return rows, lookup[faces]


def _check_weld(vertices, faces):
    welded, new_faces = welding.weld_vertices(vertices, faces)
    rows, ref_faces = _reference_weld(vertices, faces)
    assert len(welded) == len(rows)
    np.testing.assert_array_equal(welded[new_faces], np.asarray(vertices, float)[faces])
    # the same partition of corners: equal reference ids <=> equal welded ids
    _, a = np.unique(new_faces.ravel(), return_inverse=True)
    _, b = np.unique(ref_faces.ravel(), return_inverse=True)
    pairs = np.unique(np.column_stack([a.ravel(), b.ravel()]), axis=0)
    assert len(pairs) == len(rows)
    # in order of first occurrence among the referenced rows
    used = np.unique(np.asarray(faces))
    clean = np.asarray(vertices, dtype=np.float64)[used] + 0.0
    first = np.sort(used[np.unique(clean, axis=0, return_index=True)[1]])
    np.testing.assert_array_equal(welded, np.asarray(vertices, dtype=np.float64)[first])


def test_weld_by_hand():
    v = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [-0.0, 0, 0], [9, 9, 9]]
    welded, faces = welding.weld_vertices(v, [[0, 1, 2], [3, 2, 4]])
    assert welded.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert faces.tolist() == [[0, 1, 2], [1, 2, 0]]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), values=st.integers(1, 4), rows=st.integers(1, 300))
def test_weld_matches_numpy_unique(seed, values, rows):
    rng = np.random.default_rng(seed)
    vertices = rng.integers(-values, values + 1, (rows, 3)).astype(float) * 0.5
    vertices[rng.random((rows, 3)) < 0.2] *= -1.0  # -0.0 beside 0.0
    faces = rng.integers(0, rows, (max(rows // 2, 1), 3))
    _check_weld(vertices, faces)


def test_weld_survives_hash_collisions(monkeypatch):
    # every hash equal: the neighbour comparison must still keep different points apart
    monkeypatch.setattr(welding, "_MIX", (np.uint64(0), np.uint64(0)))
    rng = np.random.default_rng(3)
    vertices = rng.integers(0, 3, (500, 3)).astype(float)
    faces = rng.integers(0, 500, (200, 3))
    _check_weld(vertices, faces)


def test_weld_of_a_real_soup():
    sphere = trimesh.creation.icosphere(subdivisions=3)
    soup = sphere.vertices[sphere.faces].reshape(-1, 3)
    welded, faces = welding.weld_vertices(soup, np.arange(len(soup)).reshape(-1, 3))
    assert len(welded) == len(sphere.vertices)
    np.testing.assert_array_equal(welded[faces], sphere.vertices[sphere.faces])


def _stl(triangles: np.ndarray) -> bytes:
    """A binary STL of (m, 3, 3) corners, written by hand (normals 0)."""
    head = b"chainfold test".ljust(80, b" ") + struct.pack("<I", len(triangles))
    record = np.zeros(len(triangles), dtype=[("n", "<f4", 3), ("c", "<f4", (3, 3)), ("a", "<u2")])
    record["c"] = triangles
    return head + record.tobytes()


def test_binary_stl_reads_like_trimesh_and_drops_degenerate_faces():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=10.0)
    triangles = sphere.vertices[sphere.faces]
    triangles = np.concatenate([triangles, [[[0, 0, 0], [1, 1, 1], [2, 2, 2]]]])  # zero area
    data = _stl(triangles)
    loaded = load_mesh(data, name="s.stl", weld=False)
    assert loaded.warnings == ("s.stl: dropped 1 degenerate face(s)",)
    reference = trimesh.load(trimesh.util.wrap_as_stream(data), file_type="stl", process=False)
    np.testing.assert_array_equal(loaded.mesh.vertices, reference.vertices[: 3 * len(sphere.faces)])
    assert len(loaded.mesh.faces) == len(sphere.faces)
    welded = load_mesh(data, name="s.stl")
    assert len(welded.mesh.vertices) == len(sphere.vertices) and welded.mesh.is_watertight
    assert welded.warnings == loaded.warnings


def test_unwelded_and_welded_meshes_section_and_plan_identically():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    sphere.apply_scale([40, 25, 45])
    sphere.apply_translation([3.3, 30, -50])
    data = _stl(sphere.vertices[sphere.faces])
    soup = load_mesh(data, name="s.stl", weld=False)
    welded = load_mesh(data, name="s.stl")
    xs = np.linspace(-35, 35, 15)
    for a, b in zip(
        section_segments(soup.mesh.vertices, soup.mesh.faces, xs),
        section_segments(welded.mesh.vertices, welded.mesh.faces, xs),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
    settings = DisplaySettings(chains=8, pitch=9.0, edge_length=4.0, particles_per_chain=120)
    plans = [
        dumps_plan(plan_to_dict(plan_display(m, settings, transform=np.eye(4))))
        for m in (soup, welded)
    ]
    assert plans[0] == plans[1]


@pytest.mark.skipif(not MESHES.is_dir(), reason=ABSENT)
def test_real_stl_welds_like_trimesh():
    path = MESHES / "face_illusion_vase.stl"
    reference = trimesh.load(path, process=True)
    loaded = load_mesh(path)
    assert len(loaded.mesh.faces) == len(reference.faces)
    assert len(loaded.mesh.vertices) == len(reference.vertices)
    np.testing.assert_allclose(loaded.mesh.bounds, reference.bounds)


@pytest.mark.parametrize("name", ["building", "pyramid"])
def test_bundled_stl_examples_plan_alike_welded_or_not(name):
    from chainfold.assets import bundled_path

    path = bundled_path("examples", name)
    if path is None:
        pytest.skip(f"no bundled example {name!r}")
    settings = DisplaySettings()
    soup, welded = (plan_display(load_mesh(path, weld=w), settings) for w in (False, True))
    assert len(soup.chains) == len(welded.chains)
    a, b = plan_to_dict(soup), plan_to_dict(welded)  # automatic placement, then the section
    assert a["source"]["transform"] == b["source"]["transform"]
    assert a["chains"] == b["chains"]
