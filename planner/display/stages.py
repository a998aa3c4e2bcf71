"""A display plan from a model, in public stages that the CLI and the app share.

1. ``place_model``: the model placed in the display frame (automatic placement, then
   the user's adjustment) -> PlacedModel; with fit "budget" at the largest scale
   whose plans fit every chain's N particles (planner.display.fit), the placed model
   then carrying the curves the search made at that scale;
2. ``chain_curves``: the placed mesh sectioned by every chain plane and each section
   turned into the chain's curve (docs/frames.md "From a section to a chain curve");
   ``wall_curves`` without a model;
3. ``edit_curves``: the user's shape edits applied to those curves;
4. ``plan_chains`` (planner.display.chain_plans): every chain planned, then its visible
   relief measured (planner.display.relief; a warning when a model shows nothing);
5. ``source_info``: what the plan records about the model.

A silhouette depth (``place_model(silhouette=...)``) plans the model's outline raised off
the wall instead of the model (planner.display.silhouette; docs/planning.md "Silhouette
relief"): built in the display frame after the turn, at the fit to width and height, then
placed and fitted like a model.

``plan_design`` and ``plan_display`` are their composition; the app's pipeline is a
cache around the same stages (app/web/design/pipeline.py).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import trimesh
from shapely.geometry import box

from chainfold.planner import limits, ranges
from chainfold.planner import tolerances as tol
from chainfold.planner.display.adjust import Adjust, adjust_matrix
from chainfold.planner.display.chain_plans import (
    CURVES_END,
    DEFAULT_PLANNER,
    SLICE_END,
    ChainCurve,
    Progress,
    curve_particle_counts,
    plan_chains,
    report,
)
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import Edit, apply_edits
from chainfold.planner.display.face_spans import FaceSpans
from chainfold.planner.display.fit import FitReport, fit_to_budget, size_report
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
from chainfold.planner.display.regions import FillMode, chain_curve
from chainfold.planner.display.relief import plan_relief, relief_warning
from chainfold.planner.display.silhouette import outline, raised, raised_frame
from chainfold.planner.display.slicing import bounding_diagonal, section_segments
from chainfold.planner.errors import InputError
from chainfold.planner.files.meshes import LoadedMesh
from chainfold.planner.notices import Notice
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings, SourceInfo

__all__ = [
    "PlacedModel",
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
    (None until planned; the budget fit sets it). curves / plan: the chain curves
    (for ``fill``) and the plan the budget search made at this placement, reused by
    the later stages when nothing changed in between. silhouette: the depth (mm) when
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
        extent = np.ptp(self.vertices, axis=0) if len(self.vertices) else np.zeros(3)
        return tuple(float(v) for v in extent)


def place_model(
    loaded: LoadedMesh,
    placement: Placement,
    settings: DisplaySettings,
    adjust: Adjust | None = None,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    relative_scale: float | None = None,
    silhouette: float | None = None,
) -> PlacedModel:
    """The model placed by ``placement`` (up, front, fit), then moved by ``adjust``.

    Fit "budget" searches the scale on the plans of ``fill``'s curves (planner.display.
    fit) by plan_chains' default planner, whatever planner the plan is then made with,
    so that ``--planner paper`` changes the walk and nothing else, the placement
    included; unless ``relative_scale`` (times the fit to width and height) is given.
    ``silhouette`` (mm, None: off): place the model's silhouette relief of that depth
    instead (``_silhouette_placed``).
    """
    if silhouette is not None:
        ranges.silhouette_depth(settings.particles_per_chain, settings.edge_length).check(
            silhouette
        )
        return _silhouette_placed(
            loaded, placement, settings, adjust, FillMode.parse(fill), relative_scale, silhouette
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
        return _budget_placed(loaded, original, placement, turn, settings, adjust, fill)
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


def _budget_placed(loaded, original, placement, turn, settings, adjust, fill) -> PlacedModel:
    """The budget fit (``_BudgetSearch``) of the automatic placement, then the user's
    ``adjust`` on top; for a model with no clear front, the other sides as good by their
    area are tried when the chosen one overflows even at the smallest scale, and the
    first that fits is taken (docs/frames.md "Fit")."""
    frame = placement_frame(loaded, placement)
    first = _BudgetSearch(loaded, placement, frame, settings, fill)
    placed = first.run()
    if placed.fit.fits:
        return _with_adjust(replace(placed, orientation=turn), adjust, loaded)
    best = (placed, turn, first)
    for front in front_alternatives(loaded, original, turn):
        other = replace(placement, front=front)
        frame = placement_frame(loaded, other)
        search = _BudgetSearch(loaded, other, frame, settings, fill)
        search.shift = 0.0
        if search.overflows(tol.FIT_MIN_FILL):
            continue  # this side overflows at half size too
        trial = search.run(shifts=(0.0,))
        if trial.fit.fits:
            why = f"{turn.front_from}; turned to {front}, the first side as large that fits"
            best = (trial, replace(turn, front=front, front_from=why), search)
            break
    placed, turn, search = best
    if not placed.fit.fits and fill is not FillMode.RELIEF:
        placed = search.run_seen(placed.fit.shift_mm)
    return _with_adjust(replace(placed, orientation=turn), adjust, loaded)


def _silhouette_placed(loaded, placement, settings, adjust, fill, relative_scale, depth):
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
        move = _adjusted(np.eye(4), adjust, centre)
        transform = move @ base
        return PlacedModel(
            transform_vertices(vertices, move),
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
        search = _BudgetSearch(relief, placement, at, settings, fill)
        placed = search.run()
        if not placed.fit.fits and fill is not FillMode.RELIEF:
            placed = search.run_seen(placed.fit.shift_mm)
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


class _BudgetSearch:
    """The fit to the particle budget on one model (planner.display.fit).

    Every chain is sectioned and planned at most once per (shift, scale): its curve and
    K_j are kept (``known``), so the search's confirmation on every chain plans only the
    chains its probes did not, and a later probe at a scale already seen plans nothing.
    A probe of a few chains sections only the faces that reach their planes (the
    display x of a vertex is s * xi + t(s), with xi fixed by the turn, so each face's
    span of xi is found once), of the model placed whole at that scale: the section's
    tolerance and the gap that counts as closed are the whole model's, so a chain's
    curve is exactly the one a section of the whole mesh gives (tests/mesh/
    test_fit_speed.py). When even the smallest scale overflows with the model centred,
    the search runs again with the model shifted across by a fraction of the pitch (a
    plane through a vase's axis or a roof's ridge is its costliest section;
    docs/frames.md "Fit").
    """

    def __init__(self, loaded, placement, frame, settings, fill) -> None:
        self.loaded, self.placement, self.frame = loaded, placement, frame
        self.settings, self.fill = settings, fill
        self.vertices = np.asarray(loaded.mesh.vertices, dtype=np.float64)
        self.faces = np.asarray(loaded.mesh.faces)
        self.xs = settings.chain_x()
        #: {(shift, scale): {chain: (its curve, K_j)}} of every chain planned so far
        self.known: dict[tuple[float, float], dict[int, tuple[ChainCurve, int]]] = {}
        self._spans: tuple[FaceSpans, float] | None = None
        self._last: tuple[tuple[float, float], np.ndarray] | None = None
        self._extremes: np.ndarray | None = None  # rows of the vertices' extreme coordinates
        self.shift = 0.0  # mm along display X, after everything else
        #: plan chains whose full outline overflows on their seen region (``run_seen``)
        self.seen = False
        self.seen_known: dict[tuple[float, float], dict[int, tuple[ChainCurve, int]]] = {}

    def spans(self) -> tuple[FaceSpans, float]:
        """Each face's span of xi (the display x at scale 1 less its shift), and the
        model's size at scale 1; once."""
        if self._spans is None:
            matrix = self._matrix(1.0)
            vertices = self._vertices(1.0)  # the probe at the size fit places it so too
            xi = vertices[:, 0] - matrix[0, 3]
            a, b, c = (xi[self.faces[:, k]] for k in range(3))  # column by column: a
            low = np.minimum(np.minimum(a, b), c)  # reduction over a length-3 axis is slow
            high = np.maximum(np.maximum(a, b), c)
            self._spans = (FaceSpans(low, high), bounding_diagonal(vertices))
        return self._spans

    def _matrix(self, scale: float) -> np.ndarray:
        matrix = self.frame.matrix(self.placement, self.settings, scale).copy()
        matrix[0, 3] += self.shift
        return matrix

    def _vertices(self, scale: float) -> np.ndarray:
        """(n, 3): the whole model placed at ``scale`` (the last one kept: a search's
        probes at one scale come one after the other)."""
        key = (self.shift, scale)
        if self._last is None or self._last[0] != key:
            self._last = (key, transform_vertices(self.vertices, self._matrix(scale)))
        return self._last[1]

    def placed(self, scale: float) -> PlacedModel:
        matrix = self._matrix(scale)
        return PlacedModel(
            self._vertices(scale),
            self.faces,
            matrix,
            self.frame.centre(matrix),
            None,
            "budget",
            self.frame.size_limit(self.settings),
        )

    def probe(self, scale: float, chains: Sequence[int] | None, stop: bool) -> dict[int, int]:
        """{chain: K_j} at ``scale`` for ``chains`` in that order (all for None), up to the
        first that overflows when ``stop`` (planner.display.fit.Probe)."""
        n = self.settings.particles_per_chain
        known = self.known.setdefault((self.shift, scale), {})
        order = range(len(self.xs)) if chains is None else [int(j) for j in chains]
        fresh = self._curves(scale, [j for j in order if j not in known])
        counts = {}
        for j in order:
            if j not in known:
                curve = next(fresh)
                known[j] = (curve, self._count(curve))
            counts[j] = known[j][1]
            if self.seen and counts[j] > n:
                counts[j] = min(counts[j], self._seen_curve(scale, j)[1])
            if stop and counts[j] > n:
                break
        return counts

    def _seen_curve(self, scale: float, j: int) -> tuple[ChainCurve, int]:
        """Chain j's curve on its seen region at ``scale`` (fill relief: the section with
        everything between it and the wall filled, which looks the same from the front)
        and its K_j; it keeps the true section for the fidelity figures."""
        known = self.seen_known.setdefault((self.shift, scale), {})
        if j not in known:
            full, k_full = self.known[(self.shift, scale)][j]
            relief = next(self._curves(scale, [j], FillMode.RELIEF))
            note = Notice(
                "seen_region",
                "chain {chain}: planned on its seen region (its section with everything "
                "behind it filled): its full outline needs {k} of {n} particles",
                chain=j,
                k=k_full,
                n=self.settings.particles_per_chain,
            )
            curve = replace(relief, warnings=(*relief.warnings, note), section=full.curve)
            known[j] = (curve, self._count(curve))
        return known[j]

    def _chosen(self, scale: float, j: int) -> ChainCurve:
        """Chain j's curve at ``scale`` as the plan takes it: its full outline, or its seen
        region when the outline overflows and that costs fewer particles."""
        full, k = self.known[(self.shift, scale)][j]
        if self.seen and k > self.settings.particles_per_chain:
            seen, k_seen = self._seen_curve(scale, j)
            if k_seen < k:
                return seen
        return full

    def run_seen(self, shift: float) -> PlacedModel:
        """The budget fit once more at ``shift``, each chain whose full outline overflows
        planned on its seen region (docs/frames.md "Fit"); down to FIT_MIN_FILL, and only
        when even that overflows down to FIT_SEEN_MIN_FILL (kept only if every chain fits
        there: a smaller model that still overflows is no better)."""
        self.seen, self.shift = True, shift
        wall = self._count(wall_curves(self.settings)[0])
        n = self.settings.particles_per_chain
        best = None
        # smaller than half size only when that helps: not when the wall alone overflows
        floors = (tol.FIT_MIN_FILL,) if wall > n else (tol.FIT_MIN_FILL, tol.FIT_SEEN_MIN_FILL)
        for floor in floors:
            scale, _, report = fit_to_budget(
                self.probe,
                n,
                xs=self.xs - shift,
                size_counts=self.probe(1.0, None, False),
                wall_particles=wall,
                size_limit=self.frame.size_limit(self.settings),
                floor=floor,
            )
            if best is None or report.fits:
                best = (scale, report, floor)
            if report.fits:
                break
        scale, report, floor = best
        curves = tuple(self._chosen(scale, j) for j in range(len(self.xs)))
        seen = tuple(c.index for c in curves if c.section is not None)
        report = replace(report, shift_mm=shift, seen_chains=seen, seen_floor=floor)
        return replace(self.placed(scale), fit=report, curves=curves, fill=self.fill.value)

    def overflows(self, scale: float) -> bool:
        """Whether some chain overflows at ``scale``: the chains are planned likeliest
        first (by their K_j at this scale with another shift, else from the middle out:
        a plane through a vase's axis costs most), up to the first that overflows."""
        seen: dict[int, int] = {}
        for (_, other), known in self.known.items():
            if other == scale:
                seen.update({j: k for j, (_, k) in known.items()})
        middle = (len(self.xs) - 1) / 2
        order = sorted(range(len(self.xs)), key=lambda j: (-seen.get(j, 0), abs(j - middle), j))
        n = self.settings.particles_per_chain
        return max(self.probe(scale, order, True).values()) > n

    def _curves(
        self, scale: float, chains: list[int], fill: FillMode | None = None
    ) -> Iterator[ChainCurve]:
        """The curves of ``chains`` at ``scale`` (by ``fill``, default the search's), one at a
        time, exactly as a section of the whole model placed at that scale gives them
        (``_part``)."""
        if not chains:
            return iter(())
        part = self._part(scale, chains) if len(chains) < len(self.xs) else None
        if part is None:
            vertices, faces, size = self._vertices(scale), self.faces, None
        else:
            vertices, faces, size = part
        return iter_chain_curves(
            vertices, faces, self.settings, fill=fill or self.fill, chains=chains, model_size=size
        )

    def _part(self, scale: float, chains: list[int]):
        """(vertices, faces, the whole model's size) of the faces that reach the planes of
        ``chains`` at ``scale``, or None (the whole model is placed then).

        Exact when the turn is axis-aligned (one nonzero per row and column, as every
        automatic placement is): each placed coordinate is then one rounded product
        plus a shift, the same for a vertex placed alone as in the whole model, and the
        rounding is monotonic, so the model's extreme vertices placed give its bounding
        box, hence the section's tolerance and the gap that counts as closed."""
        matrix = self._matrix(scale)
        nonzero = matrix[:3, :3] != 0
        if np.any(nonzero.sum(axis=0) > 1) or np.any(nonzero.sum(axis=1) > 1):
            return None
        spans, size = self.spans()
        planes = (self.xs[chains] - matrix[0, 3]) / scale  # in xi: x = s * xi + t
        # a face reaches a plane within the section's tolerance (SECTION_ON_PLANE of the
        # model's size, the same in xi at every scale); twice it here, to spare the
        # rounding of s * xi + t
        margin = 2 * tol.SECTION_ON_PLANE * max(size, 1.0) / min(scale, 1.0)
        near = spans.reaching(planes, margin)
        used, inverse = np.unique(self.faces[near], return_inverse=True)
        if self._extremes is None:
            ends = np.concatenate([self.vertices.argmin(axis=0), self.vertices.argmax(axis=0)])
            self._extremes = np.unique(ends)
        whole = bounding_diagonal(transform_vertices(self.vertices[self._extremes], matrix))
        part = transform_vertices(self.vertices[used], matrix)
        return part, inverse.reshape(-1, 3), whole

    def _count(self, curve: ChainCurve) -> int:
        return curve_particle_counts([curve], self.settings, DEFAULT_PLANNER)[0]

    def run(self, shifts: Sequence[float] | None = None) -> PlacedModel:
        """The search for each shift in turn (default: centred, then moved by half and a
        quarter of the pitch) until one fits; after the first, a shift whose smallest
        scale overflows is passed over on one plan at that scale."""
        wall = self._count(wall_curves(self.settings)[0])
        n = self.settings.particles_per_chain
        pitch = self.settings.pitch
        if shifts is None:
            shifts = (0.0, pitch / 2, pitch / 4, -pitch / 4)
        best = None
        for k, shift in enumerate(shifts):
            self.shift = shift
            if k > 0 and self.overflows(tol.FIT_MIN_FILL):
                continue
            size_counts = self.probe(1.0, None, False)
            scale, _, report = fit_to_budget(
                self.probe,
                n,
                xs=self.xs - shift,
                size_counts=size_counts,
                wall_particles=wall,
                size_limit=self.frame.size_limit(self.settings),
            )
            rank = (report.fits, scale, -report.worst_particles)
            if best is None or rank > best[0]:
                best = (rank, shift, scale, replace(report, shift_mm=shift))
            if report.fits:
                break
        _, shift, scale, report = best
        self.shift = shift
        known = self.known[(shift, scale)]
        curves = tuple(known[j][0] for j in range(len(self.xs)))
        return replace(self.placed(scale), fit=report, curves=curves, fill=self.fill.value)


