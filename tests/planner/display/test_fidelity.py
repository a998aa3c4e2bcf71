"""The fidelity figures (docs/plan-file.md "Fidelity") on hand-worked cases.

Lattice of l = 10 from S0 = (10, 0): the cell below the rung, (0, 0, 0), has the
vertices (5, 0), (15, 0) and (10, -h), h = 8.660254.
"""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
import shapely
from fidelity_reference import reference_fidelity
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import box
from support.meshes import ABSENT, MESHES, REAL_MESHES

from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.display.fidelity import (
    chain_fidelity,
    distances_to_cells,
    front_profile,
    thick_points,
)
from chainfold.planner.display.strips import curve_region, seen_region
from chainfold.planner.files import dumps_plan, plan_from_dict, plan_to_dict, read_plan_schema
from chainfold.planner.lattice.grid import Lattice
from chainfold.planner.lattice.metrics import sample_polyline
from chainfold.planner.lattice.walk import plan_curve
from chainfold.planner.plan_model import DisplaySettings

L = 10.0
H_ROW = L * np.sqrt(3) / 2
LATTICE = Lattice.from_start([10.0, 0.0], L)


def test_distance_to_the_cell_below_the_rung():
    cells = np.array([[0, 0, 0]])
    points = [[10, -3], [10, 5], [10, -20], [25, 0]]
    # inside; 5 above the rung; 20 - h below the bottom vertex; 10 right of (15, 0)
    np.testing.assert_allclose(
        distances_to_cells(points, cells, LATTICE), [0, 5, 20 - H_ROW, 10], atol=1e-9
    )


def test_no_cells_measures_to_the_bracket():
    np.testing.assert_allclose(
        distances_to_cells([[10, -4], [13, -4]], np.zeros((0, 3)), LATTICE), [4, 5]
    )


def test_front_profile_of_a_box_on_the_wall_band():
    # band u <= 10 from v = 0 to -100, box u 0..30, v -60..-20: the front is u = 30
    # between -20 and -60 and the band's edge u = 10 elsewhere
    region = box(-10, -100, 10, 0).union(box(0, -60, 30, -20))
    front = front_profile(region, -100.0, 0.2)
    v = front[:, 1]
    # heights half a step (0.1) inside the rail and the bottom
    assert len(front) == 500 and v[0] == pytest.approx(-0.1) and v[-1] == pytest.approx(-99.9)
    inside = (v < -20) & (v > -60)
    np.testing.assert_allclose(front[inside, 0], 30)
    np.testing.assert_allclose(front[(v > -20) | (v < -60), 0], 10)


def test_front_profile_of_a_curve_alone():
    curve = np.array([[10, 0], [10, -20], [30, -20], [30, -60], [10, -60], [10, -100]])
    front = front_profile(shapely.LineString(curve), -100.0, 1.0)
    np.testing.assert_allclose(front[front[:, 1] == -40, 0], 30)
    np.testing.assert_allclose(front[front[:, 1] == -80, 0], 10)


def test_thin_sheet_points_are_not_thick():
    # a body u 0..30 and a sheet 1 mm (0.1 l) thick out to u = 60 along its top
    region = box(-10, -100, 10, 0).union(box(0, -60, 30, -20)).union(box(30, -21, 60, -20))
    points = [[20, -20], [30, -50], [30, -20], [45, -20], [45, -21]]
    # the body's top, front and (mitred) corner are thick; the sheet's top and underside not
    np.testing.assert_array_equal(thick_points(region, points, L), [1, 1, 1, 0, 0])


def test_a_sealed_recess_is_not_open_to_a_particle():
    # a body u 0..60, v -80..-20 with a pocket u 20..50, v -70..-30 whose mouth at the
    # top is 4 mm (0.4 l) wide: closing gaps narrower than l seals it
    body = box(0, -80, 60, -20).difference(box(20, -70, 50, -30)).difference(box(30, -30, 34, -20))
    region = box(-10, -100, 10, 0).union(body)
    seen = seen_region(region, L)
    assert seen.area > region.area + 30 * 40 - 1  # the pocket is filled
    points = [[20, -50], [35, -70], [0 + 60, -50]]
    np.testing.assert_array_equal(thick_points(seen, points, L), [0, 0, 1])


