"""A display plan from a model, in public stages that the CLI and the app share.

1. ``place_model``: the model placed in the display frame (automatic placement, then
   the user's adjustment) -> PlacedModel; with fit "budget" at the largest scale
   whose plans fit every chain's N particles (planner.display.fit.BudgetSearch), the
   placed model then carrying the curves the search made at that scale;
2. ``chain_curves`` (planner.display.sections): the placed mesh sectioned by every chain
   plane and each section turned into the chain's curve (docs/frames.md "From a section
   to a chain curve"); ``wall_curves`` without a model;
3. ``edit_curves``: the user's shape edits applied to those curves;
4. ``plan_chains`` (planner.display.chain_plans): every chain planned, then its visible
   relief measured (planner.display.relief; a warning when a model shows nothing);
5. ``source_info``: what the plan records about the model.

A silhouette depth (``place_model(silhouette=...)``) plans the model's outline raised off
the wall instead of the model (planner.display.silhouette; docs/planning.md "Silhouette
relief"): built in the display frame after the turn, at the fit to width and height, then
placed and fitted like a model.

``plan_design`` is their one composition. It takes stages 1 and 2 and the source from a
``Stages``: computed afresh (``DIRECT``, the CLI), or the app's caches of them
(app/web/design/pipeline.py); ``plan_display`` (a model given as a mesh) makes a Design
and plans it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import trimesh

from chainfold.planner import ranges
from chainfold.planner import tolerances as tol
from chainfold.planner.display.adjust import Adjust, adjust_matrix
from chainfold.planner.display.chain_plans import (
    DEFAULT_PLANNER,
    ChainCurve,
    Progress,
    plan_chains,
    report,
)
from chainfold.planner.display.design import Design, Model
from chainfold.planner.display.edits import CurveOverride, Edit, apply_edits
from chainfold.planner.display.fit import BudgetFit, BudgetSearch, FitReport, size_report
from chainfold.planner.display.placement import (
    Orientation,
    Placement,
    front_alternatives,
    orientation,
    placement_frame,
    placement_transform,
    size_fit,
    transform_vertices,
)
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.relief import plan_relief, relief_warning
from chainfold.planner.display.sections import chain_curves, iter_chain_curves, wall_curves
from chainfold.planner.display.silhouette import outline, raised, raised_frame
from chainfold.planner.display.slicing import box_bounds
from chainfold.planner.errors import InputError
from chainfold.planner.files.meshes import LoadedMesh
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings, SourceInfo

__all__ = [
    "DIRECT",
    "PlacedModel",
    "Stages",
    "chain_curves",
    "edit_curves",
    "iter_chain_curves",
    "place_model",
    "placed_curves",
    "plan_design",
    "plan_display",
    "plan_placed",
    "source_info",
    "wall_curves",
    "with_relief",
]


@dataclass(frozen=True)
class PlacedModel:
    """A model in the display frame.

    vertices (n, 3) float mm, faces (m, 3) int, transform (4, 4) from file
    coordinates to display mm, centre (3,) of the automatically placed bounding box
    (the pivot of the user's rotation and scale). orientation: the up and front
    chosen (None for an explicit transform). fit: how it was scaled and what binds
    (None until planned; the budget fit sets it). curves: the chain curves (made by
    ``fill``) the budget search sectioned at this placement, reused by stage 2 when
    nothing changed in between (None otherwise). silhouette: the depth (mm) when
    vertices and faces are the model's silhouette relief (its outline raised off the
    wall, planner.display.silhouette) and not the model; ``transform`` still places the
    model's file, and model_mm (3,) is then the model's own placed box size.
    """

    vertices: np.ndarray
    faces: np.ndarray
    transform: np.ndarray
    centre: np.ndarray
    orientation: Orientation | None = None
    fit_mode: str = "none"
    size_limit: str | None = None
    fit: FitReport | None = None
    curves: tuple[ChainCurve, ...] | None = None
    fill: str | None = None
    silhouette: float | None = None
    model_mm: tuple[float, float, float] | None = None

    @cached_property
    def model_size(self) -> tuple[float, float, float]:
        """(width X, depth Y, height Z) of the model's placed bounding box, mm (found once:
        the app re-plans one placed model many times)."""
        if self.model_mm is not None:
            return self.model_mm
        if not len(self.vertices):
            return (0.0, 0.0, 0.0)
        low, high = box_bounds(self.vertices)  # np.ptp(axis=0)'s numbers, many times faster
        return tuple(float(v) for v in high - low)


def place_model(
    loaded: LoadedMesh,
    placement: Placement,
    settings: DisplaySettings,
    adjust: Adjust | None = None,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    relative_scale: float | None = None,
    silhouette: float | None = None,
    progress: Progress | None = None,
) -> PlacedModel:
    """The model placed by ``placement`` (up, front, fit), then moved by ``adjust``.

    Fit "budget" searches the scale on the plans of ``fill``'s curves (planner.display.
    fit) by plan_chains' default planner, whatever planner the plan is then made with,
    so that ``--planner paper`` changes the walk and nothing else, the placement
    included; unless ``relative_scale`` (times the fit to width and height) is given.
    ``silhouette`` (mm, None: off): place the model's silhouette relief of that depth
    instead (``_silhouette_placed``). ``progress``: told of the budget search's probes
    (chain_plans.Progress; it may raise to stop the search).
    """
    if silhouette is not None:
        ranges.silhouette_depth(settings.particles_per_chain, settings.edge_length).check(
            silhouette
        )
        return _silhouette_placed(
            loaded,
            placement,
            settings,
            adjust,
            FillMode.parse(fill),
            relative_scale,
            silhouette,
            progress,
        )
    file_vertices = np.asarray(loaded.mesh.vertices, dtype=np.float64)
    faces = np.asarray(loaded.mesh.faces)
    if placement.transform is not None:
        base = placement_transform(loaded, placement, settings)
        auto = transform_vertices(file_vertices, base)
        centre = (auto.min(axis=0) + auto.max(axis=0)) / 2 if len(auto) else np.zeros(3)
        matrix = _adjusted(base, adjust, centre)
        vertices = auto if matrix is base else transform_vertices(file_vertices, matrix)
        return PlacedModel(vertices, faces, matrix, centre, fit_mode="transform")
    turn = orientation(loaded, placement)
    # The axes found once; the budget search re-places the model many times.
    original, placement = placement, replace(placement, up=turn.up, front=turn.front)
    if placement.fit == "budget" and relative_scale is None:
        fill = FillMode.parse(fill)
        return _budget_placed(loaded, original, placement, turn, settings, adjust, fill, progress)
    frame = placement_frame(loaded, placement)
    base = frame.matrix(placement, settings, relative_scale or 1.0)
    centre = frame.centre(base)
    matrix = _adjusted(base, adjust, centre)
    return PlacedModel(
        transform_vertices(file_vertices, matrix),
        faces,
        matrix,
        centre,
        turn,
        placement.fit,
        frame.size_limit(settings),
    )


def _budget_placed(
    loaded, original, placement, turn, settings, adjust, fill, progress=None
) -> PlacedModel:
    """The budget fit (planner.display.fit.BudgetSearch) of the automatic placement, then
    the user's ``adjust`` on top; for a model with no clear front, the other sides as good
    by their area are tried when the chosen one overflows even at the smallest scale, and
    the first that fits is taken (docs/frames.md "Fit")."""
    frame = placement_frame(loaded, placement)
    first = BudgetSearch(loaded, placement, frame, settings, fill, progress)
    fit = first.run()
    if fit.report.fits:
        return _with_adjust(_fitted(first, fit, turn), adjust, loaded)
    best = (fit, turn, first)
    for front in front_alternatives(loaded, original, turn):
        other = replace(placement, front=front)
        frame = placement_frame(loaded, other)
        search = BudgetSearch(loaded, other, frame, settings, fill, progress)
        search.shift = 0.0
        if search.overflows(tol.FIT_MIN_FILL):
            continue  # this side overflows at half size too
        trial = search.run(shifts=(0.0,))
        if trial.report.fits:
            why = f"{turn.front_from}; turned to {front}, the first side as large that fits"
            best = (trial, replace(turn, front=front, front_from=why), search)
            break
    fit, turn, search = best
    if not fit.report.fits and fill is not FillMode.RELIEF:
        fit = search.run_seen(fit.report.shift_mm)
    return _with_adjust(_fitted(search, fit, turn), adjust, loaded)


def _fitted(search: BudgetSearch, fit: BudgetFit, turn: Orientation | None) -> PlacedModel:
    """The model as the budget search placed it, with the curves it made there."""
    frame, settings = search.frame, search.settings
    return PlacedModel(
        fit.vertices,
        search.faces,
        fit.matrix,
        frame.centre(fit.matrix),
        turn,
        "budget",
        frame.size_limit(settings),
        fit=fit.report,
        curves=fit.curves,
        fill=search.fill.value,
    )


def _silhouette_placed(
    loaded, placement, settings, adjust, fill, relative_scale, depth, progress=None
):
    """The silhouette relief of ``depth`` mm placed as the model would be (docs/planning.md
    "Silhouette relief"). Its outline is the model's seen from the front once turned (up,
    front), raised ``depth`` mm off the wall at the fit to width and height (the budget
    search's start; the model's own size for fit "none"); from there it is a model like
    any other: the fit scales it uniformly, so the budget search's rule (a chain's K_j
    grows with the scale) holds, and the user's adjustment moves, turns and scales it.
    With an explicit transform the outline is the placed model's and ``depth`` is mm."""
    file_vertices = np.asarray(loaded.mesh.vertices, dtype=np.float64)
    faces = np.asarray(loaded.mesh.faces)
    if placement.transform is not None:
        base = placement_transform(loaded, placement, settings)
        vertices, solid = raised(outline(transform_vertices(file_vertices, base), faces), depth)
        centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2
        transform = _adjusted(base, adjust, centre)
        if transform is not base:
            vertices = transform_vertices(vertices, adjust_matrix(adjust, centre))
        return PlacedModel(
            vertices,
            solid,
            transform,
            centre,
            fit_mode="transform",
            silhouette=float(depth),
            model_mm=_placed_size(file_vertices, transform),
        )
    turn = orientation(loaded, placement)
    placement = replace(placement, up=turn.up, front=turn.front)
    frame = placement_frame(loaded, placement)
    start = size_fit(frame.upper - frame.lower, settings)[0] if placement.fit != "none" else 1.0
    vertices, solid, at = raised_frame(loaded, frame, turn.up, turn.front, depth / start)
    relief = replace(loaded, mesh=trimesh.Trimesh(vertices, solid, process=False))
    if placement.fit == "budget" and relative_scale is None:
        search = BudgetSearch(relief, placement, at, settings, fill, progress)
        fit = search.run()
        if not fit.report.fits and fill is not FillMode.RELIEF:
            fit = search.run_seen(fit.report.shift_mm)
        placed = _fitted(search, fit, None)
    else:
        base = at.matrix(placement, settings, relative_scale or 1.0)
        placed = PlacedModel(
            transform_vertices(vertices, base),
            solid,
            base,
            at.centre(base),
            fit_mode=placement.fit,
            size_limit=at.size_limit(settings),
        )
    # the model's own placement: the relief's scale and shift, its back on the wall
    model = placed.transform.copy()
    model[1, 3] = -model[1, 1] * frame.lower[1]
    model = model @ frame.rotation
    placed = replace(placed, orientation=turn, silhouette=float(depth))
    if adjust is not None and not adjust.is_identity:
        move = adjust_matrix(adjust, placed.centre)
        placed = replace(
            placed,
            vertices=transform_vertices(vertices, move @ placed.transform),
            curves=None,
            fill=None,
        )
        model = move @ model
    return replace(placed, transform=model, model_mm=_placed_size(file_vertices, model))


