"""Fit to the particle budget: the largest uniform scale at which every chain fits
its N particles (docs/frames.md "Fit").

The search runs on the actual plans. ``probe(scale, chains)`` places the model at
``scale`` times the fit to width and height, sections it by the planes of
``chains`` (all chains for None) and plans them by the default planner (whatever
planner the plan is then made with), returning K_j for each. Sectioning is cheap and
K_j grows about linearly with the scale, so the search is a safeguarded secant between
the largest scale known to fit and the smallest known to overflow: it probes only the
chains that overflowed at the fit to size (the ones at risk), each probe stopping at the
first that still overflows, and confirms the result on every chain at the end (K_j need
not be monotonic in the scale; a chain that overflows there joins the chains at risk).
The scale never drops below FIT_MIN_FILL of the size fit: the model still fills at
least half the display's width or height, and when even that overflows the plan
says so rather than shrinking the model to nothing.

``BudgetSearch`` is that search on one turned model: its probe sections only the faces
near the planes asked for and remembers every chain it planned, and when the centred
model overflows even at the smallest scale it tries the model shifted across, then the
overflowing chains on their seen region (docs/frames.md "Fit").
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import (
    DEFAULT_PLANNER,
    ChainCurve,
    Progress,
    curve_particle_counts,
)
from chainfold.planner.display.chain_plans import report as report_progress
from chainfold.planner.display.face_spans import FaceSpans
from chainfold.planner.display.placement import transform_vertices
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.sections import iter_chain_curves, wall_curves
from chainfold.planner.display.slicing import bounding_diagonal
from chainfold.planner.notices import Notice
from chainfold.planner.plan_figures import PlanFit

__all__ = [
    "BudgetFit",
    "BudgetSearch",
    "FitReport",
    "Probe",
    "fit_to_budget",
    "size_report",
]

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


@dataclass(frozen=True)
class BudgetFit:
    """What ``BudgetSearch`` found: ``scale`` (relative to the fit to width and height),
    ``matrix`` (4, 4) from file coordinates to display mm (the shift across included),
    ``vertices`` (n, 3) the model placed by it, ``report`` how it was scaled and what binds,
    ``curves`` every chain's curve there in chain order (by the search's fill; a chain's
    seen region when it is planned on that)."""

    scale: float
    matrix: np.ndarray
    vertices: np.ndarray
    report: FitReport
    curves: tuple[ChainCurve, ...]


class BudgetSearch:
    """The fit to the particle budget of one turned model (``fit_to_budget`` on its plans).

    ``loaded``: the model (a LoadedMesh: its mesh's vertices in file units and faces),
    turned and sized by ``frame`` (placement.PlacementFrame) for ``placement``; the chains'
    curves are made by ``fill`` and counted by the default planner (whatever planner the
    plan is then made with). ``run`` gives the search's BudgetFit, ``run_seen`` the one
    with the overflowing chains planned on their seen region.

    Every chain is sectioned and planned at most once per (shift, scale): its curve and
    K_j are kept (``known``), so the search's confirmation on every chain plans only the
    chains its probes did not, and a later probe at a scale already seen plans nothing.
    A probe of a few chains sections only the faces that reach their planes (the
    display x of a vertex is s * xi + t(s), with xi fixed by the turn, so each face's
    span of xi is found once), of the model placed whole at that scale: the section's
    tolerance and the gap that counts as closed are the whole model's, so a chain's
    curve is exactly the one a section of the whole mesh gives (tests/planner/display/
    test_fit_speed.py). When even the smallest scale overflows with the model centred,
    the search runs again with the model shifted across by a fraction of the pitch (a
    plane through a vase's axis or a roof's ridge is its costliest section;
    docs/frames.md "Fit").

    ``progress`` (chain_plans.Progress) is told "fitting to the particle budget" before
    each chain a probe plans (fraction 0: the search's length is not known beforehand),
    so a progress that raises stops the search within one chain's sectioning and walk.
    """

    def __init__(self, loaded, placement, frame, settings, fill, progress=None) -> None:
        self.loaded, self.placement, self.frame = loaded, placement, frame
        self.settings, self.fill = settings, fill
        self.progress: Progress | None = progress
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

    def _fit(self, scale: float, report: FitReport, curves) -> BudgetFit:
        return BudgetFit(scale, self._matrix(scale), self._vertices(scale), report, curves)

    def probe(self, scale: float, chains: Sequence[int] | None, stop: bool) -> dict[int, int]:
        """{chain: K_j} at ``scale`` for ``chains`` in that order (all for None), up to the
        first that overflows when ``stop`` (planner.display.fit.Probe)."""
        n = self.settings.particles_per_chain
        known = self.known.setdefault((self.shift, scale), {})
        order = range(len(self.xs)) if chains is None else [int(j) for j in chains]
        fresh = self._curves(scale, [j for j in order if j not in known])
        counts = {}
        for j in order:
            report_progress(self.progress, 0.0, "fitting to the particle budget")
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

    def run_seen(self, shift: float) -> BudgetFit:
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
        return self._fit(scale, report, curves)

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

    def run(self, shifts: Sequence[float] | None = None) -> BudgetFit:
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
        return self._fit(scale, report, curves)
