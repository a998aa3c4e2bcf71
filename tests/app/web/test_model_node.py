"""SceneView: a placement change moves the model's node instead of re-sending the mesh, and a
new plan updates the chains' nodes in place.

Ground truth: the planner's transform_vertices of the file's vertices, against the vertices
the browser would draw (the sent mesh moved by its node pose, as three.js does: T R S).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from viser import transforms as tf

from chainfold.app.web.scene.view import SceneView
from chainfold.planner.display.adjust import rotation_from_euler_deg
from chainfold.planner.display.placement import transform_vertices


@pytest.fixture
def view(server, monkeypatch):
    view = SceneView(server)
    view.sent = 0
    original = server.scene.add_mesh_simple

    def counting(*args, **kwargs):
        view.sent += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(server.scene, "add_mesh_simple", counting)
    return view


def _drawn(server) -> np.ndarray:
    """The model's vertices where the browser draws them: position + R (scale * v)."""
    node = server.scene.get_handle_by_name("/model")
    rotation = tf.SO3(np.asarray(node.wxyz, dtype=np.float64)).as_matrix()
    local = np.asarray(node.vertices, dtype=np.float64) * node.scale
    return local @ rotation.T + np.asarray(node.position)


def _placement(scale, euler, shift, depth=1.0) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = scale * np.diag([1.0, depth, 1.0]) @ rotation_from_euler_deg(euler)
    matrix[:3, 3] = shift
    return matrix


@pytest.fixture(scope="module")
def model():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.04)  # a file in metres, far off
    mesh.apply_translation([120.0, -35.0, 7.5])
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def test_a_new_placement_moves_the_node_and_sends_no_mesh(server, view, model):
    vertices, faces = model
    first = _placement(1000.0, (0, 0, 90), (5.0, -120e3, 3.0e4))
    view.show_model(vertices, faces, first)
    assert view.sent == 1
    np.testing.assert_allclose(_drawn(server), transform_vertices(vertices, first), atol=1e-3)
    for k, euler in enumerate([(0, 0, 90), (10, -20, 30), (0, 45, 0)]):
        placement = _placement(800.0 + 50 * k, euler, (k, 40.0 - 120e3, 3.0e4 - 70))
        view.show_model(vertices, faces, placement)
        np.testing.assert_allclose(
            _drawn(server), transform_vertices(vertices, placement), atol=1e-3
        )
    assert view.sent == 1


def test_other_arrays_or_a_depth_scale_send_the_mesh(server, view, model):
    vertices, faces = model
    view.show_model(vertices, faces, _placement(1000.0, (0, 0, 0), (0, 0, 0)))
    view.show_model(vertices.copy(), faces, _placement(1000.0, (0, 0, 0), (0, 0, 0)))
    assert view.sent == 2
    squashed = _placement(1000.0, (0, 0, 30), (1.0, 2.0, 3.0), depth=0.4)  # not a similarity
    view.show_model(vertices, faces, squashed)
    assert view.sent == 3
    np.testing.assert_allclose(_drawn(server), transform_vertices(vertices, squashed), atol=1e-3)
    placed = transform_vertices(vertices, squashed)
    view.show_model(placed, faces)  # display-frame vertices, as before
    np.testing.assert_allclose(_drawn(server), placed, atol=1e-3)


def test_the_live_gizmo_pose_comes_after_the_placement(server, view, model):
    vertices, faces = model
    placement = _placement(900.0, (5, 10, 15), (3.0, -110e3, 2.5e4))
    view.show_model(vertices, faces, placement)
    turn = rotation_from_euler_deg((0, 0, 20))
    position, k = np.array([4.0, -6.0, 8.0]), 1.5
    view.set_model_pose(position, tf.SO3.from_matrix(turn).wxyz, k)
    expected = k * transform_vertices(vertices, placement) @ turn.T + position
    np.testing.assert_allclose(_drawn(server), expected, atol=1e-3)
    view.show_model(vertices, faces, placement)  # the next plan resets the live pose
    np.testing.assert_allclose(_drawn(server), transform_vertices(vertices, placement), atol=1e-3)
    view.show_model(None, None)
    assert server.scene.get_handle_by_name("/model") is None
    view.set_model_pose(position, (1.0, 0, 0, 0), 1.0)  # nothing drawn: nothing to move