def _placed_size(file_vertices: np.ndarray, transform: np.ndarray) -> tuple[float, float, float]:
    """(3,) the size of the model's bounding box placed by ``transform``, mm."""
    if not len(file_vertices):
        return (0.0, 0.0, 0.0)
    placed = transform_vertices(file_vertices, transform)
    return tuple(float(v) for v in np.ptp(placed, axis=0))


def _with_adjust(placed: PlacedModel, adjust: Adjust | None, loaded: LoadedMesh) -> PlacedModel:
    """The user's adjustment on top of the budget fit's automatic placement (the search
    never undoes it: a model the user scales up may overflow); its curves are then
    sectioned again."""
    if adjust is None or adjust.is_identity:
        return placed
    matrix = adjust_matrix(adjust, placed.centre) @ placed.transform
    vertices = transform_vertices(np.asarray(loaded.mesh.vertices, dtype=np.float64), matrix)
    return replace(placed, vertices=vertices, transform=matrix, curves=None, fill=None)


def _adjusted(base: np.ndarray, adjust: Adjust | None, centre: np.ndarray) -> np.ndarray:
    """The user's adjustment (about ``centre``) after ``base``; ``base`` itself without one."""
    if adjust is None or adjust.is_identity:
        return base
    return adjust_matrix(adjust, centre) @ base


