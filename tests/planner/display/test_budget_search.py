"""The budget search (planner.display.fit.BudgetSearch) on a box, checked against the whole
model sectioned and counted afresh at the placement it returns."""

from dataclasses import replace

import numpy as np
import pytest
import shapely
import trimesh

from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import curve_particle_counts
from chainfold.planner.display.fit import BudgetSearch
from chainfold.planner.display.placement import (
    Placement,
    orientation,
    placement_frame,
    transform_vertices,
)
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.sections import chain_curves, wall_curves
from chainfold.planner.files import load_mesh
from chainfold.planner.plan_model import DisplaySettings

# 5 chains 25 mm apart (125 mm wide) and 200 mm high: a 100 mm cube fills the width at the
# size fit (1.25 x; the height would allow 2 x), where every chain's section needs 60
# particles; the straight wall curve alone needs 48 (what every K_j tends to as the
# scale goes to 0).
SIZE_K, WALL_K = 60, 48


def _settings(n: int) -> DisplaySettings:
    return DisplaySettings(chains=5, pitch=25.0, particles_per_chain=n, height=200.0)


@pytest.fixture(scope="module")
def cube():
    mesh = trimesh.creation.box(extents=[100, 40, 100])
    return load_mesh(mesh.export(file_type="stl"), name="box.stl")


def _search(loaded, settings):
    turn = orientation(loaded, Placement())
    placement = replace(Placement(), up=turn.up, front=turn.front)
    frame = placement_frame(loaded, placement)
    return BudgetSearch(loaded, placement, frame, settings, FillMode.BRIDGE), placement, frame


def _counts(loaded, matrix, settings) -> list[int]:
    """K_j of every chain of the whole model placed by ``matrix``, sectioned afresh."""
    vertices = transform_vertices(np.asarray(loaded.mesh.vertices), matrix)
    return curve_particle_counts(chain_curves(vertices, loaded.mesh.faces, settings), settings)


def test_the_box_needs_the_counts_this_file_names(cube):
    settings = _settings(SIZE_K)
    _, placement, frame = _search(cube, settings)
    assert frame.size_limit(settings) == "width"
    assert _counts(cube, frame.matrix(placement, settings, 1.0), settings) == [SIZE_K] * 5
    assert curve_particle_counts(wall_curves(settings)[:1], settings) == [WALL_K]


def test_a_model_that_fits_at_the_size_fit_keeps_it_with_no_probe(cube):
    settings = _settings(SIZE_K)  # the size fit's worst chain needs exactly N
    search, placement, frame = _search(cube, settings)
    fit = search.run()
    assert fit.scale == 1.0 and fit.report.fits and fit.report.probes == 0
    assert fit.report.binding == "width" and fit.report.worst_particles == SIZE_K
    assert np.array_equal(fit.matrix, frame.matrix(placement, settings, 1.0))
    whole = chain_curves(fit.vertices, cube.mesh.faces, settings)
    assert [c.index for c in fit.curves] == list(range(5))
    for mine, theirs in zip(fit.curves, whole, strict=True):
        assert np.array_equal(mine.curve, theirs.curve)
        assert shapely.to_wkb(mine.region) == shapely.to_wkb(theirs.region)


@pytest.mark.parametrize("n", [59, 55])
def test_the_search_finds_the_largest_scale_that_fits_to_its_tolerance(cube, n):
    settings = _settings(n)
    search, placement, frame = _search(cube, settings)
    fit = search.run()
    assert tol.FIT_MIN_FILL < fit.scale < 1.0 and fit.report.fits
    assert fit.report.binding == "particles" and fit.report.size_worst_particles == SIZE_K
    counts = _counts(cube, fit.matrix, settings)
    assert max(counts) == fit.report.worst_particles <= n
    bigger = frame.matrix(placement, settings, fit.scale + tol.FIT_SCALE_TOL)
    assert max(_counts(cube, bigger, settings)) > n


@pytest.mark.parametrize("n", [50, WALL_K - 1])
def test_a_model_that_overflows_at_half_size_stops_there_and_says_so(cube, n):
    # 50: the chains through the cube need 52 at half size; 47: even the wall needs 48
    fit = _search(cube, _settings(n))[0].run()
    assert fit.scale == tol.FIT_MIN_FILL and not fit.report.fits
    assert fit.report.worst_particles == max(_counts(cube, fit.matrix, _settings(n))) > n