def test_a_new_plan_updates_the_chain_nodes_in_place(server, view):
    from chainfold.app.web.scene import geometry as geo
    from chainfold.app.web.scene.glb import triangle_glb

    from .synthetic import synthetic_plan

    first, second = synthetic_plan(depth=30.0), synthetic_plan(depth=70.0)
    view.show_plan(first)
    nodes = {name: server.scene.get_handle_by_name(name) for name in view.chain_nodes}
    view.show_plan(second)
    for chain in second.chains:
        name = f"/chains/{chain.index:02d}"
        node = server.scene.get_handle_by_name(name)
        assert node is nodes[name]  # the same node, new data
        quads, keep = geo.chain_quads(chain, include_spare=view.options.spare)
        colors = geo.particle_colors([chain.roles[k] for k in keep], [chain.folds[k] for k in keep])
        # built in the plane X = 0 and drawn at X = x: where the plane's mesh would be
        assert node.glb_data == triangle_glb(*geo.quad_mesh(0.0, quads, colors))
        assert tuple(node.position) == (chain.x, 0.0, 0.0)
        drawn = geo.quad_mesh(0.0, quads, colors)[0] + np.asarray(node.position)
        np.testing.assert_array_equal(drawn, geo.quad_mesh(chain.x, quads, colors)[0])
    server.scene.remove_by_name("/chains/00")  # a removed node is created again
    view.show_plan(first)
    assert server.scene.get_handle_by_name("/chains/00") is not nodes["/chains/00"]


def test_a_chain_a_change_left_as_it_was_is_not_sent_again(server, view):
    """Chains moved along X (a change of pitch) keep their meshes and only move; a change
    of one chain's particles sends that chain's mesh alone."""
    from dataclasses import replace

    from .synthetic import synthetic_plan

    plan = synthetic_plan(depth=40.0)
    view.show_plan(plan)
    names = [f"/chains/{chain.index:02d}" for chain in plan.chains]
    sent = {name: server.scene.get_handle_by_name(name).glb_data for name in names}
    moved = replace(plan, chains=tuple(replace(c, x=c.x + 7.5) for c in plan.chains))
    view.show_plan(moved)
    for name, chain in zip(names, moved.chains, strict=True):
        node = server.scene.get_handle_by_name(name)
        assert node.glb_data is sent[name]  # not built, not sent again
        assert tuple(node.position) == (chain.x, 0.0, 0.0)
    other = synthetic_plan(depth=70.0).chains[2]
    changed = replace(
        moved, chains=(*moved.chains[:2], replace(other, x=moved.chains[2].x), *moved.chains[3:])
    )
    view.show_plan(changed)
    for name in names:
        glb = server.scene.get_handle_by_name(name).glb_data
        assert (glb is sent[name]) == (name != "/chains/02")


def test_a_chain_s_kept_particles_are_drawn_again_when_its_colouring_changes(server, view):
    """The drawn particles are kept for a chain of the same pose (its vertices), roles and
    colouring: a chain that now overflows (coloured by miss), or the other colouring, is
    drawn in its new colours, though its vertices are the same object."""
    from dataclasses import replace

    from chainfold.app.web.scene import geometry as geo

    from .synthetic import synthetic_plan

    plan = synthetic_plan(depth=40.0)
    view.options.color_by = "miss"
    view.show_plan(plan)
    name = "/chains/01"
    sent = server.scene.get_handle_by_name(name).glb_data
    overflowing = replace(plan.chains[1], status="overflow")
    assert overflowing.vertices is plan.chains[1].vertices
    again = replace(plan, chains=(plan.chains[0], overflowing, *plan.chains[2:]))
    view.show_plan(again)
    glb = server.scene.get_handle_by_name(name).glb_data
    assert glb != sent
    quads, keep = geo.chain_quads(overflowing, include_spare=view.options.spare)
    colors = geo.chain_colors(overflowing, keep, "miss", plan.edge_length)
    assert np.array_equal(view._chain_drawn[name][1], colors)
    view.options.color_by = "fold"
    view.show_plan(again)  # the same chains, the other colouring
    colors = geo.chain_colors(overflowing, keep, "fold", plan.edge_length)
    assert np.array_equal(view._chain_drawn[name][1], colors)
    assert server.scene.get_handle_by_name(name).glb_data != glb