def edit_curves(
    curves: list[ChainCurve], edits: tuple[Edit, ...], settings: DisplaySettings
) -> list[ChainCurve]:
    """The curves with the user's shape edits applied (planner.display.edits).

    A chain whose curve the edits change keeps no region (its curve no longer bounds the
    sliced one); one a curve override replaced keeps none of its section's warnings
    either (they were about the section, not about the curve it now follows).
    """
    if not edits:
        return list(curves)
    xs = settings.chain_x()
    edited = apply_edits(
        [c.curve for c in curves],
        xs,
        edits,
        pitch=settings.pitch,
        min_u=float(settings.start_point[0]),
        min_v=-settings.height,
    )
    overrides = [e for e in edits if isinstance(e, CurveOverride)]
    out = []
    for c, x, points in zip(curves, xs, edited, strict=True):
        if np.array_equal(points, c.curve):
            out.append(c)  # unedited: the same object (the planner's memo knows it)
            continue
        replaced = any(e.applies_to(float(x), settings.pitch) for e in overrides)
        warnings = () if replaced else c.warnings
        out.append(ChainCurve(c.index, c.x, np.asarray(points, dtype=np.float64), warnings))
    return out


def source_info(
    loaded: LoadedMesh | None,
    transform,
    fill: FillMode | str,
    placed: PlacedModel | None = None,
) -> SourceInfo | None:
    """The plan's "source": the model's name, hash, placement and units (None without
    one); with ``placed``, also the up and front chosen and the fit (docs/plan-file.md)."""
    if loaded is None:
        return None
    extra = {
        "fill": FillMode.parse(fill).value,
        "units": loaded.units,
        "unit_scale": loaded.unit_scale,
        "units_from": loaded.units_from,
    }
    if loaded.ifc is not None:
        extra["ifc"] = loaded.ifc.to_source()
    if placed is not None and placed.orientation is not None:
        turn = placed.orientation
        extra.update(up=turn.up, up_from=turn.up_from, front=turn.front, front_from=turn.front_from)
    if placed is not None and placed.silhouette is not None:
        extra["silhouette_mm"] = placed.silhouette
    return SourceInfo(loaded.name, loaded.sha256, np.asarray(transform, dtype=float), extra)


