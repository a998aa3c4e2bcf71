"""Fit to the particle budget: the largest uniform scale at which every chain fits
its N particles (docs/frames.md "Fit").

The search runs on the actual plans. ``probe(scale, chains)`` places the model at
``scale`` times the fit to width and height, sections it by the planes of
``chains`` (all chains for None) and plans them with the planner the plan will use,
returning K_j for each. Sectioning is cheap and K_j grows about linearly with the
scale, so the search is a safeguarded secant between the largest scale known to fit
and the smallest known to overflow: it probes only the chains that overflowed at the
fit to size (the ones at risk), each probe stopping at the first that still
overflows, and confirms the result on every chain at the end (K_j need not be
monotonic in the scale; a chain that overflows there joins the chains at risk).
The scale never drops below FIT_MIN_FILL of the size fit: the model still fills at
least half the display's width or height, and when even that overflows the plan
says so rather than shrinking the model to nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from chainfold.planner import tolerances as tol
from chainfold.planner.plan_figures import PlanFit

__all__ = ["FitReport", "Probe", "fit_to_budget", "size_report"]

#: probe(scale relative to the size fit, chain indices or None for all, stop at the
#: first chain with K_j > N) -> {chain index: K_j} for the chains it planned.
Probe = Callable[[float, Sequence[int] | None, bool], Mapping[int, int]]

# Secant steps stay this fraction of the bracket away from its ends (a safeguard
# against a guess that creeps along one end of the bracket).
_SAFEGUARD = 0.25
# Confirmations on every chain before the search gives up on finding a monotonic run.
_ROUNDS = 4
# A probe plans the chains predicted to need at least this fraction of N.
_RISK = 0.75


@dataclass(frozen=True)
class FitReport:
    """How a model was scaled, and which limit binds (for the summaries and the plan).

    mode : "budget", "size" or "none" (Placement.fit).
    scale : the chosen scale relative to the fit to width and height (1 for "size").
    size_limit : "width" or "height", the limit of the fit to size.
    binding : "width", "height" or "particles" (None for mode "none").
    worst_chain, worst_particles : the chain with the most curve particles K_j at the
        chosen scale, and K_j; particles : N.
    size_worst_chain, size_worst_particles : the same at the fit to size (the budget
        search's starting point; equal to the above when the size fit is kept).
    probes : plans made by the search (chain planes sectioned and planned).
    shift_mm : how far the model was moved across (display X) from the centre, 0 unless
        the centred model overflowed even at the smallest scale.
    seen_chains : the chains planned on their seen region (their full outline overflows
        at the chosen scale; docs/frames.md "Fit"), and seen_floor : the smallest scale
        that search allowed (below FIT_MIN_FILL when even the seen regions overflowed
        at half size).
    """

    mode: str
    scale: float
    size_limit: str | None
    binding: str | None
    worst_chain: int | None
    worst_particles: int
    particles: int
    size_worst_chain: int | None = None
    size_worst_particles: int = 0
    probes: int = 0
    shift_mm: float = 0.0
    seen_chains: tuple[int, ...] = ()
    seen_floor: float = tol.FIT_MIN_FILL

    @property
    def fits(self) -> bool:
        """True when every chain fits its N particles at the chosen scale."""
        return self.worst_particles <= self.particles

    def describe(self) -> str:
        """One line: what binds, and by how much."""
        n = self.particles
        if self.mode == "none":
            return "no fit: the model keeps its size in mm"
        if self.binding == "particles" and self.mode == "size":
            return (
                f"particles bind: chain {self.worst_chain} needs {self.worst_particles} of {n} "
                f"particles at the fit to {self.size_limit}; fit budget would scale the model "
                "down until every chain fits"
            )
        if self.binding == "particles":
            how = (
                f"chain {self.size_worst_chain} would need {self.size_worst_particles} of "
                f"{n} particles at the fit to {self.size_limit}"
            )
            if not self.fits:
                seen = ""
                if self.seen_chains:
                    seen = f" with {len(self.seen_chains)} chain(s) on their seen region"
                return (
                    f"particles bind: {how}; even at {self.scale:.0%} of that size{seen} chain "
                    f"{self.worst_chain} needs {self.worst_particles} (fewer chains, more "
                    "particles or a depth scale would fit it)"
                )
            if self.seen_chains:
                return f"particles bind: {how}; {self._seen_note()}"
            moved = ""
            if self.shift_mm:
                moved = (
                    f", moved {self.shift_mm:+.1f} mm across so that no chain plane cuts "
                    "its costliest section"
                )
            return f"particles bind: {how}; scaled to {self.scale:.0%} of that size{moved}"
        spare = n - self.worst_particles
        tail = f"{spare} to spare" if spare >= 0 else f"{-spare} too many"
        seen = ""
        if self.seen_chains:
            chains = ", ".join(str(j) for j in self.seen_chains)
            seen = f"; chain(s) {chains} follow their seen region (their full outline overflows)"
        return (
            f"{self.binding} binds: the model fills the display's {self.binding}; the longest "
            f"chain ({self.worst_chain}) uses {self.worst_particles} of {n} particles ({tail})"
            + seen
        )

    def _seen_note(self) -> str:
        chains = ", ".join(str(j) for j in self.seen_chains)
        smaller = ""
        if self.seen_floor < tol.FIT_MIN_FILL:
            smaller = (
                f"; below half size because even the seen regions overflow at "
                f"{tol.FIT_MIN_FILL:.0%}"
            )
        return (
            f"their full outline overflowing even at {tol.FIT_MIN_FILL:.0%}, chain(s) "
            f"{chains} follow their seen region (what is seen from the front), "
            f"scaled to {self.scale:.0%} of that size{smaller}"
        )

    def plan_fit(self) -> PlanFit:
        """What the plan records of this fit (planner.plan_figures.PlanFit; the plan file's
        "source" keys, docs/plan-file.md)."""
        return PlanFit(
            mode=self.mode,
            scale=float(self.scale),
            binding=self.binding,
            note=self.describe(),
            shift_mm=float(self.shift_mm),
            seen_chains=tuple(int(j) for j in self.seen_chains),
        )


def fit_to_budget(
    probe: Probe,
    particles: int,
    *,
    xs: np.ndarray,
    size_counts: Mapping[int, int],
    wall_particles: int,
    size_limit: str,
    floor: float = tol.FIT_MIN_FILL,
) -> tuple[float, Mapping[int, int], FitReport]:
    """The largest scale (relative to the size fit) at which every chain fits.

    Parameters
    ----------
    probe : Probe (see the module docstring); it is called with scales in [floor, 1).
    particles : N.
    xs : (C,) float, the chain planes' x (chain j at xs[j]).
    size_counts : {chain: K_j} of every chain at the size fit (scale 1).
    wall_particles : K of a chain whose plane misses the model (the straight wall
        curve), the limit of every K_j as the scale goes to 0.
    size_limit : "width" or "height", the limit the size fit meets.
    floor : the smallest scale tried (FIT_MIN_FILL unless the seen-region search goes
        below it).

    Returns (scale, {chain: K_j} of every chain at that scale, FitReport).
    """
    n = particles
    size_worst = max(size_counts, key=lambda j: size_counts[j])
    size_k = size_counts[size_worst]
    start = FitReport("budget", 1.0, size_limit, size_limit, size_worst, size_k, n)
    start = replace(start, size_worst_chain=size_worst, size_worst_particles=size_k)
    if size_k <= n:
        return 1.0, size_counts, start
    predict = _Prediction(np.asarray(xs, dtype=np.float64), size_counts, wall_particles)
    probes = 0
    hi, k_hi = 1.0, float(size_k)  # smallest scale known to overflow, and its worst K
    lo, k_lo = None, None  # largest scale known to fit, and its worst K
    for _ in range(_ROUNDS):
        while lo is None or hi - lo > tol.FIT_SCALE_TOL:
            scale = _next_scale(lo, k_lo, hi, k_hi, n, predict, floor)
            counts = probe(scale, predict.at_risk(scale, n), True)
            probes += 1
            worst = max(counts.values(), default=0)
            if worst > n:
                hi, k_hi = scale, float(worst)
                if scale <= floor:
                    break
            else:
                lo, k_lo = scale, float(worst)
        scale = floor if lo is None else lo
        every = probe(scale, None, False)
        probes += 1
        over = [j for j, k in every.items() if k > n]
        if not over or scale <= floor:
            break
        # A chain the prediction did not name overflows: search below, knowing it.
        predict.learn(scale, every)
        hi, k_hi = scale, float(max(every.values()))
        lo, k_lo = None, None
    worst = max(every, key=lambda j: every[j])
    report = replace(
        start, scale=scale, binding="particles", worst_chain=worst, worst_particles=every[worst]
    )
    return scale, every, replace(report, probes=probes)


class _Prediction:
    """K_j at a scale, predicted from the size fit's profile: at scale s, plane x_j cuts
    the model where plane x_j / s cut it at the size fit, and a section's K grows about
    linearly with the scale from the wall's K. Scales whose full plans were seen later
    correct the profile (``learn``)."""

    def __init__(self, xs: np.ndarray, counts: Mapping[int, int], wall: int) -> None:
        self.xs = xs
        self.wall = float(wall)
        self.seen: list[tuple[float, np.ndarray]] = [
            (1.0, np.array([counts[j] for j in range(len(xs))], dtype=np.float64))
        ]

    def learn(self, scale: float, counts: Mapping[int, int]) -> None:
        self.seen.append((scale, np.array([counts[j] for j in range(len(self.xs))], float)))

    def counts(self, scale: float) -> np.ndarray:
        """(C,) float: predicted K_j at ``scale``, the largest over what was seen."""
        out = np.full(len(self.xs), self.wall)
        for seen_scale, k in self.seen:
            ratio = scale / seen_scale
            profile = np.interp(self.xs / ratio, self.xs, k, left=self.wall, right=self.wall)
            out = np.maximum(out, self.wall + ratio * (profile - self.wall))
        return out

    def worst(self, scale: float) -> float:
        return float(self.counts(scale).max())

    def at_risk(self, scale: float, n: int) -> list[int]:
        """Chains predicted above _RISK * N at ``scale``, the likeliest overflow first."""
        k = self.counts(scale)
        order = np.argsort(-k, kind="stable")
        risky = [int(j) for j in order if k[j] >= _RISK * n]
        return risky or [int(order[0])]


def size_report(
    mode: str, counts: Mapping[int, int], particles: int, size_limit: str | None
) -> FitReport:
    """The report of a placement without the budget search (fit "size" or "none")."""
    worst = max(counts, key=lambda j: counts[j]) if counts else None
    k = counts[worst] if worst is not None else 0
    binding = size_limit if mode == "size" else None
    if mode == "size" and k > particles:
        binding = "particles"
    return FitReport(mode, 1.0, size_limit, binding, worst, k, particles, worst, k)


def _next_scale(lo, k_lo, hi, k_hi, n: int, predict: _Prediction, floor: float) -> float:
    """The next scale to probe: with no fitting scale yet, the largest the prediction
    fits (never above the safeguarded overflowing end, never below the floor); then the
    secant through the bracket's ends, kept inside the bracket by the safeguard."""
    if lo is None:
        top = hi * (1 - _SAFEGUARD)
        grid = np.linspace(floor, top, 64) if top > floor else np.array([floor])
        fits = [s for s in grid if predict.worst(s) <= n]
        return float(max(fits)) if fits else floor
    secant = k_hi > k_lo
    guess = lo + (hi - lo) * (n + 0.5 - k_lo) / (k_hi - k_lo) if secant else (lo + hi) / 2
    margin = _SAFEGUARD * (hi - lo)
    return float(min(max(guess, lo + margin), hi - margin))