def chain_curves(
    vertices,
    faces,
    settings: DisplaySettings,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    progress: Progress | None = None,
) -> list[ChainCurve]:
    """Every chain's curve from a mesh in the display frame.

    vertices : (n, 3) float in display mm; faces : (m, 3) int.
    """
    return list(iter_chain_curves(vertices, faces, settings, fill=fill, progress=progress))


def iter_chain_curves(
    vertices,
    faces,
    settings: DisplaySettings,
    *,
    fill: FillMode | str = FillMode.BRIDGE,
    chains: Sequence[int] | None = None,
    model_size: float | None = None,
    progress: Progress | None = None,
) -> Iterator[ChainCurve]:
    """The curves of ``chains`` (all for None), in that order, one at a time: the planes
    are sectioned together up front, each region is built when it is asked for.

    ``model_size`` (the diagonal of the whole model's bounding box, mm, which sets the
    section's tolerance and the gap that counts as closed) is needed when the mesh given
    is a part of the model: the curves are then the whole model's.
    """
    fill = FillMode.parse(fill)
    vertices = np.asanyarray(vertices, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        extent = float(np.abs(vertices).max(initial=0.0))
    limits.COORDINATE.check(  # docs/limits.md: a placement by 1e300 overflows on the way
        extent if np.isfinite(extent) else np.inf, "the placed model", verb="reaches"
    )
    xs = settings.chain_x()
    order = list(range(len(xs))) if chains is None else [int(j) for j in chains]
    report(progress, 0.0, "slicing")
    size = bounding_diagonal(vertices) if model_size is None else model_size
    sections = section_segments(vertices, faces, xs[order], size=size)
    gap = tol.SECTION_GAP * size
    for n, (j, segments) in enumerate(zip(order, sections, strict=True)):
        report(progress, SLICE_END + (CURVES_END - SLICE_END) * n / len(order), "chain curves")
        curve, warnings, region = chain_curve(segments, settings, gap=gap, fill=fill, chain_index=j)
        yield ChainCurve(j, float(xs[j]), curve, warnings, region)


def wall_curves(settings: DisplaySettings) -> list[ChainCurve]:
    """The straight wall curve S0 -> (s + l/2, -H) of every chain (a display without a model)."""
    u = settings.start_point[0]
    xs = settings.chain_x()
    # the region of an empty section: the wall band alone (docs/frames.md)
    band = box(min(0.0, u) - settings.edge_length, -settings.height, u, 0.0)
    return [
        ChainCurve(j, float(x), np.array([[u, 0.0], [u, -settings.height]]), (), band)
        for j, x in enumerate(xs)
    ]


def edit_curves(
    curves: list[ChainCurve], edits: tuple[Edit, ...], settings: DisplaySettings
) -> list[ChainCurve]:
    """The curves with the user's shape edits applied (planner.display.edits)."""
    if not edits:
        return list(curves)
    edited = apply_edits(
        [c.curve for c in curves],
        settings.chain_x(),
        edits,
        pitch=settings.pitch,
        min_u=float(settings.start_point[0]),
        min_v=-settings.height,
    )
    # an unedited chain stays the same object (the planner's memo knows it); an edited
    # curve no longer bounds the sliced region: it keeps none
    return [
        c
        if np.array_equal(points, c.curve)
        else ChainCurve(c.index, c.x, np.asarray(points, dtype=np.float64), c.warnings)
        for c, points in zip(curves, edited, strict=True)
    ]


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
    placed: PlacedModel, settings: DisplaySettings, fill: FillMode | str
) -> list[ChainCurve]:
    """The chain curves of a placed model: those the fit made, else sectioned now."""
    fill = FillMode.parse(fill)
    if placed.curves is not None and placed.fill == fill.value:
        return list(placed.curves)
    return chain_curves(placed.vertices, placed.faces, settings, fill=fill)


