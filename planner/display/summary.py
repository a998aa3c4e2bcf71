"""Figures of a whole display plan: totals, the worst chains, whether every chain fits.

Every worst figure is over ALL chains (an overflowing chain's miss is real: the viewer
sees it), and names its chain (docs/plan-file.md "Fidelity").
"""

from __future__ import annotations

from dataclasses import dataclass

from chainfold.planner.display.relief import plan_relief
from chainfold.planner.plan_figures import Relief
from chainfold.planner.plan_model import ChainPlan, DisplayPlan

#: The fidelity figures the summary reports, with their names in the table.
FIGURES = (
    ("front_miss_mm", "front profile miss (what a viewer sees)"),
    ("thick_miss_mm", "thick-feature miss"),
    ("curve_miss_mm", "whole-outline miss"),
    ("outside_mm", "particle centroid outside the section"),
)


@dataclass(frozen=True)
class Worst:
    """The largest value of one figure over the chains (mm) and its chain; chain None
    when no chain has the figure."""

    value_mm: float
    chain: int | None


__all__ = [
    "DisplaySummary",
    "all_warnings",
    "miss_rows",
    "placement_lines",
    "relief_text",
    "summarize",
    "summary_table",
]


@dataclass(frozen=True)
class DisplaySummary:
    """chains: C; particles: listed in all chains; folded_per_chain: K*;
    folded: folded particles in all chains; worst_error_mm / worst_chain: the largest
    error_mm over all chains and its chain (None without chains); worst: per fidelity
    figure (FIGURES) its Worst; overflows: chains that do not fit; warnings: chain and
    display warnings; all_fit: no overflow; planner: the plan's planner, if recorded;
    relief: how far the display stands out from the wall (planner.display.relief), the
    plan's own record or, for a plan without one, measured from its particles (None for
    a plan without a display).
    """

    chains: int
    particles: int
    folded_per_chain: int
    folded: int
    worst_error_mm: float
    worst_chain: int | None
    worst: dict
    overflows: int
    warnings: int
    all_fit: bool
    planner: str | None = None
    seen_region: tuple[int, ...] = ()
    relief: Relief | None = None


def _worst(chains: tuple[ChainPlan, ...], key: str) -> Worst:
    """The largest figure ``key`` (a ChainFidelity field) over the chains that have it."""
    figures = [(getattr(c.fidelity, key), c.index) for c in chains if c.fidelity is not None]
    values = [(float(v), j) for v, j in figures if v is not None]
    if not values:
        return Worst(0.0, None)
    value, chain = max(values)
    return Worst(value, chain)


def summarize(plan: DisplayPlan) -> DisplaySummary:
    """The summary of a plan (the figures the CLI prints after planning)."""
    worst = max(plan.chains, key=lambda c: c.error_mm, default=None)
    overflows = sum(1 for c in plan.chains if not c.fits)
    extra = plan.extra if isinstance(plan.extra, dict) else {}
    planner = extra.get("planner")
    return DisplaySummary(
        chains=len(plan.chains),
        particles=sum(len(c.folds) for c in plan.chains),
        folded_per_chain=plan.folded_per_chain,
        folded=sum(c.folded_count for c in plan.chains),
        worst_error_mm=float(worst.error_mm) if worst is not None else 0.0,
        worst_chain=worst.index if worst is not None else None,
        worst={key: _worst(plan.chains, key) for key, _ in FIGURES},
        overflows=overflows,
        warnings=len(all_warnings(plan)),
        all_fit=overflows == 0,
        planner=planner if isinstance(planner, str) else None,
        seen_region=tuple(c.index for c in plan.chains if c.follows == "seen_region"),
        relief=_relief(plan),
    )


def _relief(plan: DisplayPlan) -> Relief | None:
    """The relief the plan records, else measured from its particles."""
    return plan.relief if plan.relief is not None else plan_relief(plan)


def relief_text(relief: Relief) -> str:
    """The visible relief in one line, e.g. "front 45.0 mm = 4.5 l from the wall (90 % of
    the face within 44.0 mm); 30.0 mm = 3.0 l beyond a straight chain; model 231 wide,
    2.3 deep, 300 tall (mm), silhouette 40 mm" (the CLI's row and the app's line)."""
    l = relief.edge_mm
    text = (
        f"front {relief.front_mm:.1f} mm = {relief.front_mm / l:.1f} l from the wall "
        f"(90 % of the face within {relief.typical_mm:.1f} mm); "
        f"{relief.stands_out_mm:.1f} mm = {relief.stands_out_mm / l:.1f} l beyond a "
        "straight chain"
    )
    if relief.model_mm is not None:
        width, depth, height = relief.model_mm
        text += f"; model {width:.0f} wide, {depth:.3g} deep, {height:.0f} tall (mm)"
    asked, placed = relief.silhouette_mm, relief.silhouette_placed_mm
    if asked is not None:
        text += f", silhouette {asked:g} mm"
        if placed is not None and abs(placed - asked) > 1e-6 * asked:
            # the fit (or the user's scale) scaled it (docs/planning.md "Silhouette relief")
            text += f" at the fit to size, {placed:.1f} mm as placed"
    return text


