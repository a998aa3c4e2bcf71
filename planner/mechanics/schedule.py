"""Fold schedules: which particles each motor run folds, and the rules a schedule obeys.

A schedule is a tuple of ``MotorRun``; each run folds a set of (chain, particle)
pairs together. All chains share one motor, so every run must fold the same
number of particles in every chain that folds (docs/plan-file.md "Roles"). Overflow
chains take no part. ``schedule_problems`` is the one check of these rules; the
fold orders that make schedules are in ``planner.mechanics.orders``.
"""

from __future__ import annotations

import numpy as np

from chainfold.planner.errors import InputError
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, Fold, MotorRun

__all__ = [
    "fold_run_matrix",
    "folded_indices",
    "folding_chains",
    "mixed_side_chains",
    "schedule_from_orders",
    "schedule_problems",
    "unequal_fold_counts",
    "validate_schedule",
]


def folded_indices(chain: ChainPlan) -> np.ndarray:
    """(K,) int: the indices of the chain's folded ('L'/'R') particles, top first."""
    return np.array([k for k, f in enumerate(chain.folds) if f != "S"], dtype=np.int64)


def folding_chains(plan: DisplayPlan) -> list[ChainPlan]:
    """The chains that fold (they fit); InputError unless all fold the same number."""
    chains = [c for c in plan.chains if c.fits]
    problem = unequal_fold_counts(chains)
    if problem:
        raise InputError(problem)
    return chains


def unequal_fold_counts(chains) -> str | None:
    """The one-motor rule: every chain that folds folds the same number of particles.

    ``chains``: the plan's chains that fit. None when they agree, else the line that
    lists each chain's count (the one wording, for the planner, the schedule checks and
    the driver)."""
    counts = {c.index: c.folded_count for c in chains}
    if len(set(counts.values())) <= 1:
        return None
    listing = ", ".join(f"chain {j}: {n}" for j, n in counts.items())
    return (
        f"chains fold different numbers of particles ({listing}); "
        "one motor needs the same number in every chain"
    )


def schedule_from_orders(chain_indices, orders: np.ndarray, batches=None) -> tuple[MotorRun, ...]:
    """Motor runs from per-chain fold orders.

    chain_indices : (C,) plan chain indices. orders : (C, K) int, row c the order in
    which chain c folds its particles. batches : sizes of consecutive runs (sum K);
    None folds one particle per chain per run.
    """
    orders = np.asarray(orders, dtype=np.int64)
    count = orders.shape[1] if orders.ndim == 2 else 0
    sizes = [1] * count if batches is None else [int(b) for b in batches]
    if sum(sizes) != count or any(b < 1 for b in sizes):
        raise InputError(f"batch sizes {sizes} do not split {count} folds")
    runs, start = [], 0
    for size in sizes:
        runs.append(
            MotorRun(
                tuple(
                    (int(j), int(orders[row, step]))
                    for row, j in enumerate(chain_indices)
                    for step in range(start, start + size)
                )
            )
        )
        start += size
    return tuple(runs)


def schedule_problems(plan: DisplayPlan, schedule=None) -> list[str]:
    """Every way ``schedule`` breaks the fold rules, one line each (empty: it is valid).

    The rules: every run names existing particles of chains that fit, folds no
    straight ('S') particle and none twice, and folds the same number (at least 1)
    of particles in every such chain (one motor); every folded particle of every
    chain that fits is folded exactly once; all those chains fold the same number.
    Any mix of 'L' and 'R' particles per chain and run is allowed: the strap circuit
    feeds each folder's strap on its own (docs/hardware.md "The strap circuit").
    ``schedule`` defaults to the
    plan's effective schedule. This is the one implementation of these rules:
    ``validate_schedule``, ``chainfold validate`` and the device driver all use it.
    """
    schedule = plan.effective_schedule() if schedule is None else tuple(schedule)
    chains = {c.index: c for c in plan.chains if c.fits}
    overflow = {c.index for c in plan.chains} - set(chains)
    problems: list[str] = []
    unequal = unequal_fold_counts(chains.values())
    if unequal:
        problems.append(unequal)
    seen: set[tuple[int, int]] = set()
    for r, run in enumerate(schedule):
        per_chain = dict.fromkeys(chains, 0)
        for j, k in run.particles:
            if j in overflow:
                problems.append(f"run {r}: chain {j} is an overflow chain and does not fold")
            elif j not in chains:
                problems.append(f"run {r}: there is no chain {j}")
            elif not 0 <= k < len(chains[j].folds):
                problems.append(f"run {r}: chain {j} has no particle {k}")
            elif chains[j].folds[k] == Fold.S:
                problems.append(f"run {r}: particle {k} of chain {j} is straight ('S')")
            elif (j, k) in seen:
                problems.append(f"run {r}: particle {k} of chain {j} is folded twice")
            else:
                seen.add((j, k))
                per_chain[j] += 1
        if per_chain and (len(set(per_chain.values())) > 1 or not any(per_chain.values())):
            listing = ", ".join(f"chain {j}: {n}" for j, n in per_chain.items())
            problems.append(
                f"run {r} must fold the same number (at least 1) of particles in every chain "
                f"({listing})"
            )
    for j, chain in chains.items():
        missing = [int(k) for k in folded_indices(chain) if (j, int(k)) not in seen]
        if missing:
            problems.append(
                f"the schedule leaves {len(missing)} folded particle(s) of chain {j} unfolded "
                f"(first: {missing[0]})"
            )
    return problems


def validate_schedule(plan: DisplayPlan, schedule) -> None:
    """Raise InputError with the first of ``schedule_problems`` (see there for the rules)."""
    problems = schedule_problems(plan, schedule)
    if problems:
        raise InputError(problems[0])


def mixed_side_chains(plan: DisplayPlan, run: MotorRun) -> list[int]:
    """The chains in which ``run`` folds both 'L' and 'R' particles (sorted): a
    description of the run (every such mix is allowed), not a rule."""
    folds = {c.index: c.folds for c in plan.chains}
    sides: dict[int, set[str]] = {}
    for j, k in run.particles:
        if j in folds and 0 <= k < len(folds[j]) and folds[j][k] != Fold.S:
            sides.setdefault(j, set()).add(folds[j][k])
    return sorted(j for j, s in sides.items() if len(s) > 1)


def fold_run_matrix(chain_indices, length: int, schedule) -> np.ndarray:
    """(C, N) int: the run in which each particle of each chain folds, -1 for never."""
    rows = {j: row for row, j in enumerate(chain_indices)}
    matrix = np.full((len(rows), length), -1, dtype=np.int64)
    for r, run in enumerate(schedule):
        for j, k in run.particles:
            matrix[rows[j], k] = r
    return matrix
