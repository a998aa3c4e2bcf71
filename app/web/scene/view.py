"""Sends the display, the model and the plan to the viser scene (the only scene writer).

Node names are stable and path-like, so re-adding one replaces it: ``/wall``,
``/rail``, ``/model``, ``/chains/07`` (one merged mesh per chain, coloured per
particle), ``/rungs``, ``/curves``, ``/selection/...``, ``/device/07`` (the chain
as the device knows it), and in the Viewer camera's scene ``/viewer/surface`` (the
display's surface, shaded) and ``/viewer/model`` (the model beside it). Units are mm.
"""

from __future__ import annotations

import threading

import numpy as np
import viser
from viser import transforms as tf

from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene import palette
from chainfold.app.web.scene.glb import triangle_glb
from chainfold.planner.display.display_mesh import display_surface
from chainfold.planner.display.placement import transform_vertices as _apply
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = ["SceneView", "ViewOptions", "VIEWER_HIDES", "beside_shift"]

RUNG_COLOR = palette.color("rung")
CURVE_COLOR = palette.color("curve")
SELECT_COLOR = palette.color("select")
LATTICE_COLOR = palette.color("lattice")
MODEL_COLOR = palette.color("model")
SURFACE_COLOR = palette.color("surface")
WALL_COLOR = palette.color("wall")
RAIL_COLOR = palette.color("rail")


class ViewOptions:
    """What the scene shows (toggles in the GUI); plain attributes read on every redraw."""

    def __init__(self) -> None:
        self.model = True
        self.model_opacity = 0.35
        self.curves = True
        self.rungs = True
        self.spare = False
        self.color_by = "miss"  # or "fold" (geometry.chain_colors)
        self.viewer = False  # the Viewer camera's scene: the display's surface, shaded
        self.beside = False  # and, in it, the model beside the display at the same scale


#: What the Viewer scene hides: the planning lights (it has its own), the planning aids, the
#: model, the device's copy, the handles.
VIEWER_HIDES = (
    "/lights",
    "/model",
    "/chains",
    "/rungs",
    "/curves",
    "/selection",
    "/labels",
    "/forces",
    "/device",
    "/brush",
    "/handles",
    "/gizmo",
)