def placed_curves(
    placed: PlacedModel,
    settings: DisplaySettings,
    fill: FillMode | str,
    progress: Progress | None = None,
) -> list[ChainCurve]:
    """The chain curves of a placed model: those the fit made, else sectioned now."""
    fill = FillMode.parse(fill)
    if placed.curves is not None and placed.fill == fill.value:
        return list(placed.curves)
    return chain_curves(placed.vertices, placed.faces, settings, fill=fill, progress=progress)


def plan_placed(
    placed: PlacedModel | None,
    curves: list[ChainCurve],
    settings: DisplaySettings,
    *,
    source: SourceInfo | None,
    progress: Progress | None = None,
    planner: str = DEFAULT_PLANNER,
) -> DisplayPlan:
    """Stage 4 for a placed model: ``plan_chains`` by ``planner``; the plan's ``fit`` then
    says how the model was scaled and what binds (planner.plan_figures.PlanFit, from the
    budget search's or the size fit's planner.display.fit.FitReport), and the plan carries
    its visible relief against the model's placed size (``with_relief``)."""
    plan = plan_chains(curves, settings, source=source, progress=progress, planner=planner)
    if placed is not None and source is not None and placed.fit_mode != "transform":
        report = placed.fit  # the budget fit's, made before any edit
        if report is None:
            counts = {c.index: c.curve_particles for c in plan.chains}
            n = settings.particles_per_chain
            report = size_report(placed.fit_mode, counts, n, placed.size_limit)
        plan = replace(plan, fit=report.plan_fit())
    return with_relief(plan, placed)


