"""The "Edit" panel: undo / redo, the push/pull brush, and curve handles of the selected chain.

A click in the scene either picks a chain (brush off) or makes a brush stroke
there (brush on). Handles are transform gizmos constrained to the chain's plane
(Y and Z only); dragging one re-plans live without an undo entry, and releasing
it records one. Undo / Redo say what they undo (design.describe) and are disabled
when there is nothing; Ctrl+Z, Ctrl+Shift+Z and Ctrl+Y (Cmd on a Mac) trigger them
through viser's command hotkeys, which leave a focused text field's own undo alone.
The brush's radius and strength are checked number fields (number_field).
The brush's reach is drawn as a ring where it last acted (scene.brush).
"""

from __future__ import annotations

import threading

import numpy as np
import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.describe import describe
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.number_field import add_number_field
from chainfold.app.web.scene.brush import BrushRing
from chainfold.app.web.scene.picking import pick_chain
from chainfold.planner.display.edits import (
    BrushStroke,
    CurveDrag,
    CurveOverride,
    control_points,
)
from chainfold.planner.errors import InputError

__all__ = ["EditPanel"]

PULL, PUSH = "Pull out", "Push in"
HANDLE_COUNT = 8
#: The brush's defaults: a stroke that shows on the default display (15 mm barely did).
BRUSH_RADIUS_MM, BRUSH_STRENGTH_MM = 40.0, 80.0


def edits_text(edits) -> str:
    """ "Edits: n", the curves of an imported plan counted apart (they are its shape, not edits).

    >>> edits_text(())
    'Edits: 0'
    """
    imported = sum(isinstance(e, CurveOverride) for e in edits)
    text = f"Edits: {len(edits) - imported}"
    if imported:
        text += f" (on the {imported} curves of the imported plan)"
    return text


class EditPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Edit"):
            self.undo = gui.add_button(
                "Undo",
                icon=viser.Icon.ARROW_BACK_UP,
                disabled=True,
                hint="Undo the last change (Ctrl+Z)",
            )
            self.redo = gui.add_button(
                "Redo",
                icon=viser.Icon.ARROW_FORWARD_UP,
                disabled=True,
                hint="Redo what was undone (Ctrl+Shift+Z or Ctrl+Y)",
            )
            self.brush = gui.add_checkbox(
                "Brush", initial_value=False, hint="On: a click on the display pushes or pulls it"
            )
            self.action = gui.add_dropdown(
                "Brush action",
                options=[PULL, PUSH],
                hint="Pull out: towards the viewer; push in: towards the wall",
            )
            self.radius = add_number_field(
                ctx,
                "Brush radius (mm)",
                BRUSH_RADIUS_MM,
                low=1.0,
                hint="How far a stroke reaches, across chains and along them (the ring)",
            )
            self.strength = add_number_field(
                ctx,
                "Brush strength (mm)",
                BRUSH_STRENGTH_MM,
                low=0.1,
                hint="How far the surface moves at the stroke's centre (less towards the ring)",
            )
            self.handles_on = gui.add_checkbox(
                "Curve handles",
                initial_value=False,
                hint="Drag handles of the selected chain's curve",
            )
            self.clear = gui.add_button(
                "Clear edits", hint="Remove every brush stroke and handle drag (undoable)"
            )
            self.status = gui.add_markdown("Edits: 0")
        self.ring = BrushRing(ctx.server)
        self._last_stroke: BrushStroke | None = None
        self.undo.on_click(lambda e: self._step(e.client, undo=True))
        self.redo.on_click(lambda e: self._step(e.client, undo=False))
        self.commands = [
            (gui.add_command("Undo", hotkey="Z", modifier="cmd/ctrl", disabled=True), True),
            (gui.add_command("Redo", hotkey="Z", modifier="cmd/ctrl+shift", disabled=True), False),
            (gui.add_command("Redo (Y)", hotkey="Y", modifier="cmd/ctrl", disabled=True), False),
        ]
        for command, undo in self.commands:
            command.on_trigger(lambda e, undo=undo: self._step(e.client, undo=undo))
        self.clear.on_click(self._clear)
        self.brush.on_update(lambda e: self._draw_ring())
        self.radius.on_update(lambda e: self._draw_ring())
        ctx.on_design(lambda design: self.refresh_history())
        ctx.session.history_listeners.append(self.refresh_history)  # a drag recorded
        self.handles_on.on_update(lambda e: self._redraw_handles())
        ctx.server.scene.on_click()(self._clicked)
        ctx.on_result(self._result)
        ctx.on_selection(lambda index: self._redraw_handles())
        self._drag_lock = threading.Lock()
        self._dragging: dict | None = None
        self._handle_names: list[str] = []

    # -- undo / redo / clear ---------------------------------------------------
    def _step(self, client: viser.ClientHandle | None, undo: bool) -> None:
        design = self.ctx.session.undo() if undo else self.ctx.session.redo()
        if design is None:
            self.ctx.notify(client, "Nothing to " + ("undo" if undo else "redo"), "", seconds=2)
            return
        self.ctx.design_replaced()

    def refresh_history(self) -> None:
        """Undo / Redo (buttons and hotkeys) say what they do, and are off when nothing."""
        previous, current, following = self.ctx.session.neighbours()
        undo = describe(previous, current) if previous is not None else ""
        redo = describe(current, following) if following is not None else ""
        for handle, verb, what, present in (
            (self.undo, "Undo", undo, previous is not None),
            (self.redo, "Redo", redo, following is not None),
        ):
            label = f"{verb}: {what}" if what else verb
            if handle.label != label:
                handle.label = label
            if handle.disabled == present:
                handle.disabled = not present
        for command, is_undo in self.commands:
            present = (previous if is_undo else following) is not None
            if command.disabled == present:
                command.disabled = not present

    def _clear(self, event: viser.GuiEvent) -> None:
        self.ctx.session.change(lambda d: d.without_edits())

    # -- clicks -----------------------------------------------------------------
    def _clicked(self, event: viser.SceneClickEvent) -> None:
        result = self.ctx.session.result
        if result is None:
            return
        settings = result.design.settings
        pick = pick_chain(
            event.ray_origin,
            event.ray_direction,
            settings.chain_x(),
            result.curves or [c.curve for c in result.plan.chains],
            reach=max(settings.edge_length, settings.pitch),
        )
        if pick is None:
            return
        if not self.brush.value:
            self.ctx.pick(pick.index)
            return
        sign = 1.0 if self.action.value == PULL else -1.0
        try:
            stroke = BrushStroke(
                pick.x, pick.u, pick.v, float(self.radius.value), sign * float(self.strength.value)
            )
        except InputError as error:
            self.ctx.notify(event.client, "No brush stroke", str(error), Tone.ERROR)
            return
        self._last_stroke = stroke
        self.ctx.session.change(lambda d: d.with_edit(stroke))
        self._draw_ring()

    def _draw_ring(self) -> None:
        """The brush's reach where it last acted (the display's middle before a stroke)."""
        if not self.brush.value:
            self.ring.hide()
            return
        radius = float(self.radius.value or BRUSH_RADIUS_MM)
        stroke = self._last_stroke
        if stroke is not None:
            x, u, v = stroke.x, stroke.u, stroke.v
        else:
            settings = self.ctx.session.design.settings
            x, u, v = 0.0, settings.edge_length * 2, -settings.height / 2
        self.ring.show(x, u, v, radius, f"brush reach: {radius:g} mm")

    # -- handles ------------------------------------------------------------------
    def _result(self, result: PlanResult) -> None:
        self.status.content = edits_text(result.design.edits)
        self.refresh_history()
        with self._drag_lock:
            dragging = self._dragging is not None
        if not dragging:
            self._redraw_handles(result)

    def _redraw_handles(self, result: PlanResult | None = None) -> None:
        scene = self.ctx.server.scene
        for name in self._handle_names:
            scene.remove_by_name(name)
        self._handle_names = []
        result = result or self.ctx.session.result
        index = self.ctx.selected
        if not self.handles_on.value or result is None or index is None:
            return
        if index >= len(result.curves):
            return
        x = float(result.design.settings.chain_x()[index])
        t, points = control_points(result.curves[index], HANDLE_COUNT)
        size = max(result.design.settings.edge_length * 2.5, 10.0)
        for k, (tk, p) in enumerate(zip(t, points, strict=True)):
            name = f"/handles/{k}"
            handle = scene.add_transform_controls(
                name,
                scale=size,
                active_axes=(False, True, True),
                disable_rotations=True,
                position=(x, float(p[0]), float(p[1])),
                depth_test=False,
                translation_limits=((-1e6, 1e6), (-1e6, 1e6), (-1e6, 1e6)),
            )
            handle.on_update(self._handle_moved(x, float(tk), np.array(p, dtype=np.float64)))
            self._handle_names.append(name)

    def _handle_moved(self, x: float, t: float, start: np.ndarray):
        def moved(event: viser.TransformControlsEvent) -> None:
            position = np.asarray(event.target.position, dtype=np.float64)
            du, dv = position[1] - start[0], position[2] - start[1]
            with self._drag_lock:
                if self._dragging is None:
                    self._dragging = {"before": self.ctx.session.design}
                before = self._dragging["before"]
            edit = CurveDrag(x, t, float(du), float(dv), reach=1.0 / HANDLE_COUNT)
            self.ctx.session.change(lambda d: before.with_edit(edit), record=False)
            if event.phase == "end":
                with self._drag_lock:
                    self._dragging = None
                self.ctx.session.commit(before)

        return moved