def test_straight_wall_chain_is_faithful():
    curve = np.array([[10.0, 0], [10, -100]])
    settings = DisplaySettings(chains=1, height=100.0, particles_per_chain=80)
    plan = plan_chains([ChainCurve(0, 0.0, curve, (), box(-10, -100, 10, 0))], settings)
    (chain,) = plan.chains
    f = chain.fidelity
    assert f.front_miss_mm == 0 and f.curve_miss_mm == 0 and f.thick_miss_mm == 0
    # the descent's centroids lie at u = 5 and 10, inside the band u <= 10; the cell the
    # curve ends in (v = -100 lies in row 11, from -11 h to -12 h) is a down triangle
    # whose centroid is h/3 above its bottom vertex: at v = -(12 - 1/3) h
    assert f.outside_mm == pytest.approx((12 - 1 / 3) * H_ROW - 100, abs=1e-6)
    assert chain.warnings == ()


def test_an_erased_sheet_is_warned_about_and_measured():
    # the sheet of the test above, planned by the paper's walk: out along its top and back
    # along its underside inside one row of cells, so loop erasure drops it
    region = box(-10, -100, 10, 0).union(box(10, -21, 60, -20))
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -100]], float)
    settings = DisplaySettings(chains=1, height=100.0, particles_per_chain=80)
    plan = plan_chains([ChainCurve(0, 0.0, curve, (), region)], settings, planner="paper")
    (chain,) = plan.chains
    f = chain.fidelity
    assert f.curve_miss_mm == pytest.approx(chain.error_mm)
    assert f.front_miss_mm > 4 * L  # the sheet's tip at u = 60 is far from u <= 15
    assert f.thick_miss_mm < L  # the wall is followed
    assert any("thinner than a particle" in w for w in chain.warnings)


def test_the_strip_planner_shows_that_sheet():
    region = box(-10, -100, 10, 0).union(box(10, -21, 60, -20))
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -100]], float)
    settings = DisplaySettings(chains=1, height=100.0, particles_per_chain=80)
    plan = plan_chains([ChainCurve(0, 0.0, curve, (), region)], settings)
    assert plan.extra["planner"] == "strip"
    f = plan.chains[0].fidelity
    assert f.front_miss_mm <= L and f.curve_miss_mm <= L
    assert f.outside_mm <= 1.5 * L
    assert plan.chains[0].warnings == ()


def test_fidelity_round_trips_through_the_plan_file_and_its_schema():
    # one chain with a region (every figure) and one given as an array (no region: null)
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -100]], float)
    region = box(-10, -100, 10, 0).union(box(10, -21, 60, -20))
    settings = DisplaySettings(chains=2, height=100.0, particles_per_chain=80)
    plan = plan_chains([ChainCurve(0, -10.0, curve, (), region), curve], settings)
    data = json.loads(dumps_plan(plan_to_dict(plan)))
    jsonschema.validate(data, read_plan_schema())
    assert data["planner"] == "strip"
    assert data["chains"][1]["fidelity"]["thick_miss_mm"] is None
    assert data["chains"][1]["fidelity"]["outside_mm"] is None
    again = plan_from_dict(data)
    for before, after in zip(plan.chains, again.chains, strict=True):
        assert after.fidelity.as_dict() == before.fidelity.as_dict()
        for key, value in after.fidelity.as_dict().items():
            measured = getattr(before.fidelity, key)
            assert value == (None if measured is None else pytest.approx(measured, abs=1e-6))


@settings(max_examples=60, deadline=None)
@given(
    steps=st.lists(st.tuples(st.floats(-15, 15), st.floats(-15, 0)), min_size=2, max_size=30),
    keep=st.floats(0, 1),
)
def test_curve_miss_is_the_largest_distance_of_any_sample(steps, keep):
    """Property: the branch and bound finds exactly the largest sample distance, for a
    random walk and any leading part of its planned cells."""
    curve = np.vstack([[10.0, 0.0], 10.0 + np.cumsum(np.array(steps), axis=0) * [1, 1]])
    curve[1:, 1] = np.minimum(curve[1:, 1], -0.5)
    try:
        plan = plan_curve(curve, L)
    except ValueError:
        return  # a curve the rule refuses (e.g. along the rung towards the wall)
    cells = plan.cells[: int(keep * len(plan.cells))]
    figures = chain_fidelity(curve, cells, plan.lattice)
    samples = sample_polyline(curve, 0.01 * L)
    expected = distances_to_cells(samples, cells, plan.lattice).max()
    assert figures.curve_miss_mm == pytest.approx(expected, abs=1e-9)


