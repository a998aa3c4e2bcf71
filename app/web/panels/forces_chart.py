"""What the "Forces" panel shows, computed from a plan's analysis (pure, no viser).

For one chain: the thread tension F_w on the straps when they unlock in each motor run,
against the largest they can unlock under (planner.mechanics.analysis, docs/mechanics.md
"The verdict at unlock"); for the display: which chains cannot fold, and where to
outline them in the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.planner.mechanics.analysis import Analysis
from chainfold.planner.plan_model import ChainStatus, DisplayPlan

__all__ = ["ForceSeries", "blocked_chain_boxes", "force_series", "force_summary"]


@dataclass(frozen=True)
class ForceSeries:
    """runs (R,) run numbers from 1; force_n (R,) F_w of the chain at unlock; limit_n (R,)
    the straps' limit."""

    chain: int
    runs: np.ndarray
    force_n: np.ndarray
    limit_n: np.ndarray
    peak_n: float
    peak_run: int
    feasible: bool


def force_series(analysis: Analysis | None, chain: int | None) -> ForceSeries | None:
    """F_w at unlock per motor run of ``chain`` (None: the chain with the highest), or None."""
    if analysis is None or not analysis.chains:
        return None
    by_index = {c.index: c for c in analysis.chains}
    if chain is None or chain not in by_index:
        chain = max(by_index.values(), key=lambda c: c.unlock_force_n).index
    c = by_index[chain]
    forces = np.asarray(c.unlock_step_n, dtype=np.float64)
    if forces.size == 0:
        forces = np.zeros(1)
    runs = np.arange(1, len(forces) + 1, dtype=np.float64)
    return ForceSeries(
        chain=chain,
        runs=runs,
        force_n=forces,
        limit_n=np.full(len(forces), analysis.thread_force_limit_n),
        peak_n=float(c.unlock_force_n),
        peak_run=int(c.unlock_run),
        feasible=bool(c.feasible),
    )


def force_summary(
    analysis: Analysis | None, series: ForceSeries | None, others=(), profile: str = ""
) -> str:
    """Markdown under the chart: the chain's peak against the limit, the display's verdict
    (``profile``: the name of the hardware profile the plan is checked against), and
    ``others``: the verdicts (planner.mechanics.verdict) of the other bundled profiles, each
    named, for comparison."""
    if analysis is None or series is None:
        return "Forces appear once the fold analysis is ready."
    verdict = "can fold" if series.feasible else "**cannot fold**"
    checked = f"**Checked against: {profile}**" if profile else "**Checked against the profile**"
    lines = [
        checked,
        f"Chain {series.chain}: F_w at unlock up to {series.peak_n:.1f} N at run "
        f"{series.peak_run + 1} (the straps' limit {analysis.thread_force_limit_n:.1f} N): "
        f"{verdict}.",
    ]
    blocked = [c.index for c in analysis.chains if c.status == ChainStatus.OK and not c.feasible]
    if blocked:
        names = ", ".join(map(str, blocked[:12])) + (" ..." if len(blocked) > 12 else "")
        lines.append(f"{len(blocked)} chain(s) cannot fold (outlined red): {names}.")
    else:
        lines.append("Every chain that fits can fold in this order.")
    if others:
        lines.append("Other profiles, for comparison (not what this plan is checked against):")
    for other in others:
        lines.append(other.sentence())
    return "\n\n".join(lines)


def blocked_chain_boxes(
    plan: DisplayPlan, analysis: Analysis | None
) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(chain, centre (3,), size (3,)) in the display frame of each chain that cannot fold.

    The box encloses the chain's drawn (folded) particles in its plane X = x_j; the
    straight ones, which the scene does not draw, hang plumb below and are left out.
    """
    if analysis is None or plan.display is None:
        return []
    blocked = {c.index for c in analysis.chains if c.status == ChainStatus.OK and not c.feasible}
    out = []
    for chain in plan.chains:
        if chain.index not in blocked or not chain.vertices:
            continue
        folded = [v for v, f in zip(chain.vertices, chain.folds, strict=True) if f != "S"]
        if not folded:
            continue
        uv = np.vstack([np.asarray(v, dtype=np.float64) for v in folded])
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        centre = np.array([chain.x, (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2])
        size = np.array([plan.display.pitch * 0.8, hi[0] - lo[0], hi[1] - lo[1]])
        out.append((chain.index, centre, size))
    return out
