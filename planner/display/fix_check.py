"""Checked fixes: a suggested change is offered only when a dry run shows that it helps.

The app words each kind of warning with the setting that changes it
(app/web/panels/guidance.py). A change that sounds right can make the display worse:
more particles per chain remove an overflow, but under the fit to the particle budget
they also let the model grow, and a shorter edge halves what each chain can reach. So
each kind of warning that names a setting gets concrete candidate changes (``Candidate``,
a Design -> Design function, e.g. "Raise Particles per chain to 175"), each is planned in
a dry run (``plan_fn``: planner.display.stages.plan_design, or the app pipeline's
compute), and one is offered only when its plan is *better* than the current one.

Better (``judge``), in this order:

1. fewer problems of the kind it fixes: overflowing chains for an overflow, otherwise
   the notices of that kind (chains for a per-chain kind);
2. no more overflowing chains than before (a fix of another kind never breaks the fit);
3. the front-profile miss a viewer sees (summary FIGURES "front_miss_mm", the worst over
   every chain) not much worse: at most ``before + max(FRONT_SLACK * before, one edge
   length l)``;
4. the display not flattened: its visible relief (how far it stands out beyond a
   straight chain, planner.display.relief) at least ``before - max(FRONT_SLACK *
   before, l)``. The front miss is measured against the model as the change places it,
   so a shallower or smaller model misses its own (shallower, smaller) self by less;
   the relief is what says that the viewer sees less of it.

Fewer problems bought with a visibly worse display is refused; a change within a
particle edge or within a quarter of the figure is noise of the lattice, not a worse
display.

Cost: a dry run plans the whole display (about 0.1-1.5 s on the bundled examples, more
with the fit to the particle budget, which plans many probes). Candidates are tried in
order of their estimated cost (chains x particles, times the budget search's probes), the
first that helps ends its kind, identical designs are planned once, and ``Budget`` bounds
the whole check (seconds, dry runs). A dry run started within the budget is finished.

Cancelling: ``cancelled()`` is asked before each dry run and before each dry run's fold
analysis, so that a newer design stops an older check. A dry run in flight is stopped by
its ``plan_fn``'s own progress callback (planner.display.chain_plans.Progress), which
every stage of the planner calls at least once per chain (the budget search once per
chain of each probe): the app's raises once the check is stale, so a stale dry run
stops within one chain's work (a few ms) and the user's re-plan does not share the
machine with it (app/web/panels/fixes.py). A fold analysis (``analyse``) once begun is
finished: it has no such stages.

Pure: the planner and the analysis are injected; the result carries every trial's
figures so that a reader can say what was tried and why it was refused.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from chainfold.planner import ranges
from chainfold.planner.display.design import Design
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.summary import DisplaySummary, all_warnings, summarize
from chainfold.planner.errors import ChainfoldError
from chainfold.planner.notices import code_of
from chainfold.planner.plan_model import DisplayPlan

__all__ = [
    "ANALYSIS_KINDS",
    "CHECKED_KINDS",
    "FRONT_SLACK",
    "Budget",
    "Candidate",
    "FixCheck",
    "Figures",
    "KindCheck",
    "Trial",
    "candidates",
    "checked_fixes",
    "figures",
    "front_miss_mm",
    "judge",
]

#: The front miss may grow by this fraction (or one edge length, whichever is more).
FRONT_SLACK = 0.25

#: Kinds the fold analysis reports (planner/mechanics/analysis.py): their dry run needs
#: the analysis as well as the plan.
ANALYSIS_KINDS = frozenset(
    {"not_folded", "thread_force", "thread_strength", "power_time", "supply", "motor_load"}
)

#: Kinds that get candidate changes (``candidates``); the others have no setting to
#: change: "bridged" (a choice of fill, not a problem), "not_folded" (the overflow's fix
#: fixes it), "seen_region", "strip_fallback", "miss" (plain text only).
CHECKED_KINDS = frozenset(
    {
        "overflow",
        "dropped",
        "miss_thin",
        "miss_erased",
        "standoff",
        "thread_force",
        "thread_strength",
        "power_time",
        "supply",
        "motor_load",
    }
)

# Relative cost of planning with the fit to the particle budget (its probes plan the
# chains at risk several times; measured 2-5 x a single plan on the bundled examples).
_BUDGET_PROBES = 4.0
# A force or a current is brought this far below its limit (the figures are not
# exactly linear in mass, particles or chains).
_MARGIN = 0.9
# A change by more than this factor (a particle 10 x lighter) is another display, not a
# fix: no candidate is made for it.
_MOST_CHANGE = 10.0
# Kinds whose force falls with the particle's mass; one lighter particle is tried for
# them all (the lightest any of them needs), so their checks share one dry run.
_MASS_KINDS = ("thread_force", "thread_strength", "motor_load")


@dataclass(frozen=True)
class Budget:
    """How much a check may cost: ``seconds`` of dry runs started, at most ``runs`` of them."""

    seconds: float = 8.0
    runs: int = 8


@dataclass(frozen=True)
class Candidate:
    """One concrete change for one kind of warning.

    kind : the notice code it addresses (planner/notices.py CODES).
    label : the change in the panels' words, e.g. "Raise Particles per chain to 175".
    change : Design -> Design (may raise InputError: a value out of range is refused).
    cost : its estimated planning cost, relative (chains x particles x probes).
    """

    kind: str
    label: str
    change: Callable[[Design], Design] = field(repr=False, compare=False)
    cost: float


@dataclass(frozen=True)
class Figures:
    """What ``judge`` compares: ``count`` problems of the kind, ``overflows`` chains that
    do not fit, the worst ``front_miss_mm`` over every chain, and ``relief_mm`` how far the
    display stands out beyond a straight chain (None when the plan has no relief figure)."""

    count: int
    overflows: int
    front_miss_mm: float
    relief_mm: float | None = None


@dataclass(frozen=True)
class Trial:
    """A candidate's dry run: its design and figures (None when the change was refused
    before planning, ``error`` says why), whether it helps, and the reason when not:
    "count", "overflows", "front_miss" or "refused"."""

    candidate: Candidate
    design: Design | None
    after: Figures | None
    helps: bool
    reason: str = ""
    error: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class KindCheck:
    """The check of one kind: its figures now, the trials in the order run, and whether
    every candidate was tried (False: the budget or a newer design stopped the check)."""

    kind: str
    before: Figures
    trials: tuple[Trial, ...] = ()
    complete: bool = True

    @property
    def fix(self) -> Trial | None:
        """The first trial that helps, or None."""
        return next((t for t in self.trials if t.helps), None)


@dataclass(frozen=True)
class FixCheck:
    """Every kind checked (in the order the guidance shows them), the check's cost, and
    whether ``cancelled()`` stopped it."""

    design: Design
    kinds: tuple[KindCheck, ...]
    runs: int
    seconds: float
    cancelled: bool = False

    def of(self, kind: str) -> KindCheck | None:
        return next((k for k in self.kinds if k.kind == kind), None)


# -- figures ------------------------------------------------------------------------------


def front_miss_mm(plan: DisplayPlan, summary: DisplaySummary | None = None) -> float:
    """The worst front-profile miss over every chain (mm); a plan without fidelity
    figures (no model) falls back to its worst error. ``summary``: summarize(plan)."""
    s = summary or summarize(plan)
    worst = s.worst["front_miss_mm"]
    return worst.value_mm if worst.chain is not None else s.worst_error_mm


def _count(kind: str, summary: DisplaySummary, notices: Sequence[str]) -> int:
    """Problems of ``kind``: overflowing chains for "overflow"; else the chains its
    notices name (the notices themselves when they name none)."""
    if kind == "overflow":
        return summary.overflows
    found = [getattr(n, "fields", {}) for n in notices if code_of(n) == kind]
    chains = {f.get("chain") for f in found}
    return len(chains) if None not in chains else len(found)


def figures(kind: str, plan: DisplayPlan, notices: Sequence[str]) -> Figures:
    """The figures ``judge`` compares for a fix of ``kind``; ``notices``: the warnings of
    ``plan`` (and of its fold analysis for ANALYSIS_KINDS)."""
    s = summarize(plan)
    relief = s.relief
    relief_mm = None if relief is None else float(relief.stands_out_mm)
    return Figures(_count(kind, s, notices), s.overflows, front_miss_mm(plan, s), relief_mm)


def judge(before: Figures, after: Figures, edge_length: float) -> tuple[bool, str]:
    """(helps, why not): the rule in the module docstring. ``why not`` is "count" (no
    fewer problems of the kind), "overflows" (more chains overflow), "front_miss" (the
    front miss grows by more than max(FRONT_SLACK x before, one edge)) or "relief" (the
    visible relief shrinks by more than that); "" when it helps."""
    if after.count >= before.count:
        return False, "count"
    if after.overflows > before.overflows:
        return False, "overflows"
    slack = max(FRONT_SLACK * before.front_miss_mm, edge_length)
    if after.front_miss_mm > before.front_miss_mm + slack:
        return False, "front_miss"
    if before.relief_mm is not None and after.relief_mm is not None:
        slack = max(FRONT_SLACK * before.relief_mm, edge_length)
        if after.relief_mm < before.relief_mm - slack:
            return False, "relief"
    return True, ""


# -- candidates ---------------------------------------------------------------------------


def _cost(design: Design, particles: int | None = None, chains: int | None = None) -> float:
    """The relative planning cost of ``design`` with ``particles`` / ``chains`` changed:
    chains x particles, x _BUDGET_PROBES under the fit to the particle budget."""
    s = design.settings
    probes = _BUDGET_PROBES if design.model is not None and design.placement.fit == "budget" else 1
    return float((chains or s.chains) * (particles or s.particles_per_chain) * probes)


def _settings(**changes) -> Callable[[Design], Design]:
    return lambda d: d.with_settings(d.settings.with_(**changes))


def _placement(**changes) -> Callable[[Design], Design]:
    return lambda d: d.with_placement(replace(d.placement, **changes))


def _fill(fill: str) -> Callable[[Design], Design]:
    return lambda d: d.with_fill(fill)


def _scale(scale: float) -> Callable[[Design], Design]:
    return lambda d: replace(d, adjust=replace(d.adjust, scale=scale))


def _round_down(value: float, digits: int = 2) -> float:
    """``value`` rounded down to ``digits`` significant digits (a limit stays met)."""
    if value <= 0:
        return value
    step = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return round(math.floor(value / step) * step, 10)


def _most(notices: Sequence[str], kind: str, name: str) -> float | None:
    values = [
        float(n.fields[name])
        for n in notices
        if code_of(n) == kind and n.fields.get(name) is not None
    ]
    return max(values) if values else None


def _first(notices: Sequence[str], kind: str, name: str) -> float | None:
    for n in notices:
        if code_of(n) == kind and n.fields.get(name) is not None:
            return float(n.fields[name])
    return None


def _force_ratio(notices: Sequence[str], kind: str, force: str = "f") -> float | None:
    """limit / the largest ``force`` of ``kind``'s notices (below 1 when over the limit);
    None without one, or when it is below 1 / _MOST_CHANGE."""
    f, limit = _most(notices, kind, force), _first(notices, kind, "limit")
    if f is None or limit is None or f <= 0 or limit / f < 1 / _MOST_CHANGE:
        return None
    return limit / f


def _lighter(design: Design, notices: Sequence[str], kind: str) -> list[Candidate]:
    """A lighter particle bringing every force of _MASS_KINDS below its limit (a force
    grows with the mass), when ``kind`` has one to bring down."""
    if _force_ratio(notices, kind) is None:
        return []
    ratio = min(r for k in _MASS_KINDS if (r := _force_ratio(notices, k)) is not None)
    if ratio >= 1:
        return []
    mass = _round_down(design.settings.particle_mass_g * ratio * _MARGIN)
    if mass < ranges.PARTICLE_MASS.low:
        return []
    label = f"Lower Particle mass (g) to {mass:g}"
    return [Candidate(kind, label, _settings(particle_mass_g=mass), _cost(design))]


def _fewer_particles(design: Design, n: int, kind: str) -> list[Candidate]:
    if not 1 <= n < design.settings.particles_per_chain:
        return []
    label = f"Lower Particles per chain to {n}"
    return [Candidate(kind, label, _settings(particles_per_chain=n), _cost(design, n))]


def _smaller_particles(design: Design, kind: str) -> list[Candidate]:
    """Half the edge length and twice the particles: the chains keep their length."""
    s = design.settings
    edge, n = s.edge_length / 2, 2 * s.particles_per_chain
    label = f"Set Edge length to {edge:g} mm with {n} Particles per chain"
    change = _settings(edge_length=edge, particles_per_chain=n)
    return [Candidate(kind, label, change, _cost(design, n))]


def _shallower(design: Design, kind: str) -> list[Candidate]:
    if design.model is None or design.placement.transform is not None:
        return []
    depth = _round_down(design.placement.depth_scale / 2)
    if depth < ranges.DEPTH_SCALE.low:
        return []
    label = f"Set Depth scale to {depth:g}"
    return [Candidate(kind, label, _placement(depth_scale=depth), _cost(design))]


def _rescaled(design: Design, factor: float, kind: str) -> list[Candidate]:
    if design.model is None or not 0 < factor != 1:
        return []
    scale = _round_down(design.adjust.scale * factor)
    if scale <= 0 or scale == design.adjust.scale:
        return []
    verb = "Lower" if scale < design.adjust.scale else "Raise"
    return [Candidate(kind, f"{verb} Scale to {scale:g}", _scale(scale), _cost(design))]


def _fit(design: Design, fit: str, kind: str) -> list[Candidate]:
    if design.model is None or design.placement.transform is not None:
        return []
    if design.placement.fit == fit:
        return []
    change = _placement(fit=fit)
    probes = _BUDGET_PROBES if fit == "budget" else 1.0
    cost = design.settings.chains * design.settings.particles_per_chain * probes
    return [Candidate(kind, f"Set Fit to {fit}", change, float(cost))]


def _overflow(design: Design, plan: DisplayPlan, notices) -> list[Candidate]:
    s = design.settings
    over = [c for c in plan.chains if c.status == "overflow" and c.curve_particles]
    out = []
    need = max((int(c.curve_particles) for c in over), default=0)
    if need > s.particles_per_chain:
        label = f"Raise Particles per chain to {need}"
        out.append(
            Candidate("overflow", label, _settings(particles_per_chain=need), _cost(design, need))
        )
    out += _fit(design, "budget", "overflow")
    out += _shallower(design, "overflow")
    if need:  # K grows about linearly with the size
        out += _rescaled(design, s.particles_per_chain / need, "overflow")
    return out


def _fills(design: Design, kind: str, fills: Sequence[FillMode]) -> list[Candidate]:
    return [
        Candidate(kind, f"Set Fill to {f.value}", _fill(f.value), _cost(design))
        for f in fills
        if f.value != design.fill
    ]


def candidates(design: Design, plan: DisplayPlan, notices: Sequence[str]) -> list[Candidate]:
    """Every candidate change for the kinds among ``notices`` (the plan's warnings and
    the analysis's problems): the overflow's first, then in the notices' order, each
    kind's in order of cost (ties: the guidance's order).

    Kinds without a setting to change get none: "bridged" (a choice of fill, not a
    problem), "not_folded" (fixed by the overflow's fix), "miss" (plain text only)."""
    kinds = list(dict.fromkeys(code_of(n) for n in notices if code_of(n) is not None))
    if "overflow" in kinds or summarize(plan).overflows:  # the worst problem: checked first
        kinds = ["overflow"] + [k for k in kinds if k != "overflow"]
    s = design.settings
    out: list[Candidate] = []
    for kind in kinds:
        found: list[Candidate] = []
        if kind == "overflow":
            found = _overflow(design, plan, notices)
        elif kind == "dropped":
            found = _fills(design, kind, (FillMode.BRIDGE, FillMode.RELIEF))
        elif kind == "miss_thin":
            found = _fit(design, "size", kind) + _rescaled(design, 1.25, kind)
            found += _smaller_particles(design, kind)
        elif kind == "miss_erased":
            found = _shallower(design, kind) + _smaller_particles(design, kind)
        elif kind == "standoff":
            half = _first(notices, kind, "half")
            if half is not None:
                label = f"Set Standoff (mm) to {half:g}"
                found = [Candidate(kind, label, _settings(standoff=half), _cost(design))]
        elif kind in ("thread_force", "motor_load"):
            ratio = _force_ratio(notices, kind)
            if ratio is not None:  # the force grows with the square of the particles below
                n = math.floor(s.particles_per_chain * math.sqrt(ratio * _MARGIN))
                found = _fewer_particles(design, n, kind) + _lighter(design, notices, kind)
        elif kind == "thread_strength":
            found = _lighter(design, notices, kind)
        elif kind == "power_time":
            ms, most = _most(notices, kind, "ms"), _first(notices, kind, "max")
            if ms and most and most * _MOST_CHANGE > ms > most:
                n = math.floor(s.particles_per_chain * most / ms * _MARGIN)
                found = _fewer_particles(design, n, kind)
        elif kind == "supply":
            amps, supply = _most(notices, kind, "amps"), _first(notices, kind, "supply")
            if amps and supply and supply * _MOST_CHANGE > amps > supply:
                c = math.floor(s.chains * supply / amps * _MARGIN)
                if 1 <= c < s.chains:
                    label = f"Lower Chains to {c}"
                    found = [Candidate(kind, label, _settings(chains=c), _cost(design, chains=c))]
        out += sorted(found, key=lambda c: c.cost)  # stable: ties keep the guidance's order
    return out


# -- the check ----------------------------------------------------------------------------


def checked_fixes(
    design: Design,
    plan: DisplayPlan,
    plan_fn: Callable[[Design], DisplayPlan],
    budget: Budget = Budget(),
    *,
    notices: Sequence[str] | None = None,
    analyse: Callable[[DisplayPlan], Sequence[str]] | None = None,
    cancelled: Callable[[], bool] = lambda: False,
    clock: Callable[[], float] = time.perf_counter,
) -> FixCheck:
    """Dry-run the candidate fixes of ``plan`` (the plan of ``design``) and keep the ones
    that help (``judge``).

    plan_fn : Design -> DisplayPlan, the planner the app or the CLI plans with.
    notices : the warnings the guidance shows (default: the plan's, all_warnings, plus
        ``analyse(plan)`` when given).
    analyse : DisplayPlan -> the fold analysis's problems (notices); a fix of a kind the
        analysis reports (ANALYSIS_KINDS) is judged on its dry run's analysis, so those
        kinds are checked only when it is given.
    cancelled : asked before each dry run and each analysis; True stops the check
        (FixCheck.cancelled). A dry run in flight stops by ``plan_fn``'s progress.
    Returns FixCheck: per kind its figures, trials and the first fix that helps.
    """
    start = clock()
    if notices is None:
        notices = list(all_warnings(plan)) + (list(analyse(plan)) if analyse else [])
    else:
        notices = list(notices)
    found = candidates(design, plan, notices)
    if analyse is None:
        found = [c for c in found if c.kind not in ANALYSIS_KINDS]
    by_kind: dict[str, list[Candidate]] = {}
    for c in found:
        by_kind.setdefault(c.kind, []).append(c)
    planned: list[tuple[Design, DisplayPlan, list | None]] = []  # dry runs, shared by kinds
    runs, stopped = 0, False
    checks = []
    for kind, options in by_kind.items():
        before = figures(kind, plan, notices)
        trials: list[Trial] = []
        complete = True
        for candidate in options:
            if cancelled():
                stopped, complete = True, False
                break
            try:
                changed = candidate.change(design)
            except (ChainfoldError, ValueError) as error:
                trials.append(Trial(candidate, None, None, False, "refused", str(error)))
                continue
            hit = next((p for p in planned if p[0] == changed), None)
            if hit is None:
                if runs >= budget.runs or clock() - start >= budget.seconds:
                    complete = False
                    break
                t0 = clock()
                try:
                    after_plan = plan_fn(changed)
                except ChainfoldError as error:
                    runs += 1
                    trials.append(Trial(candidate, changed, None, False, "refused", str(error)))
                    continue
                runs += 1
                hit = (changed, after_plan, None)
                planned.append(hit)
                seconds = clock() - t0
            else:
                seconds = 0.0
            after_plan = hit[1]
            problems = list(all_warnings(after_plan))
            if kind in ANALYSIS_KINDS:
                if hit[2] is None:
                    if cancelled():  # an analysis costs about as much as a dry run
                        stopped, complete = True, False
                        break
                    index = planned.index(hit)
                    hit = (hit[0], hit[1], list(analyse(after_plan)))
                    planned[index] = hit
                problems += hit[2]
            after = figures(kind, after_plan, problems)
            helps, reason = judge(before, after, plan.edge_length)
            trials.append(Trial(candidate, changed, after, helps, reason, "", seconds))
            if helps:
                break
        checks.append(KindCheck(kind, before, tuple(trials), complete))
        if stopped:
            break
    return FixCheck(design, tuple(checks), runs, clock() - start, stopped)
