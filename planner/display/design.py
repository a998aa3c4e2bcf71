"""What determines a display plan: the model, its placement, the display, the fill, the edits.

A ``Design`` is an immutable snapshot; every change makes a new one
(``dataclasses.replace``), so the app's undo/redo is a list of snapshots, a
background re-plan always works on a consistent one, and ``chainfold plan
PROJECT`` plans exactly what the app showed (planner.display.stages.plan_design).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.edits import Edit
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.regions import FillMode
from chainfold.planner.files.meshes import LoadedMesh
from chainfold.planner.plan_model import DisplaySettings

__all__ = ["Design", "Model"]


@dataclass(frozen=True, eq=False)
class Model:
    """A loaded model and the file's bytes (a project file can embed them).

    Compares and hashes by identity: two loads of one file are two models.
    """

    loaded: LoadedMesh
    data: bytes = field(repr=False)

    @property
    def name(self) -> str:
        return self.loaded.name

    @property
    def sha256(self) -> str:
        return self.loaded.sha256


@dataclass(frozen=True)
class Design:
    """One snapshot of a design.

    ``placement`` is the automatic placement and ``adjust`` the user's offset /
    rotation / scale on top of it; ``model`` None plans the straight wall curves.
    ``silhouette``: the depth (mm) of the model's silhouette relief, planned instead of
    the model (docs/planning.md "Silhouette relief"); None plans the model itself.
    """

    model: Model | None
    placement: Placement = field(default_factory=Placement)
    adjust: Adjust = field(default_factory=Adjust)
    settings: DisplaySettings = field(default_factory=DisplaySettings)
    fill: str = FillMode.BRIDGE.value
    edits: tuple[Edit, ...] = ()
    silhouette: float | None = None

    def with_settings(self, settings: DisplaySettings) -> Design:
        return replace(self, settings=settings)

    def with_fill(self, fill: str) -> Design:
        return replace(self, fill=fill)

    def with_placement(self, placement: Placement, adjust: Adjust | None = None) -> Design:
        return replace(self, placement=placement, adjust=adjust or self.adjust)

    def with_model(self, model: Model, placement: Placement) -> Design:
        """A new model starts with its own placement, no edits and no silhouette relief
        (they were for the old shape)."""
        return replace(
            self, model=model, placement=placement, adjust=Adjust(), edits=(), silhouette=None
        )

    def with_silhouette(self, depth: float | None) -> Design:
        """The design planned on the model's silhouette relief of ``depth`` mm (None: off)."""
        return replace(self, silhouette=None if depth is None else float(depth))

    def with_edit(self, edit: Edit) -> Design:
        return replace(self, edits=self.edits + (edit,))

    def without_edits(self) -> Design:
        return replace(self, edits=())
