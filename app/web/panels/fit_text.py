"""The summary's worst-chain line and the one change that fixes what does not fit or follow
(docs/app.md "Panels"); how the model was placed is planner.display.summary.placement_lines.

Pure, so the wording is tested without a browser; the figures come from the plan (its
chains' fidelity figures, docs/plan-file.md "Fidelity", and its fit, docs/frames.md "Fit").
"""

from __future__ import annotations

from chainfold.planner.display.fidelity import chain_miss_mm
from chainfold.planner.plan_model import DisplayPlan

__all__ = ["one_fix", "worst_chain_line"]


def worst_chain_line(plan: DisplayPlan) -> str:
    """The worst chain: the largest overflow, else the largest miss over every chain."""
    l = plan.edge_length
    over = [c for c in plan.chains if c.status == "overflow"]
    if over:
        c = max(over, key=lambda c: c.curve_particles)
        n = len(c.folds)
        return f"Worst chain: {c.index} overflows (needs {c.curve_particles} of {n} particles)"
    if not plan.chains:
        return "Worst chain: -"
    c = max(plan.chains, key=chain_miss_mm)
    miss = chain_miss_mm(c)
    return f"Worst chain: {c.index}, misses by {miss:.1f} mm ({miss / l:.1f} l)"


def one_fix(plan: DisplayPlan) -> str | None:
    """The one change that fixes what does not fit (or follow), or None when all is well."""
    fit = plan.fit.mode if plan.fit is not None else None
    binding = plan.fit.binding if plan.fit is not None else None
    l = plan.edge_length
    over = [c for c in plan.chains if c.status == "overflow"]
    if over:
        need = max(c.curve_particles for c in over)
        if fit in ("size", "none"):
            return "Fit: budget (the largest size at which every chain fits its particles)"
        return (
            f"more particles per chain (at least {need}); or fewer chains, "
            "or a depth scale below 1 (bas-relief)"
        )
    worst = max(plan.chains, key=chain_miss_mm, default=None)
    if worst is None or chain_miss_mm(worst) <= l:
        return None
    miss = chain_miss_mm(worst) / l
    if binding == "particles":
        return (
            f"more particles per chain: chain {worst.index} misses by "
            f"{miss:.1f} l, and the fit could then keep a larger size, "
            "where thin features are thicker than a particle"
        )
    return (
        f"none in the placement: chain {worst.index} misses by {miss:.1f} l "
        f"with the model at full size ({binding or 'no fit'} binds); its "
        "features are thinner than a particle (its warnings say which)"
    )