class SceneView:
    """Owns every scene node the app draws; thread-safe (one lock around each redraw)."""

    def __init__(self, server: viser.ViserServer) -> None:
        self._server = server
        self._scene = server.scene
        self._lock = threading.RLock()
        self._chain_names: set[str] = set()
        self._device_names: set[str] = set()
        self.options = ViewOptions()
        self.chain_nodes: dict[str, object] = {}
        # what each chain node's GLB was built from: (quads, colours) in its own plane
        self._chain_drawn: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        # each chain's drawn particles, by the plan's vertices they came from (_particles)
        self._chain_particles: dict[str, tuple] = {}
        # the drawn model: the arrays it was sent from, their centre, its node pose (R, s, t)
        self._model_arrays: tuple | None = None
        self._model_centre = np.zeros(3)
        self._model_pose: tuple | None = None
        self._model_sent: tuple | None = None  # (centred float32 vertices, faces) sent
        self._plan: DisplayPlan | None = None
        self._beside_sent: tuple | None = None

    # -- set-up ---------------------------------------------------------------
    def setup(self, settings: DisplaySettings) -> None:
        """Lights (no environment map), the camera in front of the wall, wall and rail."""
        scene = self._scene
        scene.configure_environment_map(None)
        scene.configure_default_lights(enabled=False)
        scene.add_light_ambient("/lights/ambient", intensity=1.6)
        scene.add_light_directional("/lights/key", intensity=1.8, position=(400.0, 1200.0, 800.0))
        scene.add_light_directional("/lights/fill", intensity=0.6, position=(-600.0, 800.0, -400.0))
        self.frame_camera(settings)
        self.show_display(settings)

    def frame_camera(self, settings: DisplaySettings) -> None:
        """A viewer in front of the wall (+Y), to the right and above, looking at the display.

        From there X runs to the viewer's left, as the display frame (docs/frames.md) says.
        """
        size = max(settings.width, settings.height)
        # Aim a little to the display's right (-X) so it sits left of the GUI panel.
        centre = np.array([-0.2 * settings.width, settings.edge_length * 3, -settings.height / 2])
        camera = self._server.initial_camera
        camera.look_at = tuple(centre)
        camera.position = tuple(centre + np.array([-0.8, 1.0, 0.35]) * size)
        camera.up = (0.0, 0.0, 1.0)
        camera.near = max(size * 0.005, 0.5)
        camera.far = size * 50

    # -- drawing --------------------------------------------------------------
    def show_display(self, settings: DisplaySettings) -> None:
        wall, rail = geo.wall_and_rail(settings)
        with self._lock:
            self._scene.add_box(
                "/wall",
                color=WALL_COLOR,
                dimensions=wall.size,
                position=wall.center,
                opacity=0.9,
                cast_shadow=False,
            )
            self._scene.add_box(
                "/rail",
                color=RAIL_COLOR,
                dimensions=rail.size,
                position=rail.center,
                cast_shadow=False,
            )

    def show_model(self, vertices, faces, transform=None) -> None:
        """The model, semi-transparent, at ``/model``; None removes it.

        vertices (n, 3) are in the display frame (mm), or, with ``transform`` (4, 4:
        file coordinates -> display mm), in the model file's frame. A placement that
        is a similarity (rotation, uniform scale and shift: every placement without a
        depth scale) becomes the mesh node's pose, and the mesh itself is sent to the
        browsers only when ``vertices`` or ``faces`` are other arrays than last time:
        a change of pitch, chain count or adjustment then moves the model by a few
        bytes instead of re-sending a 100k-face mesh. Resets the live gizmo pose.
        """
        with self._lock:
            if vertices is None or len(vertices) == 0:
                self._scene.remove_by_name("/model")
                self._model_arrays, self._model_pose, self._model_sent = None, None, None
                self._show_beside()
                return
            pose = None if transform is None else _similarity(transform)
            with self._server.atomic():
                if pose is None:  # drawn as given (or placed here): the mesh is sent
                    placed = vertices if transform is None else _apply(vertices, transform)
                    self._send_model(placed, faces, None)
                    pose = (np.eye(3), 1.0, np.zeros(3))
                else:
                    arrays = self._model_arrays
                    if arrays is None or arrays[0] is not vertices or arrays[1] is not faces:
                        self._send_model(vertices, faces, (vertices, faces))
                # the mesh was sent centred on c (float32 keeps its precision there)
                rotation, scale, shift = pose
                pose = (rotation, scale, scale * rotation @ self._model_centre + shift)
                self._model_pose = pose
                self._set_model_node(*pose)
                self._show_beside()

    def _send_model(self, vertices, faces, arrays) -> None:
        """Send the mesh, centred on its bounding box centre; ``arrays`` is what it came from."""
        vertices = np.asarray(vertices, dtype=np.float64)
        centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2
        sent = ((vertices - centre).astype(np.float32), np.asarray(faces, dtype=np.uint32))
        self._scene.add_mesh_simple(
            "/model",
            vertices=sent[0],
            faces=sent[1],
            color=MODEL_COLOR,
            opacity=self.options.model_opacity,
            side="double",
            cast_shadow=False,
            receive_shadow=False,
            visible=self.options.model and not self.options.viewer,
        )
        self._model_arrays, self._model_centre, self._model_sent = arrays, centre, sent

    def _set_model_node(self, rotation: np.ndarray, scale: float, position: np.ndarray) -> None:
        self._set_node("/model", rotation, scale, position)

    def _set_node(self, name: str, rotation: np.ndarray, scale: float, position) -> None:
        node = self._scene.get_handle_by_name(name)
        if node is not None:
            node.position = tuple(float(v) for v in position)
            node.wxyz = tuple(float(v) for v in tf.SO3.from_matrix(rotation).wxyz)
            node.scale = float(scale)

    def set_model_visible(self, visible: bool) -> None:
        self.options.model = visible
        node = self._scene.get_handle_by_name("/model")
        if node is not None:
            node.visible = visible and not self.options.viewer

    def set_curves_visible(self, visible: bool) -> None:
        self.options.curves = visible
        node = self._scene.get_handle_by_name("/curves")
        if node is not None:
            node.visible = visible and not self.options.viewer

    def set_rungs_visible(self, visible: bool) -> None:
        """Hide the planned rungs while the animation draws intermediate poses."""
        node = self._scene.get_handle_by_name("/rungs")
        if node is not None:
            node.visible = visible and self.options.rungs and not self.options.viewer

    def show_plan(self, plan: DisplayPlan) -> None:
        """Every chain as one coloured mesh, all rungs as one line set, all curves as another."""
        settings = plan.display
        with self._lock, self._server.atomic():
            if settings is not None:
                self.show_display(settings)
            names = set()
            rungs, curves = [], []
            for chain in plan.chains:
                name = f"/chains/{chain.index:02d}"
                names.add(name)
                quads, colors = self._particles(name, chain, plan.edge_length)
                if len(quads):
                    self._add_chain_mesh(name, chain.x, quads, colors)
                    rungs.append(geo.rung_segments(chain.x, quads))
                else:
                    self._scene.remove_by_name(name)
                curves.append(geo.curve_segments(chain.x + geo.CURVE_BESIDE_MM, chain.curve))
            for stale in self._chain_names - names:
                self._scene.remove_by_name(stale)
            self._chain_names = names
            self._add_lines("/rungs", rungs, RUNG_COLOR, 1.2, self.options.rungs)
            self._add_lines("/curves", curves, CURVE_COLOR, 2.0, self.options.curves)
            self._plan = plan
            if self.options.viewer:
                self._show_surface()
                self.hide_for_viewer()

    def show_pose(self, index: int, x: float, quads: np.ndarray, colors: np.ndarray) -> None:
        """One chain in an intermediate pose (fold animation)."""
        with self._lock:
            self._add_chain_mesh(f"/chains/{index:02d}", x, quads, colors)

    def show_device(self, chains) -> None:
        """The chains as the device driver knows them (``device_view.DeviceChain``), beside
        the planned ones: ``/device/07``, one merged mesh per chain."""
        with self._lock, self._server.atomic():
            names = set()
            for chain in chains:
                name = f"/device/{chain.index:02d}"
                if len(chain.quads):
                    self._add_chain_mesh(name, chain.x, chain.quads, chain.colors)
                    names.add(name)
            for stale in self._device_names - names:
                self._scene.remove_by_name(stale)
            self._device_names = names
            if self.options.viewer:
                self.hide_for_viewer()

    def clear_device(self) -> None:
        with self._lock:
            for name in self._device_names:
                self._scene.remove_by_name(name)
            self._device_names = set()

    def set_model_pose(self, position, wxyz, scale: float) -> None:
        """Move the drawn model rigidly (live gizmo feedback); ``show_model`` resets it.

        (position, wxyz, scale) is a motion of the display frame, x -> k Q x + p, put
        after the placement the model is drawn with: (k s) (Q R) v + k Q t + p.
        """
        with self._lock:
            if self._model_pose is None:
                return
            rotation, size, shift = self._model_pose
            turn = tf.SO3(np.asarray(wxyz, dtype=np.float64)).as_matrix()
            k = float(scale)
            with self._server.atomic():
                self._set_model_node(
                    turn @ rotation, k * size, k * turn @ shift + np.asarray(position, float)
                )

    def show_selection(self, plan: DisplayPlan | None, index: int | None) -> None:
        """Highlight one chain: its particles' outlines, its curve and its lattice."""
        with self._lock, self._server.atomic():
            self._scene.remove_by_name("/selection")
            if plan is None or index is None or not (0 <= index < len(plan.chains)):
                return
            if self.options.viewer:  # drawn again when the Viewer scene ends
                return
            chain = plan.chains[index]
            settings = plan.display
            quads, _ = geo.chain_quads(chain, include_spare=False)
            if len(quads):
                self._scene.add_line_segments(
                    "/selection/outline",
                    geo.outline_segments(chain.x + 0.2, quads),
                    SELECT_COLOR,
                    thickness=2.5,
                    thickness_units="screen",
                )
            if settings is not None:
                pts = [chain.curve] + [np.asarray(v) for v in chain.vertices if len(v) == 3]
                u_max = max(float(np.max(p[:, 0])) for p in pts) + settings.edge_length
                v_min = min(float(np.min(p[:, 1])) for p in pts) - settings.edge_length
                lattice = geo.lattice_segments(settings, chain.x - 0.2, u_max, v_min)
                if len(lattice):
                    self._scene.add_line_segments(
                        "/selection/lattice",
                        lattice,
                        LATTICE_COLOR,
                        thickness=0.8,
                        thickness_units="screen",
                    )
            segments = geo.curve_segments(chain.x + geo.CURVE_BESIDE_MM, chain.curve)
            if len(segments):
                self._scene.add_line_segments(
                    "/selection/curve",
                    segments,
                    CURVE_COLOR,
                    thickness=3.0,
                    thickness_units="screen",
                )

    def clear_plan(self) -> None:
        with self._lock:
            for name in self._chain_names:
                self._scene.remove_by_name(name)
            self._chain_names = set()
            for name in ("/rungs", "/curves", "/selection"):
                self._scene.remove_by_name(name)

    # -- the Viewer camera's scene ------------------------------------------------
    def set_viewer(self, on: bool) -> None:
        """The scene a viewer sees (on) or the planning scene (off): the display's surface
        (``planner.display.display_mesh.display_surface``) shaded in one colour under a room's
        light, the wall and the rail; the planning lights, the model, the particles' colours,
        the aids and the device's copy hidden."""
        with self._lock, self._server.atomic():
            self.options.viewer = bool(on)
            if on:
                self._viewer_lights()
                self._show_surface()
            else:
                self._scene.remove_by_name("/viewer")
                self._beside_sent = None
            self.hide_for_viewer()
            self._show_beside()

    def set_beside(self, on: bool) -> None:
        """Show the model beside the display in the Viewer scene (at the same mm scale)."""
        with self._lock, self._server.atomic():
            self.options.beside = bool(on)
            self._show_beside()

    def hide_for_viewer(self) -> None:
        """Hide (Viewer scene) or show again every group of ``VIEWER_HIDES`` that exists;
        called again after anything redraws one of them."""
        hide = self.options.viewer
        shown = {
            "/model": self.options.model,
            "/rungs": self.options.rungs,
            "/curves": self.options.curves,
        }
        with self._lock:
            for name in VIEWER_HIDES:
                node = self._scene.get_handle_by_name(name)
                if node is not None:
                    node.visible = shown.get(name, True) and not hide

    def viewer_points(self) -> np.ndarray | None:
        """(n, 3) mm: what the Viewer camera must frame besides the display (the model's
        copy's box corners when it is shown), or None."""
        with self._lock:
            box = self._beside_box()
        if box is None:
            return None
        lo, hi, _ = box
        return np.array([[(lo, hi)[i >> k & 1][k] for k in range(3)] for i in range(8)], float)

    def _viewer_lights(self) -> None:
        """A room's light: a soft ambient and a light from above the viewer's left that
        rakes across the wall, so the relief reads by its shading (the planning lights,
        from the front, light every slope alike)."""
        self._scene.add_light_ambient("/viewer/lights/ambient", intensity=1.1)
        self._scene.add_light_directional(
            "/viewer/lights/rake", intensity=1.8, position=(900.0, 700.0, 1400.0)
        )

    def _show_surface(self) -> None:
        plan = self._plan
        if plan is None:
            self._scene.remove_by_name("/viewer/surface")
            return
        mesh = display_surface(geo.drawn_plan(plan, self.options.spare))
        if len(mesh.faces) == 0:
            self._scene.remove_by_name("/viewer/surface")
            return
        self._scene.add_mesh_simple(
            "/viewer/surface",
            vertices=mesh.vertices.astype(np.float32),
            faces=mesh.faces.astype(np.uint32),
            color=SURFACE_COLOR,
            side="double",
            cast_shadow=False,
            receive_shadow=False,
        )

    def _placed_model_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(lo, hi) (3,) mm of the drawn model as placed (display frame), or None."""
        sent, pose = self._model_sent, self._model_pose
        if sent is None or pose is None:
            return None
        rotation, scale, position = pose
        placed = scale * sent[0].astype(np.float64) @ rotation.T + position
        return placed.min(axis=0), placed.max(axis=0)

    def _beside_box(self) -> tuple[np.ndarray, np.ndarray, float] | None:
        """(lo, hi (3,) mm, X shift) of the model's copy beside the display, or None when
        it is not shown."""
        if not (self.options.viewer and self.options.beside) or self._plan is None:
            return None
        box = self._placed_model_box()
        if box is None:
            return None
        shift = beside_shift(self._plan, *box)
        return box[0] + (shift, 0.0, 0.0), box[1] + (shift, 0.0, 0.0), shift

    def _show_beside(self) -> None:
        box = self._beside_box()
        if box is None:
            self._scene.remove_by_name("/viewer/model")
            self._beside_sent = None
            return
        sent = self._model_sent
        if self._beside_sent is not sent:
            self._scene.add_mesh_simple(
                "/viewer/model",
                vertices=sent[0],
                faces=sent[1],
                color=MODEL_COLOR,
                side="double",
                cast_shadow=False,
                receive_shadow=False,
            )
            self._beside_sent = sent
        rotation, scale, position = self._model_pose
        self._set_node("/viewer/model", rotation, scale, position + np.array([box[2], 0.0, 0.0]))

    # -- helpers --------------------------------------------------------------
    def _particles(self, name: str, chain, edge_length: float):
        """(quads (k, 4, 2), colours (k, 3)) of a chain's drawn particles; those of the last
        plan again when the chain's pose (its vertices, one object for chains of one shape
        and fold count, planner.display.chain_plans), roles and colouring are the same."""
        options = self.options
        grade = geo.miss_grade(chain, edge_length) if options.color_by == "miss" else None
        key = (chain.folds, chain.roles, options.spare, options.color_by, grade)
        hit = self._chain_particles.get(name)
        if hit is not None and hit[0] is chain.vertices and hit[1] == key:
            return hit[2], hit[3]
        quads, keep = geo.chain_quads(chain, include_spare=options.spare)
        colors = None
        if len(quads):
            colors = geo.chain_colors(chain, keep, options.color_by, edge_length)
        self._chain_particles[name] = (chain.vertices, key, quads, colors)
        return quads, colors

    def _add_chain_mesh(self, name, x, quads, colors) -> None:
        """Draw one chain's mesh: a new node, or new data for the node already there
        (a prop update costs viser a tenth of creating the node again).

        The mesh is built in the plane X = 0 and the node placed at X = x, so a chain a
        change left as it was (every chain but the brushed one on a stroke, those beside
        the model on a change of pitch, all of them on a change of N, whose spare particles
        are not drawn) is neither built nor sent again: at most its node moves."""
        quads = np.asarray(quads, dtype=np.float64)
        colors = np.asarray(colors, dtype=np.uint8)
        position = (float(x), 0.0, 0.0)
        node = self._scene.get_handle_by_name(name)
        if node is not None and node is self.chain_nodes.get(name):
            drawn = self._chain_drawn.get(name)
            if drawn is None or not (_same(drawn[0], quads) and _same(drawn[1], colors)):
                node.glb_data = triangle_glb(*geo.quad_mesh(0.0, quads, colors))
                self._chain_drawn[name] = (quads.copy(), colors.copy())
            if tuple(node.position) != position:
                node.position = position
            return
        glb = triangle_glb(*geo.quad_mesh(0.0, quads, colors))
        self.chain_nodes[name] = self._scene.add_glb(
            name, glb, position=position, cast_shadow=False, receive_shadow=False
        )
        self._chain_drawn[name] = (quads.copy(), colors.copy())

    def _add_lines(self, name, parts, color, width, visible) -> None:
        parts = [p for p in parts if len(p)]
        if not parts:
            self._scene.remove_by_name(name)
            return
        self._scene.add_line_segments(
            name,
            np.concatenate(parts),
            color,
            thickness=width,
            thickness_units="screen",
            visible=visible and not self.options.viewer,
        )


#: The gap between the display and the model's copy beside it: this share of the display's
#: width, at least two pitches.
BESIDE_GAP_SHARE = 0.1


def beside_shift(plan: DisplayPlan, lo, hi) -> float:
    """The X shift (mm) that puts a model with box [lo, hi] beside the display: on the
    viewer's left (+X, docs/frames.md), a gap clear of the display's left edge, at the same
    height and distance from the wall (a copy at the same scale, side by side)."""
    settings = plan.display
    if settings is not None:
        edge, pitch, width = settings.width / 2, settings.pitch, settings.width
    else:
        xs = [c.x for c in plan.chains] or [0.0]
        pitch = plan.edge_length
        edge, width = max(xs) + pitch / 2, max(xs) - min(xs) + pitch
    gap = max(BESIDE_GAP_SHARE * width, 2 * pitch)
    return float(edge + gap - float(np.asarray(lo)[0]))


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays hold the same numbers in the same shape."""
    return a.shape == b.shape and np.array_equal(a, b)


def _similarity(transform) -> tuple[np.ndarray, float, np.ndarray] | None:
    """(rotation (3, 3), scale, shift (3,)) of a (4, 4) x -> s R x + t, or None for other maps."""
    matrix = np.asarray(transform, dtype=np.float64)
    if matrix.shape != (4, 4) or not np.isfinite(matrix).all():
        return None
    linear = matrix[:3, :3]
    det = float(np.linalg.det(linear))
    if det <= 0:
        return None
    scale = det ** (1 / 3)
    rotation = linear / scale
    if not np.allclose(rotation @ rotation.T, np.eye(3), rtol=0, atol=1e-9):
        return None
    return rotation, scale, matrix[:3, 3].copy()
