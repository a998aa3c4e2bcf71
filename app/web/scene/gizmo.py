"""A transform gizmo on the model: move, rotate or scale it; the plan follows the drag.

*Gizmo* (in the Model panel) is off, *move / rotate* (viser's transform controls
at the model's pivot) or *scale* (one vertical handle: up enlarges, down shrinks).
The gizmo edits the same adjustment as the numeric *Offset*, *Rotate* and *Scale*
fields (``gizmo_math``). While it is dragged the drawn model follows at once
(one node transform), the plan follows when the gizmo has been still for a moment
(no undo entry) and when it is released (one undo entry for the whole drag, in the
design's History, so Undo / Redo restore the placement and the fields).

The pose callbacks are ``async``: viser runs them on its event loop in order, and
they only hand the pose to a ``DragCoalescer``, whose thread does the work.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.scene.gizmo_drag import DragCoalescer
from chainfold.app.web.scene.gizmo_math import (
    adjust_from_move,
    adjust_from_scale,
    gizmo_pose,
    live_transform,
)
from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design

__all__ = ["GizmoMode", "GizmoPose", "ModelGizmo"]

GIZMO_NAME = "/gizmo"


class GizmoMode(StrEnum):
    OFF = "off"
    MOVE = "move / rotate"
    SCALE = "scale"


@dataclass(frozen=True)
class GizmoPose:
    """Where the gizmo is: position (3,) mm and orientation wxyz (4,) in the display frame."""

    position: np.ndarray
    wxyz: np.ndarray


@dataclass(frozen=True)
class _Drag:
    """What a drag starts from: the design, its adjustment, the pivot c (3,), the gizmo's
    start position (3,) and size (mm), and the mode."""

    before: Design
    adjust: Adjust
    centre: np.ndarray
    start: np.ndarray
    size: float
    mode: GizmoMode


class ModelGizmo:
    def __init__(self, ctx: AppContext, model_panel) -> None:
        self.ctx = ctx
        self.model_panel = model_panel
        with model_panel.folder:
            self.mode = ctx.server.gui.add_dropdown(
                "Gizmo",
                options=[m.value for m in GizmoMode],
                initial_value=GizmoMode.OFF.value,
                hint="Drag the model in the scene; the plan follows when you let go",
            )
        self._lock = threading.Lock()
        self._drag: _Drag | None = None
        self._handle = None
        self._pose: tuple | None = None  # (mode, position, wxyz, size) the handle was drawn at
        self._centre, self._size, self._mode = np.zeros(3), 10.0, GizmoMode.OFF
        self.drags = DragCoalescer(self._preview, self._settle, self._release, self._failed)
        self.mode.on_update(lambda e: self.redraw())
        ctx.on_result(lambda result: self.redraw(result))

    # -- the scene handle --------------------------------------------------------------
    def redraw(self, result: PlanResult | None = None) -> None:
        """Put the gizmo at the model's pivot (or remove it); not while it is dragged."""
        with self._lock:
            if self._drag is not None:
                return
        result = result or self.ctx.session.result
        mode = GizmoMode(self.mode.value)
        placed = result.placed if result is not None else None
        if mode is GizmoMode.OFF or placed is None:
            self._remove()
            return
        position, wxyz = gizmo_pose(result.design.adjust, placed.centre)
        extent = np.ptp(np.asarray(placed.vertices), axis=0)
        size = float(max(np.max(extent) * 0.35, 10.0))
        if mode is GizmoMode.SCALE:
            wxyz = np.array([1.0, 0.0, 0.0, 0.0])  # a vertical handle in the display frame
        pose = (mode, tuple(map(float, position)), tuple(map(float, wxyz)), size)
        with self._lock:
            if self._handle is not None and self._pose == pose:
                # a plan that left the handle where it was: re-adding it would rebuild it
                # in every browser, and lose a drag that starts just then
                return
        handle = self.ctx.server.scene.add_transform_controls(
            GIZMO_NAME,
            scale=size,
            position=tuple(position),
            wxyz=tuple(wxyz),
            active_axes=(False, False, True) if mode is GizmoMode.SCALE else (True, True, True),
            disable_rotations=mode is GizmoMode.SCALE,
            disable_sliders=mode is GizmoMode.SCALE,
            line_width=4.0,
            depth_test=False,
            translation_limits=((-1e6, 1e6),) * 3,
        )
        handle.on_update(self._moved)
        with self._lock:
            self._handle, self._pose = handle, pose
            self._centre, self._size, self._mode = np.asarray(placed.centre), size, mode

    def _remove(self) -> None:
        with self._lock:
            handle, self._handle, self._pose = self._handle, None, None
        if handle is not None:
            handle.remove()

    async def _moved(self, event: viser.TransformControlsEvent) -> None:
        """viser's event loop, in order: start a drag, or hand its pose on."""
        if event.client is None:
            return
        pose = GizmoPose(np.array(event.target.position), np.array(event.target.wxyz))
        self.begin(pose, restart=event.phase == "start")
        if event.phase == "end":
            self.drags.end(pose)
        elif event.phase == "update":
            self.drags.update(pose)

    def begin(self, pose: GizmoPose, restart: bool = False) -> None:
        """Remember what a drag starts from (at its first event)."""
        with self._lock:
            if self._drag is not None and not restart:
                return
            before = self.ctx.session.design
            self._pose = None  # the browsers' handle moves: the next redraw puts it back
            self._drag = _Drag(
                before, before.adjust, self._centre, pose.position, self._size, self._mode
            )

    # -- the coalescer's actions (its own thread) ----------------------------------------
    def _target(self, pose: GizmoPose) -> tuple[_Drag, Adjust]:
        with self._lock:
            drag = self._drag
        if drag.mode is GizmoMode.SCALE:
            lift = float(pose.position[2] - drag.start[2])
            return drag, adjust_from_scale(drag.adjust, lift, drag.size)
        return drag, adjust_from_move(drag.adjust, drag.centre, pose.position, pose.wxyz)

    def _preview(self, pose: GizmoPose) -> None:
        drag, target = self._target(pose)
        result = self.ctx.session.result
        drawn = result.design.adjust if result is not None else drag.adjust
        position, wxyz, scale = live_transform(drawn, target, drag.centre)
        self.ctx.view.set_model_pose(position, wxyz, scale)

    def _settle(self, pose: GizmoPose) -> None:
        drag, target = self._target(pose)
        self.ctx.session.change(lambda d: drag.before.with_placement(d.placement, target), False)

    def _release(self, pose: GizmoPose) -> None:
        session = self.ctx.session
        try:
            drag, target = self._target(pose)
            session.change(lambda d: drag.before.with_placement(d.placement, target), False)
            session.commit(drag.before)
        finally:
            with self._lock:
                self._drag = None
        self.model_panel.show_design(session.design)
        result = session.result
        if result is not None and result.design == session.design:
            self.redraw(result)  # published before the drag ended: place the gizmo now

    def _failed(self, error: Exception) -> None:
        self.ctx.notify(None, "Placement not changed", str(error), Tone.ERROR)
        with self._lock:
            dragging = self._drag is not None
        if not dragging:
            self.redraw()  # the handle goes back to where the model stayed
