"""Design -> plan for the app: ``plan_design`` (planner.display.stages) with cached stages.

The pipeline is the ``Stages`` that ``plan_design`` takes the placed model and the chain
curves from, so the app plans by the one composition the CLI uses. The placed model is
cached per (model, placement, adjustment, geometric settings, silhouette depth) and the
chain curves per (the same, fill), so a brush stroke or a change of particles per chain
neither places nor sections the mesh again. The fit to the particle budget
(docs/frames.md "Fit") places by the plans, so with it N and the fill join the
placed model's key, and its curves come with the placed model. The caches keep the
entries of the last two models only, so an old upload's mesh is not held here. Each stage
is timed for the summary and the app benchmark ("place", "curves"; "plan": the rest, the
edits included). The fold-time analysis runs separately, after the plan is shown.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict

from chainfold.app.web.design.session import PlanResult
from chainfold.planner.display.chain_plans import DEFAULT_PLANNER, ChainCurve, Progress
from chainfold.planner.display.design import Design
from chainfold.planner.display.stages import PlacedModel, Stages, placed_curves, plan_design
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


class MeshPipeline(Stages):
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

    def placed_model(self, design: Design, progress: Progress | None = None) -> PlacedModel | None:
        """The model placed in the display frame (placement, then the user's adjustment);
        ``progress`` is told of the budget search's probes (it may raise to stop it)."""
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
        return self._cached(self._placed, key, lambda: Stages.placed_model(self, design, progress))

    def curves(
        self,
        design: Design,
        placed: PlacedModel | None = None,
        progress: Progress | None = None,
    ) -> list[ChainCurve]:
        """Every chain's curve (with its warnings) from the placed model (``placed``, else
        the cached one), before the edits; wall lines without a model."""
        settings = design.settings
        if placed is None:
            placed = self.placed_model(design)
        if placed is None:
            return Stages.curves(self, design, None)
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
        return self._cached(
            self._curves, key, lambda: placed_curves(placed, settings, design.fill, progress)
        )

    def analyse(self, plan: DisplayPlan) -> Analysis:
        """The fold schedule, time and forces of a plan under this pipeline's profile."""
        return analyze_plan(plan, self._profile)

    def compute(self, design: Design, progress: Progress | None = None) -> PlanResult:
        """Plan ``design`` by ``plan_design`` on this pipeline's cached stages, each timed.

        ``progress(fraction 0..1, stage)`` is told how far it is (the planner's stages)."""
        timed = _Timed(self)
        start = time.perf_counter()
        plan = plan_design(design, stages=timed, progress=progress, planner=self._planner)
        total = time.perf_counter() - start
        timings = {**timed.seconds, "plan": total - sum(timed.seconds.values())}
        return PlanResult(
            design=design,
            plan=plan,
            placed=timed.placed,
            curves=tuple(c.curve for c in plan.chains),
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


class _Timed(Stages):
    """A pipeline's stages for one ``compute``: the time each took, and the placed model."""

    def __init__(self, pipeline: MeshPipeline) -> None:
        self.pipeline = pipeline
        self.seconds = {"place": 0.0, "curves": 0.0}
        self.placed: PlacedModel | None = None

    def placed_model(self, design: Design, progress=None) -> PlacedModel | None:
        start = time.perf_counter()
        self.placed = self.pipeline.placed_model(design, progress)
        self.seconds["place"] += time.perf_counter() - start
        return self.placed

    def curves(self, design, placed, progress=None) -> list[ChainCurve]:
        start = time.perf_counter()
        curves = self.pipeline.curves(design, placed, progress)
        self.seconds["curves"] += time.perf_counter() - start
        return curves

    def source(self, design, placed):
        return self.pipeline.source(design, placed)
