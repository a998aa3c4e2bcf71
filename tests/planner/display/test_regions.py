"""Chain curves of primitives whose slices are known in closed form, to 0.01 * l.

Display of the ``settings`` fixture: l = 10, s = 5, so S0 = (10, 0) and the wall
band is u <= 10; H = 100. Every expected curve is derived in the test's comment.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import LineString
from support.meshes import box

from chainfold.planner.display.regions import FillMode, assemble_section, chain_curve
from chainfold.planner.display.slicing import section_segments
from chainfold.planner.errors import InputError

L = 10.0
TOLERANCE = 0.01 * L


def _curve(mesh, settings, x=0.0, fill="bridge"):
    (segments,) = section_segments(mesh.vertices, mesh.faces, [x])
    gap = 1e-6 * float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    curve, warnings, _region = chain_curve(segments, settings, gap=gap, fill=fill, chain_index=7)
    return curve, warnings


def _close(curve, expected) -> float:
    return shapely.hausdorff_distance(LineString(curve), LineString(expected))


def test_plane_missing_the_model_gives_the_straight_wall_curve(settings):
    curve, warnings = _curve(box([50, 0, -50], [60, 10, -40]), settings, x=0.0)
    np.testing.assert_allclose(curve, [[10, 0], [10, -100]])
    assert warnings == ()


def test_box_flush_with_the_wall(settings):
    # box u 0..30, v -60..-20: down the band edge to its top, out along the top,
    # down its front, back along its bottom to the band, down to v = -H
    curve, warnings = _curve(box([-40, 0, -60], [40, 30, -20]), settings)
    expected = [[10, 0], [10, -20], [30, -20], [30, -60], [10, -60], [10, -100]]
    assert _close(curve, expected) < TOLERANCE
    np.testing.assert_allclose(curve[0], [10, 0])
    assert warnings == ()


def test_sphere_touching_the_wall(settings):
    # sphere centre (0, 30, -50), radius 30: the section at x = 0 is the circle of
    # radius 30 about (30, -50); the curve leaves the band edge u = 10 where the circle
    # crosses it (v = -50 +- sqrt(30^2 - 20^2)), runs round the circle's front and back.
    sphere = trimesh.creation.icosphere(subdivisions=6, radius=30.0)
    sphere.apply_translation([0, 30, -50])
    curve, _ = _curve(sphere, settings)
    dv = np.sqrt(30**2 - 20**2)
    t = np.linspace(np.pi - np.arccos(20 / 30), -(np.pi - np.arccos(20 / 30)), 400)
    arc = np.column_stack([30 + 30 * np.cos(t), -50 + 30 * np.sin(t)])
    expected = np.vstack([[10, 0], [10, -50 + dv], arc, [10, -50 - dv], [10, -100]])
    # the icosphere's facets lie inside the true circle by at most r(1 - cos) ~ 0.01 mm
    assert _close(curve, expected) < TOLERANCE


def test_cylinder_lying_along_x(settings):
    # axis along X at (u, v) = (25, -40), radius 15: the section is that circle, which
    # does not reach the band (25 - 15 = 10 = the band edge: it touches at one point)
    cylinder = trimesh.creation.cylinder(radius=15.0, height=80.0, sections=512)
    cylinder.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    cylinder.apply_translation([0, 26, -40])  # 1 mm off the band edge
    curve, warnings = _curve(cylinder, settings)
    # bridged: the shadow of the circle is its right half plus the rectangle u <= 26,
    # -55 <= v <= -25; the curve runs down to -25, out to the top of the circle, round
    # its front, back at -55 and down
    t = np.linspace(np.pi / 2, -np.pi / 2, 400)
    arc = np.column_stack([26 + 15 * np.cos(t), -40 + 15 * np.sin(t)])
    expected = np.vstack([[10, 0], [10, -25], arc, [10, -55], [10, -100]])
    assert _close(curve, expected) < TOLERANCE
    assert warnings == ("chain 7: bridged 1 piece(s) not connected to the wall",)
    assert [(w.code, dict(w.fields)) for w in warnings] == [("bridged", {"chain": 7, "pieces": 1})]


@pytest.mark.parametrize("fill", list(FillMode))
def test_box_floating_off_the_wall(settings, fill):
    # box u 20..40, v -60..-20, not touching the band (u <= 10)
    curve, warnings = _curve(box([-40, 20, -60], [40, 40, -20]), settings, fill=fill)
    if fill is FillMode.SOLID:
        np.testing.assert_allclose(curve, [[10, 0], [10, -100]])
        assert warnings == ("chain 7: dropped 1 piece(s) not connected to the wall (fill solid)",)
        assert warnings[0].code == "dropped" and dict(warnings[0].fields) == {
            "chain": 7,
            "pieces": 1,
        }
        return
    expected = [[10, 0], [10, -20], [40, -20], [40, -60], [10, -60], [10, -100]]
    assert _close(curve, expected) < TOLERANCE
    assert warnings == (
        ("chain 7: bridged 1 piece(s) not connected to the wall",)
        if fill is FillMode.BRIDGE
        else ()
    )


def test_overhang_upside_down_l(settings):
    # a slab u 0..50, v -30..-20 on the wall, with a leg u 40..50 hanging to v = -70:
    # down to the slab, out along its top, down the leg's front, back along the leg's
    # bottom, up its wall side, back under the slab, down the band
    slab = box([-40, 0, -30], [40, 50, -20])
    leg = box([-40, 40, -70], [40, 50, -29])
    curve, _ = _curve(trimesh.util.concatenate([slab, leg]), settings)
    expected = [
        [10, 0],
        [10, -20],
        [50, -20],
        [50, -70],
        [40, -70],
        [40, -30],
        [10, -30],
        [10, -100],
    ]
    assert _close(curve, expected) < TOLERANCE


def test_relief_turns_the_overhang_into_a_height_field(settings):
    # relief sweeps everything towards the wall: the space under the slab fills up
    slab = box([-40, 0, -30], [40, 50, -20])
    leg = box([-40, 40, -70], [40, 50, -29])
    curve, _ = _curve(trimesh.util.concatenate([slab, leg]), settings, fill="relief")
    expected = [[10, 0], [10, -20], [50, -20], [50, -70], [10, -70], [10, -100]]
    assert _close(curve, expected) < TOLERANCE


def test_open_sheet_casts_its_shadow_towards_the_wall(settings):
    # a single-sided vertical sheet at u = 25, v -50..-10: its shadow fills u <= 25
    # (plus the buffer of at most 0.01 l)
    v = np.array([[-50, 25, -10], [50, 25, -10], [50, 25, -50], [-50, 25, -50]], float)
    sheet = trimesh.Trimesh(v, [[0, 1, 2], [0, 2, 3]], process=False)
    curve, warnings = _curve(sheet, settings)
    expected = [[10, 0], [10, -10], [25, -10], [25, -50], [10, -50], [10, -100]]
    assert _close(curve, expected) <= TOLERANCE
    assert warnings == ()


def test_box_with_a_hole_in_its_mesh_still_gives_its_outline(settings):
    # remove the box's front faces (u = 30): the section is an open U, its shadow the box
    mesh = box([-40, 0, -60], [40, 30, -20])
    keep = ~np.isclose(mesh.triangles_center[:, 1], 30.0)
    open_box = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    curve, _ = _curve(open_box, settings)
    expected = [[10, 0], [10, -20], [30, -20], [30, -60], [10, -60], [10, -100]]
    assert _close(curve, expected) <= TOLERANCE


def test_model_above_the_rail_and_below_the_display_is_clipped(settings):
    # box u 0..30 from v = +50 to -150: clipped to -100..0, the curve runs along the
    # top edge from S0 to u = 30, then down to v = -H
    curve, _ = _curve(box([-40, 0, -150], [40, 30, 50]), settings)
    assert _close(curve, [[10, 0], [30, 0], [30, -100]]) < TOLERANCE
    assert curve[:, 1].max() <= 0.0 and curve[-1, 1] == -100.0


def test_every_curve_point_is_in_front_of_the_band(settings):
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=30.0)
    sphere.apply_translation([0, 20, -50])
    curve, _ = _curve(sphere, settings)
    assert curve[:, 0].min() >= 10.0 - 1e-9


def test_nested_loops_become_one_filled_region():
    outer = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    inner = np.array([[2, 2], [8, 2], [8, 8], [2, 8]], float)
    segments = np.concatenate(
        [np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in (outer, inner)]
    )
    shapes = assemble_section(segments, 1e-9)
    assert shapes.polygons.area == pytest.approx(100.0)
    assert shapes.open_pieces == ()


def test_gaps_below_the_tolerance_are_closed():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    segments = np.stack([square, np.roll(square, -1, axis=0)], axis=1)
    segments[3, 1] += 1e-7  # the last segment stops 1e-7 short of the first point
    closed = assemble_section(segments, 1e-6)
    assert closed.polygons.area == pytest.approx(100.0) and closed.open_pieces == ()
    opened = assemble_section(segments, 1e-9)
    assert opened.polygons.is_empty and len(opened.open_pieces) == 1


def test_unknown_fill_mode():
    with pytest.raises(
        InputError, match="unknown fill mode 'wet'; choose one of bridge, relief, solid"
    ):
        FillMode.parse("wet")