def plan_placed(
    placed: PlacedModel | None,
    curves: list[ChainCurve],
    settings: DisplaySettings,
    *,
    source: SourceInfo | None,
    edited: bool,
    progress: Progress | None = None,
    planner: str = DEFAULT_PLANNER,
) -> DisplayPlan:
    """Stage 4 for a placed model: ``plan_chains`` by ``planner``; the source then says how
    the model was scaled and what binds (the plan's ``fit``, planner.display.fit.FitReport),
    and the plan carries its visible relief against the model's placed size (``with_relief``)."""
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


def plan_design(
    design: Design, *, progress: Progress | None = None, planner: str = DEFAULT_PLANNER
) -> DisplayPlan:
    """The plan of a design: what the app shows and ``chainfold plan PROJECT`` writes.

    ``planner``: "strip" (default) or "paper" (planner.display.chain_plans.PLANNERS); it
    changes the walk only (the fit to the particle budget plans by the default).
    """
    settings = design.settings
    placed = None
    if design.model is None:
        curves = wall_curves(settings)
        source = None
    else:
        loaded = design.model.loaded
        placed = place_model(
            loaded,
            design.placement,
            settings,
            design.adjust,
            fill=design.fill,
            silhouette=design.silhouette,
        )
        curves = placed_curves(placed, settings, design.fill)
        source = source_info(loaded, placed.transform, design.fill, placed)
    curves = edit_curves(curves, design.edits, settings)
    return plan_placed(
        placed,
        curves,
        settings,
        source=source,
        edited=bool(design.edits),
        progress=progress,
        planner=planner,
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
    """The display plan of a model.

    Parameters
    ----------
    mesh : LoadedMesh or trimesh.Trimesh
        A LoadedMesh is placed by ``transform`` if given, else by ``placement``
        (default: automatic up and front, fit to the particle budget); a Trimesh is
        taken as already in the display frame (mm) unless ``transform`` is given.
    settings : DisplaySettings
    transform : (4, 4) float, optional
        File coordinates -> display mm, stored in the plan's "source".
    fill : "bridge", "relief" or "solid"
    curve_overrides : {chain index: (M, 2) float}, optional
        Curves that replace the sliced ones for those chains.
    progress : callable(fraction 0..1, message), optional
    planner : "strip" (default: keeps features thinner than a particle) or "paper" (the
        seed paper's walk on every chain's curve); docs/planning.md
    silhouette : float, optional
        Plan the model's silhouette relief of this depth (mm) instead of the model
        (docs/planning.md "Silhouette relief").
    """
    fill = FillMode.parse(fill)
    loaded = mesh if isinstance(mesh, LoadedMesh) else None
    trimesh_mesh = mesh.mesh if loaded is not None else mesh
    if not hasattr(trimesh_mesh, "faces"):
        raise InputError("plan_display needs a LoadedMesh or a trimesh.Trimesh")
    if transform is None and loaded is not None:
        placed = place_model(
            loaded, placement or Placement(), settings, fill=fill, silhouette=silhouette
        )
        transform = placed.transform
        curves = placed_curves(placed, settings, fill)
    else:
        transform = np.eye(4) if transform is None else np.asanyarray(transform, dtype=float)
        if transform.shape != (4, 4):
            raise InputError(f"transform must be a 4x4 matrix, got shape {transform.shape}")
        placed = _given_placed(trimesh_mesh, transform, settings, silhouette)
        curves = chain_curves(placed.vertices, placed.faces, settings, fill=fill, progress=progress)
    for j, points in (curve_overrides or {}).items():
        if not 0 <= j < settings.chains:
            raise InputError(
                f"curve override for chain {j}: there are chains 0..{settings.chains - 1}"
            )
        curves[j] = ChainCurve(j, curves[j].x, np.asarray(points, dtype=np.float64), ())
    if loaded is not None:
        source = source_info(loaded, transform, fill, placed)
    else:
        source = SourceInfo("mesh", "", transform, {"fill": fill.value})
        if silhouette is not None:
            source.extra["silhouette_mm"] = float(silhouette)
    return plan_placed(
        placed,
        curves,
        settings,
        source=source,
        edited=bool(curve_overrides),
        progress=progress,
        planner=planner,
    )


def _given_placed(mesh, transform: np.ndarray, settings: DisplaySettings, silhouette):
    """A mesh placed by exactly ``transform`` (file units -> display mm), or its silhouette
    relief of depth ``silhouette`` mm raised off the wall where it lies."""
    file_vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces)
    vertices = transform_vertices(file_vertices, transform)
    model_mm = None
    if silhouette is not None:
        ranges.silhouette_depth(settings.particles_per_chain, settings.edge_length).check(
            silhouette
        )
        model_mm = tuple(float(v) for v in np.ptp(vertices, axis=0)) if len(vertices) else None
        vertices, faces = raised(outline(vertices, faces), silhouette)
        silhouette = float(silhouette)
    centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2 if len(vertices) else np.zeros(3)
    return PlacedModel(
        vertices,
        faces,
        transform,
        centre,
        fit_mode="transform",
        silhouette=silhouette,
        model_mm=model_mm,
    )
