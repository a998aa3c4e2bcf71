"""The silhouette relief (planner.display.silhouette) and where the pipeline applies it
(docs/planning.md "Silhouette relief"): the outline as the viewer sees it, a closed solid
raised off the wall, placed where the model is, its depth kept through every fit."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh
from hypothesis import example, given, settings
from hypothesis import strategies as st

from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.placement import Placement, transform_vertices
from chainfold.planner.display.silhouette import outline, raised
from chainfold.planner.display.stages import place_model, plan_display
from chainfold.planner.display.summary import summarize, summary_table
from chainfold.planner.errors import InputError
from chainfold.planner.files.models import read_model
from chainfold.planner.plan_model import DisplaySettings

SETTINGS = DisplaySettings(chains=12, pitch=20.0, edge_length=10.0, particles_per_chain=120)


def _loaded(mesh: trimesh.Trimesh, name: str = "model.stl"):
    return read_model(mesh.export(file_type="stl"), name).loaded


def test_a_plate_face_on_is_its_rectangle():
    plate = trimesh.creation.box(extents=(200.0, 2.0, 260.0))
    shape = outline(plate.vertices, plate.faces)
    assert shape.geom_type == "Polygon" and shape.area == pytest.approx(200 * 260)
    assert shape.bounds == pytest.approx((-100, -130, 100, 130))


def test_a_ring_seen_through_keeps_its_hole_and_raises_to_a_watertight_solid():
    ring = trimesh.creation.annulus(r_min=30.0, r_max=50.0, height=4.0)  # axis along z
    ring.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    shape = outline(ring.vertices, ring.faces)
    assert len(shape.interiors) == 1
    true_area = np.pi * (50**2 - 30**2)
    assert shape.area == pytest.approx(true_area, rel=0.01)  # a polygon of 64 sides
    vertices, faces = raised(shape, 40.0)
    solid = trimesh.Trimesh(vertices, faces, process=False)
    assert solid.is_watertight and solid.is_winding_consistent and solid.volume > 0
    assert solid.volume == pytest.approx(shape.area * 40.0)  # trimesh's own volume
    assert vertices[:, 1].min() == 0.0 and vertices[:, 1].max() == 40.0


def test_two_pieces_and_a_model_edge_on():
    a = trimesh.creation.box(extents=(10.0, 1.0, 10.0))
    b = a.copy()
    b.apply_translation((30.0, 0.0, 0.0))
    both = trimesh.util.concatenate([a, b])
    shape = outline(both.vertices, both.faces)
    assert shape.geom_type == "MultiPolygon" and shape.area == pytest.approx(200.0)
    vertices, faces = raised(shape, 5.0)
    assert trimesh.Trimesh(vertices, faces, process=False).volume == pytest.approx(1000.0)
    sheet = np.array([[0.0, 0, 0], [10, 5, 0], [0, 5, 0]])  # a sheet in the plane z = 0
    with pytest.raises(InputError, match="edge-on"):
        outline(sheet, np.array([[0, 1, 2]]))
    with pytest.raises(InputError, match="depth above 0"):
        raised(shape, 0.0)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=3, max_size=12),
    st.floats(0.5, 300.0),
)
# a corner 6e-5 mm off its neighbours' line on a 62 mm outline: simplified away
@example([(0.0, 0.0), (0.0, -62.0), (1.0, 0.0), (-6.103515625e-05, -1.0)], 1.0)
def test_any_convex_outline_raises_to_its_area_times_the_depth(points, depth):
    hull = shapely.MultiPoint(points).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 1.0:
        return
    corners = np.asarray(hull.exterior.coords)[:-1]
    flat = np.column_stack([corners[:, 0], np.zeros(len(corners)), corners[:, 1]])
    fan = np.array([[0, k, k + 1] for k in range(1, len(corners) - 1)])
    shape = outline(flat, fan)
    # the outline is simplified by a millionth of the model's diagonal: a corner that
    # close to its neighbours' line may go, which moves the area by at most that
    # distance times the perimeter
    diagonal = float(np.hypot(*np.ptp(corners, axis=0)))
    assert abs(shape.area - hull.area) <= 1e-6 * diagonal * hull.length + 1e-9 * hull.area
    vertices, faces = raised(shape, depth)
    solid = trimesh.Trimesh(vertices, faces, process=False)
    assert solid.is_watertight and solid.is_winding_consistent
    assert solid.volume == pytest.approx(shape.area * depth, rel=1e-6)


# -- in the pipeline ---------------------------------------------------------------------


@pytest.mark.parametrize("fit", ["none", "size", "budget"])
def test_the_relief_lies_where_the_model_is_with_the_depth_given(fit):
    plate = _loaded(trimesh.creation.box(extents=(200.0, 2.0, 260.0)))
    placement = Placement(fit=fit)
    model = place_model(plate, placement, SETTINGS)
    relief = place_model(plate, placement, SETTINGS, silhouette=40.0)
    np.testing.assert_allclose(relief.transform, model.transform)
    seen = transform_vertices(plate.mesh.vertices, relief.transform)
    for axis in (0, 2):  # across the display and up: the model's own extent
        assert relief.vertices[:, axis].min() == pytest.approx(seen[:, axis].min())
        assert relief.vertices[:, axis].max() == pytest.approx(seen[:, axis].max())
    assert relief.vertices[:, 1].min() == 0.0 and relief.vertices[:, 1].max() == 40.0
    assert relief.silhouette == 40.0
    np.testing.assert_allclose(relief.model_mm, np.ptp(seen, axis=0))


def test_the_budget_fit_scales_a_relief_too_deep_for_the_particles_as_it_would_a_model():
    """Its depth is given at the fit to size; the budget fit scales the relief uniformly,
    so a chain's K_j grows with the scale (the search's rule) and a smaller relief fits."""
    plate = _loaded(trimesh.creation.box(extents=(200.0, 2.0, 260.0)))
    few = SETTINGS.with_(particles_per_chain=100)  # 200 mm out needs 105 at the size fit
    placed = place_model(plate, Placement(), few, silhouette=200.0)
    assert placed.fit.scale < 1.0 and placed.fit.fits
    scale = placed.fit.scale
    assert placed.vertices[:, 1].max() == pytest.approx(200.0 * scale)
    assert np.ptp(placed.vertices[:, 2]) == pytest.approx(few.height * scale, rel=1e-6)
    plan = plan_display(plate, few, silhouette=200.0)
    assert all(c.fits for c in plan.chains)
    relief = summarize(plan).relief
    assert relief.silhouette_mm == 200.0
    assert relief.silhouette_placed_mm == pytest.approx(200.0 * plan.fit.scale)
    assert f"200 mm at the fit to size, {relief.silhouette_placed_mm:.1f} mm as placed" in (
        summary_table(plan)
    )


def test_the_users_adjustment_moves_the_relief_and_the_model_together():
    plate = _loaded(trimesh.creation.box(extents=(200.0, 2.0, 260.0)))
    adjust = Adjust(offset=(20.0, 5.0, -10.0), rotation_deg=(0.0, 0.0, 0.0), scale=1.0)
    still = place_model(plate, Placement(fit="size"), SETTINGS, silhouette=40.0)
    moved = place_model(plate, Placement(fit="size"), SETTINGS, adjust, silhouette=40.0)
    np.testing.assert_allclose(moved.vertices - still.vertices, np.tile((20, 5, -10), (8, 1)))
    np.testing.assert_allclose(moved.transform[:3, 3] - still.transform[:3, 3], (20, 5, -10))


def test_a_given_transform_raises_the_outline_where_it_lies():
    box = trimesh.creation.box(extents=(100.0, 1.0, 100.0))
    box.apply_translation((0.0, 0.5, -150.0))
    plan = plan_display(box, SETTINGS.with_(height=300.0), silhouette=30.0)
    assert plan.source.extra["silhouette_mm"] == 30.0
    assert abs(plan.relief.front_mm - 30.0) <= 10.0
    with pytest.raises(InputError, match="silhouette depth"):
        plan_display(box, SETTINGS, silhouette=1e6)
