"""The Viewer camera's scene on a real viser server (no browser): the display's surface
shaded, the planning aids and the model hidden and back, the model beside the display at
the same scale; and the Forces outline around what is drawn.

Ground truth: the plan's particle vertices, the model's placed vertices
(planner.display.placement.transform_vertices) and the nodes viser would send.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from viser import transforms as tf

from chainfold.app.web.panels.forces_chart import blocked_chain_boxes
from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene.view import VIEWER_HIDES, SceneView, beside_shift
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.display.placement import transform_vertices
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplaySettings

from .synthetic import synthetic_plan


@pytest.fixture
def view(server):
    view = SceneView(server)
    yield view
    view.set_viewer(False)
    view.show_model(None, None)
    view.clear_plan()


@pytest.fixture(scope="module")
def model():
    box = trimesh.creation.box(extents=(0.12, 0.04, 0.2))  # metres, placed to mm below
    return np.asarray(box.vertices), np.asarray(box.faces)


def _placement() -> np.ndarray:
    matrix = np.diag([1000.0, 1000.0, 1000.0, 1.0])
    matrix[:3, 3] = (0.0, 20.0, -100.0)
    return matrix


def _node_vertices(server, name: str) -> np.ndarray:
    node = server.scene.get_handle_by_name(name)
    rotation = tf.SO3(np.asarray(node.wxyz, dtype=np.float64)).as_matrix()
    local = np.asarray(node.vertices, dtype=np.float64) * node.scale
    return local @ rotation.T + np.asarray(node.position)


def _visible(server, name: str) -> bool | None:
    node = server.scene.get_handle_by_name(name)
    return None if node is None else bool(node.visible)


def test_the_viewer_scene_draws_the_surface_and_hides_the_aids(server, view, model):
    plan = synthetic_plan(depth=60.0)
    view.setup(plan.display)  # the planning lights, wall and rail
    view.show_model(*model, _placement())
    view.show_plan(plan)
    assert _visible(server, "/chains") and _visible(server, "/model")
    view.set_viewer(True)
    for name in ("/model", "/chains", "/rungs", "/curves"):
        assert _visible(server, name) is False, name
    # the room's light replaces the planning lights (hidden with their group)
    assert _visible(server, "/lights") is False
    assert server.scene.get_handle_by_name("/viewer/lights/rake") is not None
    surface = server.scene.get_handle_by_name("/viewer/surface")
    vertices = np.asarray(surface.vertices, dtype=np.float64)
    # the surface's front in each chain's plane is the chain's front-most particle edge
    # (sampled every half particle edge of height, so within that of its corner)
    for chain in plan.chains:
        front = np.concatenate(chain.vertices)[:, 0].max()
        mine = vertices[np.isclose(vertices[:, 0], chain.x), 1]
        assert front - plan.edge_length / 2 <= mine.max() <= front + 1e-4
    # a new plan in the Viewer scene keeps it: surface redrawn, aids still hidden
    view.show_plan(synthetic_plan(depth=20.0))
    assert _visible(server, "/chains") is False and _visible(server, "/rungs") is False
    again = np.asarray(server.scene.get_handle_by_name("/viewer/surface").vertices)
    assert again[:, 1].max() < vertices[:, 1].max()
    view.set_viewer(False)
    assert server.scene.get_handle_by_name("/viewer/surface") is None
    assert _visible(server, "/chains") and _visible(server, "/model") and _visible(server, "/rungs")
    assert _visible(server, "/lights")
    assert "/model" in VIEWER_HIDES and "/device" in VIEWER_HIDES


def test_the_model_beside_the_display_is_the_placed_model_moved_along_the_rail(server, view, model):
    plan = synthetic_plan()
    vertices, faces = model
    view.show_model(vertices, faces, _placement())
    view.show_plan(plan)
    view.set_beside(True)
    assert server.scene.get_handle_by_name("/viewer/model") is None  # only in the Viewer
    assert view.viewer_points() is None
    view.set_viewer(True)
    placed = transform_vertices(vertices, _placement())
    drawn = _node_vertices(server, "/viewer/model")
    shift = drawn - placed
    # the same mm: only moved along X (to the viewer's left), clear of the display
    assert np.allclose(shift[:, 1:], 0.0, atol=1e-3) and np.ptp(shift[:, 0]) < 1e-3
    gap = drawn[:, 0].min() - plan.display.width / 2
    assert gap >= 2 * plan.display.pitch - 1e-6
    assert shift[0, 0] == pytest.approx(beside_shift(plan, placed.min(0), placed.max(0)))
    corners = view.viewer_points()
    assert np.allclose(corners.min(0), drawn.min(0), atol=1e-3)
    assert np.allclose(corners.max(0), drawn.max(0), atol=1e-3)
    view.set_beside(False)
    assert server.scene.get_handle_by_name("/viewer/model") is None


def test_the_forces_outline_holds_the_folded_particles_not_the_straight_ones():
    settings = DisplaySettings(chains=2, pitch=25.0, height=150.0, particles_per_chain=40)
    s0 = settings.start_point
    curves = [np.array([s0, [60.0, -40.0], [60.0, -60.0]]), np.array([s0, [s0[0], -60.0]])]
    plan = plan_chains(curves, settings)
    weak = HardwareProfile().with_(
        sma_force_n=0.001, spool_max_torque_nmm=None
    )  # every folding chain is blocked
    boxes = blocked_chain_boxes(plan, analyze_plan(plan, weak, "bottom-to-top"))
    assert boxes
    for index, centre, size in boxes:
        chain = plan.chains[index]
        assert "S" in chain.folds  # straight particles hang below the folded ones
        quads, _ = geo.chain_quads(chain, include_spare=False)
        lowest = quads[..., 1].min()
        assert centre[2] - size[2] / 2 == pytest.approx(lowest)


def _front_reference(polygons, heights):
    """The largest u of each polygon's edges on each height line, one polygon at a time."""
    best = np.zeros(len(heights))
    for polygon in polygons:
        p = np.asarray(polygon, float)
        for a, b in zip(p, np.roll(p, -1, axis=0), strict=True):
            for i, h in enumerate(heights):
                if min(a[1], b[1]) <= h <= max(a[1], b[1]):
                    if a[1] == b[1]:
                        u = max(a[0], b[0])
                    else:
                        u = a[0] + (h - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
                    best[i] = max(best[i], u)
    return best


def test_the_viewer_surface_front_profile_matches_a_polygon_by_polygon_reference():
    # the Viewer draws display_surface on every re-plan, so its front profile is computed in
    # one numpy step; the same numbers as walking the polygons one by one
    from chainfold.planner.display.display_mesh import front_profile

    rng = np.random.default_rng(7)
    polygons = [rng.uniform([0, -50], [40, 0], size=(n, 2)) for n in (3, 4, 3, 3, 4)]
    polygons.append(np.array([[5.0, -10.0], [25.0, -10.0], [25.0, -20.0]]))  # a flat edge
    heights = np.concatenate([rng.uniform(-60, 5, 40), [-10.0, -20.0, 0.0]])  # unsorted
    np.testing.assert_allclose(
        front_profile(polygons, heights), _front_reference(polygons, heights), atol=1e-9
    )
    assert front_profile([], heights).tolist() == [0.0] * len(heights)
