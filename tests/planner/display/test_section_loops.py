"""assemble_section's loop path (pointer jumping over a graph of degree-2 nodes) against its
general path (shapely's line merging and polygonizing), on hand-made and real sections."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh
from support.meshes import ABSENT, MESHES, REAL_MESHES

from chainfold.planner.display import regions
from chainfold.planner.display.regions import assemble_section, chain_curve
from chainfold.planner.display.slicing import section_segments
from chainfold.planner.files import load_mesh
from chainfold.planner.plan_model import DisplaySettings


def _ring(points) -> np.ndarray:
    """(k, 2, 2) segments of the closed polygon through ``points``, in a shuffled order."""
    points = np.asarray(points, dtype=float)
    segments = np.stack([points, np.roll(points, -1, axis=0)], axis=1)
    return segments[np.random.default_rng(len(points)).permutation(len(segments))]


def _general(segments, gap, monkeypatch):
    with monkeypatch.context() as patch:
        patch.setattr(regions, "_simple_loops", lambda nodes, edges: None)
        return assemble_section(segments, gap)


def _same_region(a, b) -> None:
    assert len(a.open_pieces) == len(b.open_pieces)
    assert all(shapely.equals(p, q) for p, q in zip(a.open_pieces, b.open_pieces, strict=True))
    area = max(a.polygons.area, 1e-12)
    assert shapely.symmetric_difference(a.polygons, b.polygons).area <= 1e-9 * area


def test_one_square_by_hand():
    shapes = assemble_section(_ring([[0, 0], [2, 0], [2, -1], [0, -1]]), 1e-9)
    assert shapes.polygons.area == pytest.approx(2.0)
    assert shapes.open_pieces == ()


def test_nested_and_separate_loops(monkeypatch):
    outer = _ring([[0, 0], [10, 0], [10, -10], [0, -10]])
    inner = _ring([[2, -2], [8, -2], [8, -8], [2, -8]])
    apart = _ring([[20, 0], [25, -3], [20, -6]])
    segments = np.concatenate([inner, apart, outer])
    nodes, edges = regions._graph(segments, 1e-9)
    loops = regions._simple_loops(nodes, edges)
    assert sorted(round(p.area, 9) for p in loops) == [15.0, 36.0, 100.0]
    shapes = assemble_section(segments, 1e-9)
    assert shapes.polygons.area == pytest.approx(115.0)  # the hole is filled
    _same_region(shapes, _general(segments, 1e-9, monkeypatch))


def test_touching_crossing_and_open_linework_take_the_general_path():
    a = _ring([[0, 0], [4, 0], [4, -4], [0, -4]])
    touching = _ring([[4, -4], [8, -4], [8, -8], [4, -8]])  # shares a corner: degree 4
    crossing = _ring([[2, -2], [6, -2], [6, -6], [2, -6]])  # rings cross each other
    for other in (touching, crossing):
        nodes, edges = regions._graph(np.concatenate([a, other]), 1e-9)
        assert regions._simple_loops(nodes, edges) is None
    bowtie = _ring([[0, 0], [4, -4], [4, 0], [0, -4]])  # a self-crossing loop
    nodes, edges = regions._graph(bowtie, 1e-9)
    assert regions._simple_loops(nodes, edges) is None
    nodes, edges = regions._graph(a[:3], 1e-9)  # open: two nodes of degree 1
    assert regions._simple_loops(nodes, edges) is None


@pytest.mark.parametrize("subdivisions", [1, 3])
def test_torus_sections_match_the_general_path(subdivisions, monkeypatch):
    torus = trimesh.creation.torus(
        major_radius=30, minor_radius=10, major_sections=24 * subdivisions
    )
    torus.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    torus.apply_translation([0, 45, -50])
    settings = DisplaySettings(chains=9, pitch=8.0, edge_length=4.0, height=100.0)
    xs = settings.chain_x()
    for x, segments in zip(xs, section_segments(torus.vertices, torus.faces, xs), strict=True):
        fast = assemble_section(segments, 1e-6)
        _same_region(fast, _general(segments, 1e-6, monkeypatch))
        curve, _, _ = chain_curve(segments, settings, gap=1e-6)
        with monkeypatch.context() as patch:
            patch.setattr(regions, "_simple_loops", lambda nodes, edges: None)
            reference, _, _ = chain_curve(segments, settings, gap=1e-6)
        np.testing.assert_array_equal(curve, reference, err_msg=f"x = {x}")


@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)
@pytest.mark.parametrize("name", ["bunny.ply", "lps_head.OBJ", "face_illusion_vase.stl"])
def test_real_sections_match_the_general_path(name, monkeypatch):
    if name not in REAL_MESHES:
        pytest.skip(f"{name} is not in {MESHES}")
    mesh = load_mesh(MESHES / name).mesh
    vertices = np.asarray(mesh.vertices)
    low, high = vertices[:, 0].min(), vertices[:, 0].max()
    xs = np.linspace(low, high, 13)[1:-1]
    gap = 1e-6 * float(np.linalg.norm(np.ptp(vertices, axis=0)))
    for segments in section_segments(vertices, mesh.faces, xs):
        _same_region(assemble_section(segments, gap), _general(segments, gap, monkeypatch))


@pytest.mark.parametrize("seed", range(20))
def test_the_graph_s_edges_are_numpy_s_unique_rows(seed):
    """The section graph's edges, each undirected edge once, are exactly the rows of
    ``np.unique(np.sort(edges, axis=1), axis=0)`` (what the graph was first built with):
    segments on a small grid, so points and edges repeat, with degenerate ones."""
    rng = np.random.default_rng(seed)
    segments = rng.integers(0, 6, (80, 2, 2)).astype(np.float64)
    nodes, edges = regions._graph(segments, 0.0)
    points = segments.reshape(-1, 2)
    index = {tuple(p): i for i, p in enumerate(nodes.tolist())}
    pairs = np.array([[index[tuple(p)] for p in s] for s in segments.tolist()])
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    np.testing.assert_array_equal(edges, np.unique(np.sort(pairs, axis=1), axis=0))
    np.testing.assert_array_equal(nodes, np.unique(points, axis=0))