# -- the fast figures against the straightforward reference (fidelity_reference.py) ------


def assert_same_figures(curve, cells, lattice, region=None):
    """chain_fidelity's figures equal the reference's, exactly; of equal largest curve
    misses the planner may name another sample as the worst (the reference takes it)."""
    fast = chain_fidelity(curve, cells, lattice, region)
    samples = sample_polyline(curve, tol.ERROR_SAMPLE * lattice.edge_length)
    at = np.flatnonzero(np.all(samples == fast.worst_point, axis=1))
    assert len(at), "the worst point is not a curve sample"
    ref = reference_fidelity(curve, cells, lattice, region, worst=int(at[0]))
    assert fast == ref  # the four figures, exactly (the plan file rounds them)
    assert fast.worst_thick == ref.worst_thick
    np.testing.assert_array_equal(fast.worst_point, ref.worst_point)


@settings(max_examples=80, deadline=None)
@given(
    steps=st.lists(st.tuples(st.floats(-25, 25), st.floats(-25, 0)), min_size=1, max_size=25),
    keep=st.floats(0, 1),
    with_region=st.booleans(),
)
def test_the_fast_figures_equal_the_reference_on_random_chains(steps, keep, with_region):
    """Property: for a random curve from S0, any leading part of its planned cells and
    its region (the curve closed behind the wall) or none, every figure is the
    straightforward reference's."""
    curve = np.vstack([[10.0, 0.0], 10.0 + np.cumsum(np.array(steps), axis=0)])
    curve[1:, 1] = np.minimum(curve[1:, 1], -0.5)
    try:
        plan = plan_curve(curve, L)
    except ValueError:
        return  # a curve the rule refuses (e.g. along the rung towards the wall)
    cells = plan.cells[: int(keep * len(plan.cells))]
    region = None
    if with_region:
        settings_ = DisplaySettings(chains=1, height=float(-curve[:, 1].min()) + 1.0)
        try:
            region = curve_region(curve, settings_)
        except (ValueError, shapely.errors.GEOSException):
            return
    assert_same_figures(curve, cells, plan.lattice, region)


def _sliced_model_figures(meshes, settings_):
    """Every chain_fidelity call plan_chains makes for ``meshes`` (LoadedMesh), memo emptied."""
    from chainfold.planner.display import chain_plans
    from chainfold.planner.display.chain_memo import MEMO
    from chainfold.planner.display.placement import Placement
    from chainfold.planner.display.stages import chain_curves, place_model

    calls = []

    def recorded(*args):
        calls.append(args)
        return chain_fidelity(*args)

    original = chain_plans.chain_fidelity
    chain_plans.chain_fidelity = recorded
    try:
        for loaded in meshes:
            placed = place_model(loaded, Placement(fit="size"), settings_)
            MEMO.clear()
            plan_chains(chain_curves(placed.vertices, placed.faces, settings_), settings_)
    finally:
        chain_plans.chain_fidelity = original
    return calls


def test_the_fast_figures_equal_the_reference_on_sliced_models(tmp_path):
    """Every chain of the bundled models and of a built facade relief (a flat back,
    pilasters, recesses), as the planner measures it, against the reference."""
    from support import built_models

    from chainfold.planner.files import load_mesh
    from chainfold.planner.files.models import example_names, read_example

    meshes = [read_example(name).loaded for name in example_names()]
    meshes.append(load_mesh(str(built_models.relief_file(tmp_path / "relief.stl"))))
    settings_ = DisplaySettings(chains=12, pitch=20.0, particles_per_chain=160, height=300.0)
    calls = _sliced_model_figures(meshes, settings_)
    assert len(calls) > len(meshes) * 4
    for curve, cells, lattice, region, _ in calls:
        assert_same_figures(curve, cells, lattice, region)


@pytest.mark.slow
@pytest.mark.skipif(not REAL_MESHES, reason=ABSENT or "")
def test_the_fast_figures_equal_the_reference_on_the_real_models():
    from chainfold.planner.files import load_mesh

    settings_ = DisplaySettings(chains=8, pitch=30.0, particles_per_chain=160, height=300.0)
    for name in REAL_MESHES:
        calls = _sliced_model_figures([load_mesh(str(MESHES / name))], settings_)
        for curve, cells, lattice, region, _ in calls:
            assert_same_figures(curve, cells, lattice, region)
