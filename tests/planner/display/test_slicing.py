"""section_segments against trimesh's own mesh_plane / mesh_multiplane (the reference)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from support.meshes import ABSENT, MESHES, REAL_MESHES, box
from trimesh.intersections import mesh_multiplane, mesh_plane

from chainfold.planner.display.slicing import section_segments
from chainfold.planner.errors import InputError
from chainfold.planner.files import load_mesh


def _canonical(segments_uv: np.ndarray, decimals: int = 6) -> list[tuple]:
    """Segments as a sorted list of direction-free tuples, for set comparison."""
    out = []
    for a, b in np.round(np.asarray(segments_uv).reshape(-1, 2, 2), decimals) + 0.0:
        out.append(tuple(sorted([tuple(a), tuple(b)])))
    return sorted(out)


def _reference(mesh: trimesh.Trimesh, x: float) -> list[tuple]:
    lines = mesh_plane(mesh, plane_normal=[1, 0, 0], plane_origin=[x, 0, 0])
    return _canonical(lines[:, :, 1:])


def test_one_triangle_by_hand():
    # the plane x = 0 cuts the edges (-1,0,0)-(1,0,0) at (0,0,0) and passes through
    # the vertex (0,0,2): one segment from (u,v) = (0,0) to (0,2)
    v = np.array([[-1.0, 0, 0], [1, 0, 0], [0, 0, 2]])
    (segments,) = section_segments(v, [[0, 1, 2]], [0.0])
    assert _canonical(segments) == [((0.0, 0.0), (0.0, 2.0))]


def test_box_section_is_its_rectangle():
    mesh = box([-5, 0, -30], [5, 20, -10])
    (segments,) = section_segments(mesh.vertices, mesh.faces, [1.0])
    points = segments.reshape(-1, 2)
    np.testing.assert_allclose(points.min(axis=0), [0, -30])
    np.testing.assert_allclose(points.max(axis=0), [20, -10])
    assert _canonical(segments) == _reference(mesh, 1.0)


def test_planes_through_vertices_and_edges_match_trimesh():
    # planes exactly through the box's faces and vertices hit every degenerate case
    mesh = box([-5, 0, -30], [5, 20, -10])
    xs = [-5.0, 0.0, 5.0, 7.0]
    for x, segments in zip(xs, section_segments(mesh.vertices, mesh.faces, xs), strict=True):
        assert _canonical(segments) == _reference(mesh, x), x


def test_plane_order_is_kept():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=10)
    xs = np.array([3.0, -4.0, 0.5])
    result = section_segments(mesh.vertices, mesh.faces, xs)
    for x, segments in zip(xs, result, strict=True):
        assert _canonical(segments) == _reference(mesh, x)


def test_against_mesh_multiplane_on_a_sphere():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=30)
    xs = np.linspace(-35, 35, 29)
    mine = section_segments(mesh.vertices, mesh.faces, xs)
    lines, _, _ = mesh_multiplane(mesh, [0, 0, 0], [1, 0, 0], xs)
    for segments, ref in zip(mine, lines, strict=True):
        assert len(segments) == len(ref)
    for x, segments in zip(xs, mine, strict=True):
        assert _canonical(segments) == _reference(mesh, x)


def test_neighbouring_segments_share_exact_end_points():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=30)
    (segments,) = section_segments(mesh.vertices, mesh.faces, [1.2345])
    _, counts = np.unique(segments.reshape(-1, 2), axis=0, return_counts=True)
    assert (counts == 2).all()  # a closed loop: every end point shared by exactly two segments


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-12, 12, allow_nan=False), min_size=1, max_size=6),
    st.integers(0, 2**31 - 1),
)
def test_random_meshes_and_planes_match_trimesh(xs, seed):
    rng = np.random.default_rng(seed)
    vertices = rng.uniform(-10, 10, (30, 3))
    faces = rng.integers(0, 30, (40, 3))
    faces = faces[
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    ]
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    for x, segments in zip(xs, section_segments(vertices, faces, xs), strict=True):
        assert _canonical(segments, 5) == _canonical(
            mesh_plane(mesh, [1, 0, 0], [x, 0, 0])[:, :, 1:], 5
        )


@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)
@pytest.mark.parametrize("name", ["lps_head.OBJ", "cube_gears.3mf", "radio_tower.dae"])
def test_real_meshes_match_trimesh(name):
    mesh = load_mesh(MESHES / name).mesh
    lo, hi = mesh.bounds[:, 0]
    xs = np.linspace(lo, hi, 9)[1:-1]
    for x, segments in zip(xs, section_segments(mesh.vertices, mesh.faces, xs), strict=True):
        assert _canonical(segments, 5) == _canonical(
            mesh_plane(mesh, [1, 0, 0], [x, 0, 0])[:, :, 1:], 5
        )


def test_empty_inputs_and_bad_shapes():
    assert section_segments(np.zeros((0, 3)), np.zeros((0, 3), int), [0.0, 1.0])[1].shape == (
        0,
        2,
        2,
    )
    with pytest.raises(InputError, match=r"vertices must be \(n, 3\), got \(4, 2\)"):
        section_segments(np.zeros((4, 2)), [[0, 1, 2]], [0.0])
    with pytest.raises(InputError, match=r"faces must be \(m, 3\)"):
        section_segments(np.zeros((4, 3)), [[0, 1]], [0.0])