def with_relief(plan: DisplayPlan, placed: PlacedModel | None) -> DisplayPlan:
    """The plan with its visible relief (its ``relief``, planner.display.relief), and
    the low-relief warning among the display's warnings when a model (``placed``) shows
    less than two particle edges of relief."""
    model = None if placed is None else placed.model_size
    silhouette = placed_depth = None
    if placed is not None and placed.silhouette is not None:
        silhouette, placed_depth = placed.silhouette, float(np.ptp(placed.vertices[:, 1]))
    relief = plan_relief(plan, model, silhouette, placed_depth)
    if relief is None:
        return plan
    extra = plan.extra
    warning = relief_warning(relief)
    if warning is not None:
        extra = {**extra, "warnings": [*extra.get("warnings", []), warning]}
    return replace(plan, extra=extra, relief=relief)


class Stages:
    """Where ``plan_design`` takes a design's placed model (stage 1), its chain curves
    (stage 2) and the plan's source from: computed afresh here (the CLI). The app's
    pipeline (app/web/design/pipeline.py) overrides the first two with its caches;
    ``plan_display`` the first with a matrix it is given."""

    def placed_model(self, design: Design, progress: Progress | None = None) -> PlacedModel | None:
        """The design's model placed in the display frame; None without a model.
        ``progress``: told of the budget search's probes (it may raise to stop it)."""
        if design.model is None:
            return None
        return place_model(
            self.loaded(design),
            design.placement,
            design.settings,
            design.adjust,
            fill=design.fill,
            silhouette=design.silhouette,
            progress=progress,
        )

    def loaded(self, design: Design) -> LoadedMesh:
        """The design's model as ``placed_model`` places it (its units as loaded)."""
        return design.model.loaded

    def curves(
        self, design: Design, placed: PlacedModel | None, progress: Progress | None = None
    ) -> list[ChainCurve]:
        """Every chain's curve of ``placed`` (the design's placed model), before the
        design's edits; the straight wall curves without a model."""
        if placed is None:
            return wall_curves(design.settings)
        return placed_curves(placed, design.settings, design.fill, progress)

    def source(self, design: Design, placed: PlacedModel | None) -> SourceInfo | None:
        """What the plan records about the model (``source_info``); None without one."""
        if placed is None:
            return None
        return source_info(design.model.loaded, placed.transform, design.fill, placed)


#: The stages computed afresh, with no cache.
DIRECT = Stages()


def plan_design(
    design: Design,
    *,
    stages: Stages = DIRECT,
    progress: Progress | None = None,
    planner: str = DEFAULT_PLANNER,
) -> DisplayPlan:
    """The plan of a design: what the app shows and ``chainfold plan`` writes; the one
    composition of the stages (place, curves, edits, plan, relief).

    ``stages``: where the placed model, the curves and the source come from (``Stages``;
    the app passes its cached ones). ``progress`` (chain_plans.Progress) is told of every
    stage; raising from it stops the plan within one chain's work (a stale dry run).
    ``planner``: "strip" (default) or "paper" (planner.display.chain_plans.PLANNERS); it
    changes the walk only (the fit to the particle budget plans by the default).

    The design's silhouette depth is checked against the chains' reach here, before any
    stage: a cached placed model (made at another N) is no way around the check.
    """
    if design.silhouette is not None:
        settings = design.settings
        ranges.silhouette_depth(settings.particles_per_chain, settings.edge_length).check(
            design.silhouette
        )
    report(progress, 0.0, "placing the model")
    placed = stages.placed_model(design, progress)
    curves = stages.curves(design, placed, progress)
    curves = edit_curves(curves, design.edits, design.settings)
    source = stages.source(design, placed)
    return plan_placed(
        placed, curves, design.settings, source=source, progress=progress, planner=planner
    )


