"""Design -> plan for the app: the planner's stages (planner.display.stages) with caches.

The placed model is cached per (model, placement, adjustment, geometric settings) and
the chain curves per (the same, fill), so a brush stroke or a change of particles per
chain neither places nor sections the mesh again. The fit to the particle budget
(docs/frames.md "Fit") places by the plans, so with it N and the fill join the
placed model's key, and its curves come with the placed model. The caches keep the
entries of the last two models only, so an old upload's mesh is not held here. Each stage
is timed for the summary and the app benchmark. The fold-time analysis runs separately,
after the plan is shown.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict

from chainfold.app.web.design.session import PlanResult
from chainfold.planner.display.chain_plans import DEFAULT_PLANNER, ChainCurve, Progress, report
from chainfold.planner.display.design import Design
from chainfold.planner.display.stages import (
    PlacedModel,
    edit_curves,
    place_model,
    placed_curves,
    plan_placed,
    source_info,
    wall_curves,
)
from chainfold.planner.mechanics.analysis import Analysis, analyze_plan
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = ["MeshPipeline"]


def _geometry_key(settings: DisplaySettings) -> tuple:
    """The settings a chain curve depends on (not N, not the particle mass)."""
    return (
        settings.chains,
        settings.pitch,
        settings.edge_length,
        settings.height,
        settings.bracket_standoff,
    )


class MeshPipeline:
    """Plans designs; ``compute(design) -> PlanResult`` is what the re-planner runs."""

    def __init__(
        self,
        profile: HardwareProfile | None = None,
        cache_size: int = 8,
        planner: str = DEFAULT_PLANNER,
    ) -> None:
        self._profile = profile or HardwareProfile()
        self._planner = planner
        self._lock = threading.Lock()
        self._curves: OrderedDict = OrderedDict()
        self._placed: OrderedDict = OrderedDict()
        self._cache_size = cache_size

    @property
    def profile(self) -> HardwareProfile:
        """The hardware profile every plan is analysed with (docs/mechanics.md)."""
        return self._profile

    def placed_model(self, design: Design) -> PlacedModel | None:
        """The model placed in the display frame (placement, then the user's adjustment)."""
        if design.model is None:
            return None
        # Model and Placement compare (and hash) by identity; the key keeps them alive.
        key = (
            design.model,
            design.placement,
            design.adjust,
            _geometry_key(design.settings),
            design.silhouette,
        )
        if design.placement.fit == "budget":
            key += (design.settings.particles_per_chain, design.fill)
        return self._cached(
            self._placed,
            key,
            lambda: place_model(
                design.model.loaded,
                design.placement,
                design.settings,
                design.adjust,
                fill=design.fill,
                silhouette=design.silhouette,
            ),
        )

    def curves(self, design: Design) -> list[ChainCurve]:
        """Every chain's curve (with its warnings) from the placed model; wall lines without one."""
        settings = design.settings
        placed = self.placed_model(design)
        if placed is None:
            return wall_curves(settings)
        key = (
            design.model,
            design.placement,
            design.adjust,
            _geometry_key(settings),
            design.fill,
            design.silhouette,
        )
        if design.placement.fit == "budget":
            key += (settings.particles_per_chain,)
        return self._cached(self._curves, key, lambda: placed_curves(placed, settings, design.fill))

    def analyse(self, plan: DisplayPlan) -> Analysis:
        """The fold schedule, time and forces of a plan under this pipeline's profile."""
        return analyze_plan(plan, self._profile)

    def compute(self, design: Design, progress: Progress | None = None) -> PlanResult:
        """Place, section, edit and plan ``design``, each stage timed.

        ``progress(fraction 0..1, stage)`` is told how far it is (the planner's stages)."""
        t0 = time.perf_counter()
        report(progress, 0.0, "placing the model")
        placed = self.placed_model(design)
        t1 = time.perf_counter()
        curves = edit_curves(self.curves(design), design.edits, design.settings)
        t2 = time.perf_counter()
        source = None
        if placed is not None:
            source = source_info(design.model.loaded, placed.transform, design.fill, placed)
        plan = plan_placed(
            placed,
            curves,
            design.settings,
            source=source,
            edited=bool(design.edits),
            progress=progress,
            planner=self._planner,
        )
        t3 = time.perf_counter()
        timings = {"place": t1 - t0, "curves": t2 - t1, "plan": t3 - t2}
        return PlanResult(
            design=design,
            plan=plan,
            placed=placed,
            curves=tuple(c.curve for c in curves),
            timings_ms={k: v * 1000 for k, v in timings.items()},
        )

    def _cached(self, cache: OrderedDict, key, make):
        with self._lock:
            hit = cache.get(key)
        if hit is not None:
            return hit
        value = make()
        with self._lock:
            cache[key] = value
            cache.move_to_end(key)
            while len(cache) > self._cache_size:
                cache.popitem(last=False)
            _forget_models_but_newest(cache, MODELS_KEPT)
        return value


#: The models whose placements and curves the caches keep: the one planned last and the
#: one before (Undo across a model load finds it placed); an older model's entries go,
#: so its mesh is freed once the undo history lets go of it too.
MODELS_KEPT = 2


def _forget_models_but_newest(cache: OrderedDict, kept: int) -> None:
    """Drop the entries (oldest first in ``cache``) of all but the ``kept`` models used
    last; an entry's key starts with its design's model."""
    newest: list = []
    for key in reversed(cache):
        if key[0] not in newest:
            newest.append(key[0])
    for key in [k for k in cache if k[0] not in newest[:kept]]:
        del cache[key]
