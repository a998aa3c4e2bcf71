"""The "Model" panel: upload a model or open a bundled example, and place it.

Loading runs in the upload callback (viser's thread pool) with a loading
notification; a file that cannot be read gives a notification naming the problem
and leaves the previous model and plan in place. Placement: up axis, facing side,
a one-click turn between standing on and hanging from its flat face, fit (to the
particle budget, to the display's size, or none), depth scale, a silhouette relief for
a flat model (its outline raised off the wall by a depth), plus an
offset / turn / scale adjustment that the gizmo on the model edits too (see
``placement_adjust`` and ``gizmo``, which adds its *Gizmo* choice to this panel's folder).
An IFC model gets a checklist of its element classes and storeys (panels.ifc_checklist).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.number_field import add_number_field
from chainfold.app.web.panels.guidance import model_size_line
from chainfold.app.web.panels.ifc_checklist import IfcChecklist
from chainfold.app.web.shared_fields import show, take_upload
from chainfold.app.web.upload_limits import at_most
from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import FITS, FRONTS, UPS, Placement, other_way
from chainfold.planner.errors import InputError
from chainfold.planner.files.formats import UNIT_SCALES
from chainfold.planner.files.ifc import IfcOptions
from chainfold.planner.files.models import example_names, read_example, read_model
from chainfold.planner.limits import MODEL_BYTES
from chainfold.planner.ranges import silhouette_depth

__all__ = ["ModelPanel", "AUTO_UNITS", "UNIT_CHOICES"]

AUTO_UNITS = "auto (file, else mm)"
UNIT_CHOICES = (AUTO_UNITS, *UNIT_SCALES)


def _shown_on(notes, every_s: float = 0.25):
    """progress(fraction, message) that shows the message in ``notes`` (an IFC model's
    contents, then its elements as they are made), at most every ``every_s``."""
    last = [-1.0]

    def progress(fraction: float, message: str) -> None:
        now = time.monotonic()
        if fraction > 0 and now - last[0] < every_s:
            return
        last[0] = now
        for note in notes:
            note.body = f"{message} ({fraction:.0%})" if fraction > 0 else message

    return progress


def _size_line(model) -> str:
    loaded = model.loaded
    extent = (
        np.ptp(np.asarray(loaded.mesh.vertices), axis=0) if len(loaded.mesh.vertices) else (0, 0, 0)
    )
    return model_size_line(extent, loaded.units, loaded.unit_scale, loaded.units_from)


class ModelPanel:
    """Upload / example / placement fields; keeps them in step with the design."""

    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Model") as self.folder:
            self.upload = gui.add_upload_button(
                "Upload model",
                icon=viser.Icon.UPLOAD,
                hint=f"STL, OBJ, PLY, GLB, glTF, OFF, 3MF, DAE, IFC; {at_most(MODEL_BYTES)}",
            )
            self.names = example_names()
            self.example = gui.add_dropdown(
                "Example",
                options=self.names or ["(none bundled)"],
                disabled=not self.names,
                hint="A model bundled with chainfold; Open example loads it",
            )
            self.open_example = gui.add_button(
                "Open example",
                disabled=not self.names,
                hint="Load the example chosen above (placement and edits start afresh)",
            )
            self.units = gui.add_dropdown(
                "Units",
                options=UNIT_CHOICES,
                initial_value=AUTO_UNITS,
                hint="The unit of a file that does not state one (STL, OBJ, PLY ...); a unit "
                "the file states wins. Matters when Fit is none.",
            )
            self.size = gui.add_markdown("")
            self.up = gui.add_dropdown(
                "Up axis",
                options=UPS,
                initial_value="auto",
                hint="The model's axis that points up on the wall (auto: the format's usual one)",
            )
            self.front = gui.add_dropdown(
                "Facing",
                options=FRONTS,
                initial_value="auto",
                hint="The model's side that faces the viewer, away from the wall "
                "(auto: the side with the most relief)",
            )
            self.other_way = gui.add_button(
                "Stand on / hang from its flat face",
                hint="A model with a large flat face either stands on it or hangs from it "
                "on the wall; this turns it the other way (the summary says which rule "
                "decided the automatic placement)",
            )
            self.fit = gui.add_dropdown(
                "Fit",
                options=FITS,
                initial_value="budget",
                hint="budget: the largest size every chain's particles can trace; "
                "size: fill the display's width or height; none: the model's size in mm",
            )
            self.depth = gui.add_slider(
                "Depth scale",
                0.05,
                1.0,
                0.05,
                1.0,
                hint="Compress the model's depth (bas-relief): 1 keeps it, 0.3 flattens it",
            )
            self.silhouette = add_number_field(
                ctx,
                "Silhouette depth (mm)",
                0.0,
                low=0.0,
                hint="0 = off. Plan the model's outline seen from the front raised this many "
                "mm off the wall, instead of the model: for a flat model (a cut-out, a "
                "plate) that shows nothing face-on",
            )
            self.offset = gui.add_vector3(
                "Offset (mm)",
                (0.0, 0.0, 0.0),
                step=1.0,
                hint="Move the placed model along X (left), Y (out of the wall), Z (up)",
            )
            self.rotation = gui.add_vector3(
                "Rotate XYZ (deg)",
                (0.0, 0.0, 0.0),
                step=1.0,
                hint="Turn the placed model about its centre, about X, Y, Z in this order",
            )
            self.scale = add_number_field(  # a checked number field (number_field)
                ctx,
                "Scale",
                1.0,
                low=0.01,
                high=100.0,
                hint="Scale the placed model about its centre (after Fit)",
            )
            self.reset = gui.add_button(
                "Reset placement", hint="Back to the automatic placement: no offset, turn, scale"
            )
            self.show_model = gui.add_checkbox(
                "Show model", initial_value=True, hint="Draw the model, see-through"
            )
            self.show_curves = gui.add_checkbox(
                "Show curves", initial_value=True, hint="Draw every chain's target curve (green)"
            )
            self.color_by = gui.add_dropdown(
                "Colour chains by",
                options=("miss", "fold"),
                initial_value=ctx.view.options.color_by,
                hint="miss: yellow beyond l, red beyond 2 l, charcoal overflow; fold: L / R",
            )
        self.ifc = IfcChecklist(gui, self.folder, self._ifc_changed)
        self.other_way.on_click(self._other_way)
        self.upload.on_upload(self._uploaded)
        ctx.uploads.add(self.upload, MODEL_BYTES, self._refused)  # refused while it arrives
        self.units.on_update(self._units_changed)
        self.open_example.on_click(self._open_example)
        self.example.on_update(lambda _: self._offer_open())
        for handle in (
            self.up,
            self.front,
            self.fit,
            self.depth,
            self.offset,
            self.rotation,
            self.scale,
        ):
            handle.on_update(self._placement_changed)
        self.silhouette.on_update(self._silhouette_changed)
        self.reset.on_click(self._reset)
        self.show_model.on_update(lambda e: ctx.view.set_model_visible(self.show_model.value))
        self.show_curves.on_update(lambda e: ctx.view.set_curves_visible(self.show_curves.value))
        self.color_by.on_update(self._color_by_changed)
        ctx.on_design(self.show_design)

    # -- loading ----------------------------------------------------------------
    def _uploaded(self, event: viser.GuiEvent) -> None:
        name, content = take_upload(self.upload)
        self.load(content, name, event.client)

    def _refused(self, client: viser.ClientHandle, name: str, why: str) -> None:
        self.ctx.notify(client, f"Could not load {name}", why, Tone.ERROR)

    def _offer_open(self) -> None:
        """Open example is enabled only while Example names a bundled example: after an
        upload it shows "(uploaded: ...)", and a click then had nothing to open."""
        self.open_example.disabled = self.example.value not in self.names

    def _open_example(self, event: viser.GuiEvent) -> None:
        name = self.example.value
        if name not in self.names:  # a click that raced the button's disabling
            self.ctx.notify(
                event.client,
                "Choose an example first",
                f"Example shows the model loaded now, {name}; choose one of the bundled "
                "examples in the list, then Open example",
                Tone.INFO,
                seconds=8,
            )
            return
        try:
            model = read_example(name)
        except InputError as error:
            self.ctx.notify(event.client, f"Could not open {name}", str(error), Tone.ERROR)
            return
        self._use(model, event.client)

    def load(self, data: bytes, name: str, client: viser.ClientHandle | None) -> bool:
        """Read a model and make it the design's; False (and a notification) when it fails."""
        busy = self.ctx.notify(client, f"Loading {name}", "Reading the model...", loading=True)
        try:
            model = read_model(data, name, units=self._units(), progress=_shown_on(busy))
        except InputError as error:
            for note in busy:
                note.remove()
            self.ctx.notify(client, f"Could not load {name or 'the file'}", str(error), Tone.ERROR)
            return False
        for note in busy:
            note.remove()
        self._use(model, client)
        return True

    def _use(self, model, client) -> None:
        design = self.ctx.session.change(lambda d: d.with_model(model, Placement()))
        self.show_design(design)
        parts = f", {model.loaded.parts} parts" if getattr(model.loaded, "parts", 1) > 1 else ""
        faces = len(model.loaded.mesh.faces)
        body = f"{faces:,} faces{parts}. {_size_line(model)}"
        self.ctx.notify(client, f"Loaded {model.name}", body, Tone.SUCCESS)

    def _units(self) -> str | None:
        return None if self.units.value == AUTO_UNITS else str(self.units.value)

    def _units_changed(self, event: viser.GuiEvent) -> None:
        """Read the current model again in the chosen units (placement and edits kept)."""
        if event.client is None:
            return
        current = self.ctx.session.design.model
        if current is None:
            return
        ifc = current.loaded.ifc.options if current.loaded.ifc is not None else None
        try:
            model = read_model(current.data, current.name, units=self._units(), ifc=ifc)
        except InputError as error:
            self.ctx.notify(event.client, "Units not changed", str(error), Tone.ERROR)
            return
        for warning in model.loaded.warnings:
            self.ctx.notify(event.client, "Units", warning, Tone.INFO, seconds=8)
        self.ctx.session.change(lambda d: replace(d, model=model))
        self._show_model(model)

    def _ifc_changed(self, options: IfcOptions, client) -> None:
        """Read the IFC model again with the classes and storeys ticked (placement kept)."""
        current = self.ctx.session.design.model
        if current is None:
            return
        busy = self.ctx.notify(
            client, f"Loading {current.name}", "Reading the model...", loading=True
        )
        try:
            model = read_model(
                current.data,
                current.name,
                units=self._units(),
                ifc=options,
                progress=_shown_on(busy),
            )
        except InputError as error:
            self.ctx.notify(client, "Elements not changed", str(error), Tone.ERROR)
            self._show_model(current)
            return
        finally:
            for note in busy:
                note.remove()
        self.ctx.session.change(lambda d: replace(d, model=model))
        self._show_model(model)

    def _other_way(self, event: viser.GuiEvent) -> None:
        """Turn the model the other way about its flattest large face (placement.other_way)."""
        design = self.ctx.session.design
        if design.model is None:
            return
        turned = other_way(design.model.loaded, design.placement)
        if turned is None:
            self.ctx.notify(
                event.client, "No flat face", "The model has no large flat face", Tone.INFO
            )
            return
        placement, why = turned
        design = self.ctx.session.change(lambda d: d.with_placement(placement))
        self.show_design(design)
        self.ctx.notify(event.client, "Turned", f"The model is {why}", Tone.INFO, seconds=4)

    def _show_model(self, model) -> None:
        """The Example choice, the size line and the IFC checklist follow the design's model
        (stale no more)."""
        self.size.content = _size_line(model) if model is not None else "No model."
        self.ifc.show(model.loaded.ifc if model is not None else None)
        if not self.names:
            return
        if model is not None and model.name in self.names:
            options, value = self.names, model.name
        elif model is not None:
            value = f"(uploaded: {model.name})"
            options = [value, *self.names]
        else:
            value = "(no model)"
            options = [value, *self.names]
        if tuple(options) != tuple(self.example.options):
            self.example.options = options
        self.example.value = value
        self._offer_open()

    # -- placement ---------------------------------------------------------------
    def _placement_changed(self, event: viser.GuiEvent) -> None:
        if event.client is None:  # set by show_design, not by the user
            return
        try:
            base = Placement(
                up=self.up.value,
                front=self.front.value,
                fit=str(self.fit.value),
                depth_scale=float(self.depth.value),
            )
            adjust = Adjust(
                offset=tuple(float(v) for v in self.offset.value),
                rotation_deg=tuple(float(v) for v in self.rotation.value),
                scale=float(self.scale.value),
            )
        except InputError as error:
            self.ctx.notify(event.client, "Placement not changed", str(error), Tone.ERROR)
            self.show_design(self.ctx.session.design)
            return
        self.ctx.session.change(lambda d: d.with_placement(base, adjust))

    def _silhouette_changed(self, event: viser.GuiEvent) -> None:
        """A silhouette depth (mm, 0 = off) in its range (planner/ranges.py), else refused."""
        if event.client is None:
            return
        try:
            self.set_silhouette(float(self.silhouette.value))
        except (InputError, TypeError, ValueError) as error:
            self.ctx.notify(event.client, "Silhouette not changed", str(error), Tone.ERROR)
            self.show_design(self.ctx.session.design)

    def set_silhouette(self, depth: float) -> Design:
        """Plan the model's silhouette relief of ``depth`` mm (0 = off); InputError outside
        its range (the Summary's offer calls this too)."""
        design = self.ctx.session.design
        if depth != 0:
            s = design.settings
            depth = silhouette_depth(s.particles_per_chain, s.edge_length).check(depth)
        design = self.ctx.session.change(lambda d: d.with_silhouette(depth or None))
        self.show_design(design)
        return design

    def _color_by_changed(self, event: viser.GuiEvent) -> None:
        self.ctx.view.options.color_by = str(self.color_by.value)
        result = self.ctx.session.result
        if result is not None:
            self.ctx.view.show_plan(result.plan)

    def _reset(self, event: viser.GuiEvent) -> None:
        design = self.ctx.session.change(lambda d: d.with_placement(Placement(), Adjust()))
        self.show_design(design)

    def show_design(self, design: Design) -> None:
        """Show the design's placement in the fields (no re-plan: callbacks see client None)."""
        self._show_model(design.model)
        base = design.placement
        show(self.up, base.up)
        show(self.front, base.front)
        show(self.fit, base.fit)
        show(self.depth, float(base.depth_scale))
        show(self.offset, tuple(float(v) for v in design.adjust.offset))
        show(self.rotation, tuple(float(v) for v in design.adjust.rotation_deg))
        show(self.scale, float(design.adjust.scale))
        show(self.silhouette, float(design.silhouette or 0.0))