def all_warnings(plan: DisplayPlan) -> list[str]:
    """Every warning of the plan: the display's first, then each chain's in chain order."""
    display_warnings = plan.extra.get("warnings", []) if isinstance(plan.extra, dict) else []
    out = [w if isinstance(w, str) else str(w) for w in display_warnings]  # Notices stay
    for chain in plan.chains:
        out.extend(chain.warnings)
    return out


def summary_table(plan: DisplayPlan, verdicts: dict | None = None) -> str:
    """A short text table of the summary, for a terminal (figures in mm and in l);
    ``verdicts``: profile name -> statics verdict (planner.mechanics.verdict.Verdict), the
    profile the plan is checked against (the default) first."""
    s = summarize(plan)
    l = plan.edge_length

    def mm(value: float, chain: int | None) -> str:
        return "-" if chain is None else f"{value:.2f} mm = {value / l:.2f} l (chain {chain})"

    rows = [("chains", str(s.chains))]
    if s.relief is not None:
        rows.append(("visible relief", relief_text(s.relief)))
    rows += [
        ("particles", f"{s.particles} listed, {s.folded} folded"),
        ("folded per chain (K*)", str(s.folded_per_chain)),
    ]
    if s.planner is not None:
        rows.append(("planner", s.planner))
    for name, value, chain in miss_rows(s):
        rows.append((f"worst {name}", mm(value, chain)))
    if s.seen_region:
        chains = ", ".join(str(j) for j in s.seen_region)
        rows.append(("seen region only", f"chain(s) {chains}: their full outline overflows"))
    rows += [
        ("overflows", "none" if s.all_fit else f"{s.overflows} chain(s) do not fit"),
        ("warnings", str(s.warnings)),
    ]
    for k, (name, v) in enumerate((verdicts or {}).items()):
        # the first is the profile the plan is checked against (the default one)
        label = f"statics ({name}, the default profile)" if k == 0 else f"statics ({name})"
        rows.append((label, v.short()))
    width = max(len(name) for name, _ in rows)
    return "\n".join(f"  {name:<{width}}  {value}" for name, value in rows)


def miss_rows(s: DisplaySummary) -> list[tuple[str, float, int]]:
    """(what it measures, worst mm, its chain) of every fidelity figure the plan carries, in
    the order a reader wants them: the front profile a viewer sees first, then the thick
    features, the whole outline (every chain's error_mm, also when a plan carries no
    fidelity figures) and the particles outside the section (docs/plan-file.md "Fidelity").
    The figures differ on purpose: a chain can follow its front to a hair and still cut a
    thin recess behind it, which only the whole outline shows."""
    rows = []
    for key, name in FIGURES:
        worst = s.worst[key]
        if key == "curve_miss_mm" and worst.chain is None and s.worst_chain is not None:
            rows.append((name, s.worst_error_mm, s.worst_chain))
        elif worst.chain is not None:
            rows.append((name, worst.value_mm, worst.chain))
    return rows


def _placement_facts(plan: DisplayPlan) -> list[tuple[str, str]]:
    """What the placement chose and why, from the plan's source and fit: (what, why) pairs,
    e.g. ("up +z", "it stands on a flat base that way")."""
    extra = plan.source.extra if plan.source is not None else {}
    facts = []
    if "ifc" in extra:
        ifc = extra["ifc"]
        left = ", ".join(ifc["left_out"]) or "nothing"
        facts.append((f"IFC {ifc['schema']}", f"{ifc['elements']} elements shown; left out {left}"))
    if "up" in extra:
        facts.append((f"up {extra['up']}", str(extra.get("up_from", ""))))
        facts.append((f"front {extra['front']}", str(extra.get("front_from", ""))))
    if plan.fit is not None:
        fit = plan.fit
        facts.append((f"fit {fit.mode} ({fit.scale:.0%} of the size fit)", fit.note))
    return facts


def placement_lines(plan: DisplayPlan) -> list[str]:
    """The placement facts as summary lines, e.g. "Up +z: it stands on a flat base that
    way" (the CLI's lines after the plan and the app's Summary)."""
    return [f"{what[0].upper()}{what[1:]}: {why}" for what, why in _placement_facts(plan)]
