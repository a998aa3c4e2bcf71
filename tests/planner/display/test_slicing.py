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


def _face_by_face(vertices, faces, xs, eps) -> list[np.ndarray]:
    """The rule of section_segments one face and one plane at a time, in plain Python: the
    six candidates (edge k's crossing, interpolated from its end on the - side, then corner
    k on the plane), a face giving a segment when exactly two are real unless they are an
    edge on the plane with its third corner on the - side."""
    out = []
    for x in xs:
        segments = []
        for face in faces:
            corners = [vertices[i] for i in face]
            dots = [float(c[0] - x) for c in corners]
            signs = [0 if abs(d) <= eps else (1 if d > 0 else -1) for d in dots]
            candidates = []
            for k in range(3):
                a, b = k, (k + 1) % 3
                if signs[a] * signs[b] < 0:
                    lo, hi = (a, b) if dots[a] <= dots[b] else (b, a)
                    t = dots[lo] / (dots[lo] - dots[hi])
                    yz_lo, yz_hi = corners[lo][1:], corners[hi][1:]
                    candidates.append(yz_lo + t * (yz_hi - yz_lo))
            candidates += [corners[k][1:] for k in range(3) if signs[k] == 0]
            if len(candidates) != 2:
                continue
            if signs.count(0) == 2 and sum(signs) < 0:
                continue
            segments.append(candidates)
        out.append(np.array(segments, dtype=np.float64).reshape(-1, 2, 2))
    return out


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.booleans())
def test_segments_are_bitwise_those_of_the_rule_face_by_face(seed, on_grid):
    """Property: every segment, bit for bit and in order, is what the rule gives face by
    face; on a grid of half units the planes run through vertices, edges and whole faces."""
    rng = np.random.default_rng(seed)
    if on_grid:
        vertices = rng.integers(-6, 7, (25, 3)) * 0.5
        xs = rng.integers(-6, 7, 4) * 0.5
    else:
        vertices = rng.uniform(-3, 3, (25, 3))
        xs = rng.uniform(-3, 3, 4)
    faces = rng.integers(0, 25, (60, 3))
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    got = section_segments(vertices, faces, xs)
    want = _face_by_face(vertices, faces, xs, 1e-9 * size)
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape and g.tobytes() == w.tobytes()


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 5000), st.integers(0, 2**31 - 1))
def test_box_bounds_are_the_least_and_greatest_coordinates(n, seed):
    """Property: box_bounds gives min(axis=0) and max(axis=0) exactly, for any count
    (whole blocks of 1024 points and a remainder, or a remainder alone)."""
    from chainfold.planner.display.slicing import bounding_diagonal, box_bounds

    points = np.random.default_rng(seed).normal(0, 100, (n, 3))
    low, high = box_bounds(points)
    np.testing.assert_array_equal(low, points.min(axis=0))
    np.testing.assert_array_equal(high, points.max(axis=0))
    assert bounding_diagonal(points) == float(np.linalg.norm(np.ptp(points, axis=0)))