def plan_display(
    mesh,
    settings: DisplaySettings,
    *,
    transform=None,
    placement: Placement | None = None,
    fill: FillMode | str = FillMode.BRIDGE,
    curve_overrides: Mapping[int, np.ndarray] | None = None,
    progress: Progress | None = None,
    planner: str = DEFAULT_PLANNER,
    silhouette: float | None = None,
) -> DisplayPlan:
    """The display plan of a model: ``plan_design`` of the Design these make.

    Parameters
    ----------
    mesh : LoadedMesh or trimesh.Trimesh
        A LoadedMesh is placed by ``transform`` if given, else by ``placement``
        (default: automatic up and front, fit to the particle budget); a Trimesh is
        taken as already in the display frame (mm) unless ``transform`` is given, and
        its plan's source is named "mesh", with no hash and no units (it has no file).
    settings : DisplaySettings
    transform : (4, 4) float, optional
        File coordinates -> display mm, taken as it is (a plan's source transform places
        its model again exactly) and stored in the plan's "source".
    fill : "bridge", "relief" or "solid"
    curve_overrides : {chain index: (M, 2) float}, optional
        Curves that replace those chains' sliced ones: CurveOverride edits of the design
        (planner.display.edits), as an imported plan's curves are in the app.
    progress : callable(fraction 0..1, message), optional
    planner : "strip" (default: keeps features thinner than a particle) or "paper" (the
        seed paper's walk on every chain's curve); docs/planning.md
    silhouette : float, optional
        Plan the model's silhouette relief of this depth (mm) instead of the model
        (docs/planning.md "Silhouette relief").
    """
    fill = FillMode.parse(fill)
    if isinstance(mesh, LoadedMesh):
        loaded = mesh
    elif hasattr(mesh, "faces"):
        loaded = LoadedMesh(
            mesh,
            name="mesh",
            sha256="",
            format="",
            unit_scale=1.0,
            units="mm",
            units_from="given",
            default_up="+z",
            parts=1,
        )
        transform = np.eye(4) if transform is None else transform
    else:
        raise InputError("plan_display needs a LoadedMesh or a trimesh.Trimesh")
    stages = DIRECT
    if transform is not None:
        transform = np.asanyarray(transform, dtype=float)
        if transform.shape != (4, 4):
            raise InputError(f"transform must be a 4x4 matrix, got shape {transform.shape}")
        placement = Placement(transform=transform)
        stages = _GivenPlacement(bare=loaded is not mesh)
    edits = []
    xs = settings.chain_x()
    for j, points in (curve_overrides or {}).items():
        if not 0 <= j < settings.chains:
            raise InputError(
                f"curve override for chain {j}: there are chains 0..{settings.chains - 1}"
            )
        edits.append(CurveOverride(float(xs[j]), points))
    design = Design(
        Model(loaded, b""),
        placement or Placement(),
        settings=settings,
        fill=fill.value,
        edits=tuple(edits),
        silhouette=silhouette,
    )
    return plan_design(design, stages=stages, progress=progress, planner=planner)


class _GivenPlacement(Stages):
    """Stage 1 by the design's placement matrix taken from file coordinates (not from the
    model in mm, as ``place_model`` takes it): ``plan_display``'s ``transform``. ``bare``:
    the model is a Trimesh with no file, and the plan's source says only its fill."""

    def __init__(self, bare: bool) -> None:
        self.bare = bare

    def loaded(self, design: Design) -> LoadedMesh:
        return replace(design.model.loaded, unit_scale=1.0)  # the matrix takes file units

    def source(self, design: Design, placed: PlacedModel | None) -> SourceInfo | None:
        if not self.bare:
            return super().source(design, placed)
        extra = {"fill": FillMode.parse(design.fill).value}
        if placed.silhouette is not None:
            extra["silhouette_mm"] = placed.silhouette
        return SourceInfo("mesh", "", placed.transform, extra)
