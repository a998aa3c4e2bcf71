"""Scene geometry and the GLB writer, on plans made with plan_curve on synthetic curves."""

import io
import json
import struct

import numpy as np
import pytest
import trimesh

from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene.glb import srgb_to_linear, triangle_glb
from chainfold.planner.plan_model import DisplaySettings

from .synthetic import synthetic_plan


def test_particles_become_quads_with_repeated_corners():
    plan = synthetic_plan()
    chain = plan.chains[0]
    quads, keep = geo.chain_quads(chain)
    assert quads.shape == (len(chain.folds), 4, 2) and keep == list(range(len(chain.folds)))
    for fold, verts, quad in zip(chain.folds, chain.vertices, quads, strict=True):
        # 'L' (A, B, B') -> [A, B, B', A]; 'R' (A, B, A') -> [A, B, B, A'].
        expected = verts[[0, 1, 2, 0]] if fold == "L" else verts[[0, 1, 1, 2]]
        assert np.allclose(quad, expected)


def test_chain_points_go_to_its_plane():
    # (u, v) of the chain at X = x is (x, u, v): u = Y out of the wall, v = Z up.
    assert geo.to_display(-7.0, np.array([[3.0, -4.0]])).tolist() == [[-7.0, 3.0, -4.0]]


def test_quad_mesh_and_rungs():
    plan = synthetic_plan()
    chain = plan.chains[2]
    quads, _ = geo.chain_quads(chain)
    colors = geo.particle_colors(chain.roles, chain.folds)
    vertices, faces, vcolors, normals = geo.quad_mesh(chain.x, quads, colors)
    k = len(quads)
    assert (
        vertices.shape == (4 * k, 3) and faces.shape == (2 * k, 3) and vcolors.shape == (4 * k, 3)
    )
    assert np.all(vertices[:, 0] == chain.x) and np.all(normals[:, 0] == 1.0)
    rungs = geo.rung_segments(chain.x, quads)
    assert rungs.shape == (k + 1, 2, 3)
    # Every rung is one edge length long (rigid rungs).
    assert np.allclose(np.linalg.norm(rungs[:, 0] - rungs[:, 1], axis=1), plan.edge_length)
    # The first rung is the bracket rung: from S0 + (l/2, 0) to S0 - (l/2, 0).
    s0 = plan.display.start_point
    assert np.allclose(rungs[0, :, 1:], [s0 + (5.0, 0.0), s0 - (5.0, 0.0)])


def test_colours_follow_side_and_role():
    c = geo.particle_colors(["curve", "curve", "tail", "spare"], ["L", "R", "L", "S"])
    assert c.tolist() == [
        list(geo.PARTICLE_COLORS[k])
        for k in [("curve", "L"), ("curve", "R"), ("tail", "L"), ("spare", "S")]
    ]


def test_lattice_edges_have_length_l_and_stay_below_the_rail():
    settings = DisplaySettings(chains=2, edge_length=10.0, height=50.0)
    seg = geo.lattice_segments(settings, 3.0, u_max=60.0, v_min=-50.0)
    assert len(seg) > 20
    assert np.allclose(np.linalg.norm(seg[:, 0] - seg[:, 1], axis=1), 10.0)
    assert seg[..., 2].max() <= 1e-9 and np.all(seg[..., 0] == 3.0)


def test_wall_is_behind_y_zero_and_rail_at_z_zero():
    wall, rail = geo.wall_and_rail(DisplaySettings(chains=4, pitch=20.0, height=100.0))
    assert wall.center[1] + wall.size[1] / 2 == pytest.approx(0.0)
    assert rail.center[2] - rail.size[2] / 2 == pytest.approx(0.0)


def test_glb_is_valid_and_loads_in_trimesh():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    colors = np.array([[255, 0, 0]] * 4, dtype=np.uint8)
    data = triangle_glb(vertices, faces, colors, normals=np.tile([1.0, 0, 0], (4, 1)))
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert (magic, version, length) == (b"glTF", 2, len(data)) and length % 4 == 0
    json_len, kind = struct.unpack("<I4s", data[12:20])
    gltf = json.loads(data[20 : 20 + json_len])
    assert kind == b"JSON" and gltf["accessors"][0]["count"] == 4
    mesh = trimesh.load(io.BytesIO(data), file_type="glb", force="mesh")
    assert len(mesh.vertices) == 4 and len(mesh.faces) == 2


def test_srgb_to_linear_end_points():
    assert srgb_to_linear(np.array([[0, 255, 128]])).tolist() == [[0, 255, 55]]


def test_glb_refuses_bad_shapes():
    with pytest.raises(ValueError, match=r"colors must be \(3, 3\)"):
        triangle_glb(np.zeros((3, 3)), [[0, 1, 2]], np.zeros((2, 3), np.uint8))
