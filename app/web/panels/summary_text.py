"""The summary panel's Markdown: pure, so the wording is tested without a browser.

The figures come from the planner's summary (planner.display.summary.summarize), the
same the CLI prints; this module only words them. It names the model file and says
"N chains" (tests and users look for both), then the visible relief (and, when a model
shows nothing, that it does and the silhouette relief that fixes it), particles, worst
error, overflows, warnings, the worst chain, how the model was placed (panels.fit_text),
and the fold time and feasibility once the analysis is there. The fix is no line of it:
it is offered below, once a dry run has checked it (panels.fixes).
"""

from __future__ import annotations

from chainfold.app.web.panels.fit_text import worst_chain_line
from chainfold.app.web.panels.guidance import Advice, warning_texts
from chainfold.planner.display.summary import miss_rows, placement_lines, relief_text, summarize
from chainfold.planner.mechanics.analysis import Analysis
from chainfold.planner.notices import code_of
from chainfold.planner.plan_figures import Relief
from chainfold.planner.plan_model import DisplayPlan

__all__ = ["low_relief", "relief_lines", "summary_markdown", "warnings_label"]


def _duration(ms: float) -> str:
    seconds = ms / 1000.0
    if seconds < 120:
        return f"{seconds:.1f} s"
    return f"{int(seconds // 60)} min {seconds % 60:.0f} s"


def _seen_lines(seen: tuple[int, ...]) -> list[str]:
    """The chains planned on their seen region (docs/frames.md "Fit"), if any."""
    if not seen:
        return []
    shown = ", ".join(map(str, seen[:8])) + ("..." if len(seen) > 8 else "")
    return [
        f"Seen region only: {len(seen)} chain(s) ({shown}) follow what is seen from the "
        "front; their full outline overflows",
        "",
    ]


def low_relief(plan: DisplayPlan):
    """The plan's low-relief warning (a Notice, planner.display.relief), or None."""
    warnings = plan.extra.get("warnings", []) if isinstance(plan.extra, dict) else []
    return next((w for w in warnings if code_of(w) == "low_relief"), None)


def relief_lines(relief: Relief | None, warning) -> list[str]:
    """The visible relief, and when a model shows nothing, that it does and the fix."""
    if relief is None:
        return []
    lines = [f"Visible relief: {relief_text(relief)}", ""]
    if warning is not None:
        suggest = warning.fields.get("suggest") if hasattr(warning, "fields") else None
        what = "Nothing" if relief.stands_out_mm == 0 else "Hardly anything"
        lines += [
            f"**{what} of the model shows:** the display stands out only "
            f"{relief.stands_out_mm:.1f} mm beyond straight chains (under 2 l). Set "
            "*Silhouette depth (mm)* in the Model panel"
            + (f" (e.g. {suggest:g})" if suggest else "")
            + " to raise its outline off the wall, or turn the model (*Facing*).",
            "",
        ]
    return lines


def warnings_label(texts: list[str], advice: list[Advice]) -> str:
    """The Warnings folder's label: the count the summary's "Warnings: N" line gives (the
    same ``warning_texts``: the plan's warnings, and the fold analysis's problems when the
    fold is not feasible), and the kinds they group into (panels.guidance.advise)."""
    kinds = "1 kind" if len(advice) == 1 else f"{len(advice)} kinds"
    return f"Warnings: {len(texts)} ({kinds}), what to change (click)"


def summary_markdown(
    model_name: str | None, plan: DisplayPlan, analysis: Analysis | None = None
) -> str:
    """Markdown lines for the summary panel."""
    s = summarize(plan)
    n = (
        plan.display.particles_per_chain
        if plan.display
        else max((len(c.folds) for c in plan.chains), default=0)
    )
    overflow = [c.index for c in plan.chains if not c.fits]
    misses = [
        f"Worst {name}: {value:.2f} mm (chain {chain})" for name, value, chain in miss_rows(s)
    ]
    worst = "\n\n".join(misses) if misses else "Worst miss: none (no chain fits)"
    shown = ", ".join(map(str, overflow[:8])) + ("..." if len(overflow) > 8 else "")
    lines = [
        f"**{model_name}**" if model_name else "**no model** (straight wall curves)",
        "",
        f"{s.chains} chains × {n} particles",
        "",
        *relief_lines(s.relief, low_relief(plan)),
        f"Folded per chain: {s.folded_per_chain}",
        "",
        worst,
        "",
        f"Overflows: {s.overflows}" + (f" (chains {shown})" if overflow else ""),
        "",
        *_seen_lines(s.seen_region),
        f"Warnings: {len(warning_texts(plan, analysis))}",
        "",
        worst_chain_line(plan),
    ]
    for line in placement_lines(plan):
        lines += ["", line]
    # the fix is offered below the summary once a dry run checked it (panels.fixes)
    if analysis is not None:
        if s.folded_per_chain == 0:
            lines += ["", "Nothing to fold: no chain fits its particles"]
        else:
            lines += ["", f"Estimated fold time: {_duration(analysis.total_time_ms)}"]
            if not analysis.feasible:
                reason = analysis.problems[0] if analysis.problems else ""
                lines += ["", "**Not feasible** with this hardware profile" + f": {reason}"]
    return "\n".join(lines)
