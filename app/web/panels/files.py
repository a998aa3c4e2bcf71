"""The "Files" panel: export the plan (browser download) and import one; save and open projects.

An imported plan becomes a design without a model whose chains' curves are the
plan's curves (``CurveOverride`` edits), so re-planning reproduces it and it can
be edited further. Project files are handled in ``project``.
"""

from __future__ import annotations

from pathlib import PurePath

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.shared_fields import take_upload
from chainfold.app.web.upload_limits import at_most
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import CurveOverride
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import InputError
from chainfold.planner.files import dumps_plan, plan_to_dict
from chainfold.planner.files.display_files import display_mesh_bytes
from chainfold.planner.files.project import project_from_bytes, project_to_bytes
from chainfold.planner.limits import TEXT_BYTES
from chainfold.planner.plan_checks import plan_from_bytes
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = ["FilesPanel", "design_from_plan"]


def design_from_plan(plan: DisplayPlan, base: Design) -> Design:
    """A design that re-plans to ``plan``: no model, the plan's display, its curves as edits."""
    settings = plan.display
    if settings is None:  # a plan of one curve (chainfold plan-curve)
        longest = max((len(c.folds) for c in plan.chains), default=1)
        settings = DisplaySettings(
            chains=len(plan.chains),
            edge_length=plan.edge_length,
            particles_per_chain=max(longest, 1),
        )
    xs = settings.chain_x()
    edits = tuple(CurveOverride(float(xs[j]), c.curve) for j, c in enumerate(plan.chains))
    return Design(model=None, placement=Placement(), settings=settings, fill=base.fill, edits=edits)


def display_download(result) -> tuple[str, bytes]:
    """(file name, GLB bytes) of the displayed plan's meshes (planner/files/display_files.py)."""
    return f"{_stem(result.design)}.display.glb", display_mesh_bytes(result.plan, "glb")


def _stem(design: Design) -> str:
    return PurePath(design.model.name).stem if design.model else "chainfold"


class FilesPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Files", expand_by_default=False):
            self.export = gui.add_button(
                "Export plan",
                icon=viser.Icon.DOWNLOAD,
                hint="Download the plan file the device folds (docs/plan-file.md)",
            )
            self.export_mesh = gui.add_button(
                "Export display (GLB)",
                icon=viser.Icon.DOWNLOAD,
                hint="Download the folded display as meshes: every particle a solid plate, "
                "and the surface a viewer sees (docs/export.md)",
            )
            self.import_plan = gui.add_upload_button(
                "Import plan",
                mime_type=".json,application/json",
                hint="Load a plan file: its curves become the design (no model); "
                + at_most(TEXT_BYTES),
            )
            self.embed = gui.add_checkbox(
                "Embed model in project",
                initial_value=True,
                hint="Put the model file inside the project (off: a bundled example by name)",
            )
            self.save = gui.add_button(
                "Save project",
                icon=viser.Icon.DEVICE_FLOPPY,
                hint="Download model, placement, display, fill and edits as one file",
            )
            self.open = gui.add_upload_button(
                "Open project",
                mime_type=".json,application/json",
                hint=f"Load a saved *.chainfold.json project; {at_most(TEXT_BYTES)}",
            )
        self.export.on_click(self._export)
        self.export_mesh.on_click(self._export_mesh)
        self.import_plan.on_upload(self._import)
        self.save.on_click(self._save)
        self.open.on_upload(self._open)
        for button in (self.import_plan, self.open):  # refused while they arrive
            ctx.uploads.add(button, TEXT_BYTES, self._refuse)

    def _export(self, event: viser.GuiEvent) -> None:
        result = self.ctx.session.result
        if result is None or event.client is None:
            return
        text = dumps_plan(plan_to_dict(result.plan))
        name = f"{_stem(result.design)}.plan.json"
        event.client.send_file_download(name, text.encode("utf-8"), save_immediately=True)

    def _export_mesh(self, event: viser.GuiEvent) -> None:
        result = self.ctx.session.result
        if result is None or event.client is None:
            return
        name, data = display_download(result)
        event.client.send_file_download(name, data, save_immediately=True)

    def _import(self, event: viser.GuiEvent) -> None:
        name, content = take_upload(self.import_plan)
        try:  # parsed in a child process: the server serves everyone meanwhile
            plan = plan_from_bytes(content, "plan file")
            design = design_from_plan(plan, self.ctx.session.design)
        except InputError as error:
            self._refuse(event.client, name, str(error))
            return
        self.ctx.imported(design, name)
        self.ctx.session.change(lambda d: design)
        self.ctx.design_replaced()
        self.ctx.notify(
            event.client, f"Imported {name}", f"{len(plan.chains)} chains", Tone.SUCCESS
        )

    def _save(self, event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        design = self.ctx.session.design
        data = project_to_bytes(design, embed_model=bool(self.embed.value))
        event.client.send_file_download(
            f"{_stem(design)}.chainfold.json", data, save_immediately=True
        )

    def _open(self, event: viser.GuiEvent) -> None:
        name, content = take_upload(self.open)
        try:  # parsed in a child process, its model read in another
            design = project_from_bytes(content)
        except InputError as error:
            self._refuse(event.client, name, str(error))
            return
        self.ctx.session.change(lambda d: design)
        self.ctx.design_replaced()
        self.ctx.notify(event.client, f"Opened {name}", "", Tone.SUCCESS)

    def _refuse(self, client: viser.ClientHandle | None, name: str, why: str) -> None:
        self.ctx.notify(client, f"Could not open {name}", why, Tone.ERROR)
