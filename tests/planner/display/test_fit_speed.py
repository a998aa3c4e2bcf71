"""The fast paths of the fit to the particle budget give exactly the straightforward results
(docs/planning.md "Speed and limits"): a probe of a few chains gives the very curves a
section of the whole placed model gives, and the fitted plan is the plan a search makes
whose every probe sections the whole model and plans every chain afresh."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from support.meshes import MESHES, REAL_MESHES

from chainfold.assets import bundled_path
from chainfold.planner import tolerances as tol
from chainfold.planner.display import stages, strips
from chainfold.planner.display.chain_plans import curve_particle_counts, plan_chains
from chainfold.planner.display.face_spans import FaceSpans
from chainfold.planner.display.fit import BudgetSearch, fit_to_budget
from chainfold.planner.display.placement import (
    Placement,
    orientation,
    placement_frame,
    transform_vertices,
)
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.stages import chain_curves, plan_display, wall_curves
from chainfold.planner.files import load_mesh, plan_to_dict
from chainfold.planner.plan_model import DisplaySettings

SMALL = DisplaySettings(chains=8, pitch=20.0, height=200.0, particles_per_chain=60)

# (model, settings): a bundled example always; real models (a scan with holes, a COLLADA
# tower of open pieces) when the folder is there. Each one's centred search fits.
CASES = [(bundled_path("examples", "head"), SMALL)]
CASES += [
    (MESHES / name, DisplaySettings())
    for name in ("bunny.ply", "radio_tower.dae")
    if name in REAL_MESHES
]


def _turned(loaded):
    placement = Placement()
    turn = orientation(loaded, placement)
    return replace(placement, up=turn.up, front=turn.front)


def _whole(loaded, placement, settings, scale):
    """(matrix, every chain's curve) of the whole model placed at ``scale``: the
    straightforward probe, with no part, no cache."""
    matrix = placement_frame(loaded, placement).matrix(placement, settings, scale)
    vertices = np.asarray(loaded.mesh.vertices) @ matrix[:3, :3].T + matrix[:3, 3]
    return matrix, chain_curves(vertices, loaded.mesh.faces, settings)


def _same_curve(a, b) -> bool:
    return (
        a.index == b.index
        and np.array_equal(a.curve, b.curve)
        and a.warnings == b.warnings
        and shapely.to_wkb(a.region) == shapely.to_wkb(b.region)
    )


@pytest.mark.parametrize("path, settings", CASES, ids=[p.name for p, _ in CASES])
def test_a_probe_of_a_few_chains_gives_the_curves_of_the_whole_section(path, settings):
    loaded = load_mesh(path)
    placement = _turned(loaded)
    frame = placement_frame(loaded, placement)
    search = BudgetSearch(loaded, placement, frame, settings, FillMode.BRIDGE)
    middle = settings.chains // 2
    for scale, chains in itertools.product(
        (1.0, 0.8123, 0.5), ([middle], [middle - 1, middle + 2, 0], [settings.chains - 1])
    ):
        _, whole = _whole(loaded, placement, settings, scale)
        fast = list(search._curves(scale, chains))
        assert [c.index for c in fast] == chains
        for curve in fast:
            assert _same_curve(curve, whole[curve.index]), (scale, curve.index)


def _straightforward_plan(loaded, settings):
    """The budget fit as a plain search: every probe places the whole model, sections it
    by every plane and counts every chain's particles afresh (shift 0 only)."""
    placement = _turned(loaded)
    n = settings.particles_per_chain

    def probe(scale, chains, stop):
        _, curves = _whole(loaded, placement, settings, scale)
        counts = {}
        for j in range(settings.chains) if chains is None else chains:
            counts[j] = curve_particle_counts([curves[j]], settings)[0]
            if stop and counts[j] > n:
                break
        return counts

    scale, _, report = fit_to_budget(
        probe,
        n,
        xs=settings.chain_x(),
        size_counts=probe(1.0, None, False),
        wall_particles=curve_particle_counts(wall_curves(settings)[:1], settings)[0],
        size_limit=placement_frame(loaded, placement).size_limit(settings),
    )
    matrix, curves = _whole(loaded, placement, settings, scale)
    return scale, report, matrix, plan_chains(curves, settings)


@pytest.mark.parametrize("path, settings", CASES, ids=[p.name for p, _ in CASES])
def test_the_fitted_plan_is_the_straightforward_searchs(path, settings):
    loaded = load_mesh(path)
    fast = plan_display(loaded, settings)
    scale, report, matrix, plain = _straightforward_plan(loaded, settings)
    assert report.fits and fast.fit.shift_mm == 0.0
    assert fast.fit.scale == pytest.approx(scale, abs=1e-6)
    assert fast.fit.note == report.describe()
    assert np.array_equal(fast.source.transform, matrix)
    assert plan_to_dict(fast)["chains"] == plan_to_dict(plain)["chains"]


def test_an_axis_aligned_placement_gives_the_numbers_of_the_matrix_product():
    rng = np.random.default_rng(7)
    points = np.vstack([rng.normal(size=(500, 3)) * 300, np.zeros((2, 3)), [[1e-300, -0.0, 5]]])
    for perm, signs in itertools.product(
        itertools.permutations(range(3)), itertools.product((1, -1), repeat=3)
    ):
        matrix = np.eye(4)
        matrix[:3, :3] = 0.0
        matrix[[0, 1, 2], perm] = np.array(signs) * rng.uniform(0.01, 40, 3)
        matrix[:3, 3] = rng.normal(size=3) * 100 * rng.integers(0, 2)  # a shift, or none
        product = points @ matrix[:3, :3].T
        product += matrix[:3, 3]
        placed = transform_vertices(points, matrix)
        assert np.array_equal(placed, product) and np.array_equal(
            np.signbit(placed), np.signbit(product)
        )
        # a part of the points is placed exactly as in the whole
        assert np.array_equal(transform_vertices(points[::7], matrix), placed[::7])
    turn = np.eye(4)
    turn[:2, :2] = [[0.6, -0.8], [0.8, 0.6]]  # not axis-aligned: the matrix product
    assert np.array_equal(transform_vertices(points, turn), points @ turn[:3, :3].T + 0.0)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    faces=st.integers(0, 3000),
    wide=st.sampled_from([0.0, 0.01, 1.0]),
    planes=st.integers(1, 12),
    margin=st.sampled_from([0.0, 1e-9, 0.5]),
)
def test_the_faces_reaching_some_planes_are_those_a_pass_over_every_face_finds(
    seed, faces, wide, planes, margin
):
    rng = np.random.default_rng(seed)
    low = rng.uniform(-100, 100, faces).round(rng.integers(0, 4))  # ties and repeats too
    high = low + rng.exponential(0.5, faces) * (rng.random(faces) > wide * 0.9)
    high[: int(wide * faces) // 50] += 150.0  # a few faces across most of the model
    values = np.concatenate([rng.uniform(-120, 120, planes), rng.choice(low, min(2, faces))])
    every = np.flatnonzero(
        np.any((low[:, None] - margin <= values) & (high[:, None] + margin >= values), axis=1)
    )
    assert np.array_equal(FaceSpans(low, high).reaching(values, margin), every)


@pytest.mark.parametrize("example", ["building", "head", "pyramid", "wave"])
def test_the_thin_pieces_are_those_of_the_whole_difference(example):
    """The strip planner skips the difference of a region with its opening when nothing
    hangs on a neck and no vertex lies near the reach; the pieces it keeps are those of
    the difference every time."""
    loaded = load_mesh(bundled_path("examples", example))
    placed = stages.place_model(loaded, Placement(fit="size"), SMALL)
    regions = [c.region for c in chain_curves(placed.vertices, placed.faces, SMALL)]
    sheet = shapely.box(0, -60, 40, -40).union(shapely.box(40, -45, 90, -44))  # a thin slab
    l = SMALL.edge_length
    skipped = kept = 0
    for region in [*regions, sheet]:
        for radius in (0.3 * l, tol.STRIP_WIDTH * l / 2):
            core = strips._mitred(strips._mitred(region, -radius), radius)
            for hanging in ([], [shapely.box(-5, -50, 5, -40)]):
                every = shapely.get_parts(shapely.difference(region, core))
                expected = [
                    p
                    for p in every
                    if strips._is_feature(p, core, l) or strips._touches_any(p, hanging)
                ]
                found = strips._thin_pieces(region, core, hanging, l)
                assert [shapely.to_wkb(p) for p in found] == [shapely.to_wkb(p) for p in expected]
                skipped += not expected
                kept += bool(expected)
    assert skipped and kept  # the shortcut was taken somewhere, and the difference made
