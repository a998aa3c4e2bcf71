"""chainfold.planner.plan_curve against the brute-force reference walker on generated curves.

Both must give the same folds, the same triangles and the same end triangle, or reject the same
curves for the same reason. The generators are biased onto the lattice (see walk_generators);
`test_the_comparison_is_sensitive` shows that the comparison does notice a walker that offsets to
the LEFT or counts a crossing at the last point.
"""

from __future__ import annotations

import collections

import numpy as np
import pytest
import reference_walk
from hypothesis import HealthCheck, assume, given, settings
from support.walk_lattice import EDGE, curve
from walk_comparison import Comparison, compare, describe
from walk_generators import GENERATORS, fine_lattice_walk, random_frame, to_uv, well_separated
from walk_strategies import descending_curves, edge_lengths, lattice_walks, placed, starts

#: Curves per generator in the seeded bulk run (one run per generator).
BULK_CURVES = 2000
#: At most this share of a generator's curves may be dropped as near misses.
MAX_FILTERED = 0.2
#: Least shares of planned and of rejected curves per generator (the rest: the other outcome).
LEAST_SHARES = {"rung_line_curve": (0.1, 0.3), "reversal_curve": (0.2, 0.2)}


def _run(generator, seed: int, count: int):
    rng = np.random.default_rng(seed)
    tally: collections.Counter[str] = collections.Counter()
    mismatches: list[str] = []
    for _ in range(count):
        xy = generator(rng)
        if not well_separated(xy):
            tally["filtered"] += 1
            continue
        edge, start = random_frame(rng)
        points = to_uv(xy, edge, start)
        result = compare(points, edge)
        tally[result.outcome] += 1
        tally["particles"] += result.particles
        if result.mismatch is not None:
            mismatches.append(describe(points, edge, result))
    return tally, mismatches


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GENERATORS))
def test_planner_matches_reference_on_generated_curves(name):
    tally, mismatches = _run(GENERATORS[name], seed=sum(map(ord, name)), count=BULK_CURVES)
    print(f"{name}: {dict(tally)}")
    assert not mismatches, f"{len(mismatches)} disagreements, first:\n" + "\n".join(mismatches[:3])
    assert tally["degenerate"] == 0
    assert tally["filtered"] <= MAX_FILTERED * BULK_CURVES
    compared = tally["planned"] + tally["rejected"]
    assert compared >= (1 - MAX_FILTERED) * BULK_CURVES
    assert tally["particles"] > tally["planned"]  # planned curves fold 1+ particles on average
    least_planned, least_rejected = LEAST_SHARES.get(name, (0.7, 0.0))
    assert tally["planned"] >= least_planned * compared
    assert tally["rejected"] >= least_rejected * compared


def _check(points, edge) -> None:
    result: Comparison = compare(points, edge)
    assert result.mismatch is None, describe(points, edge, result)
    assert result.outcome != "degenerate"


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(lattice_walks(), edge_lengths, starts)
def test_planner_matches_reference_on_lattice_walks(xy, edge, start):
    assume(well_separated(xy))
    _check(placed(xy, edge, start), edge)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(descending_curves(), edge_lengths, starts)
def test_planner_matches_reference_on_descending_curves(xy, edge, start):
    assume(well_separated(xy))
    _check(placed(xy, edge, start), edge)


def test_repeated_points_are_one_point():
    # A drop of 2.5 h with its points doubled (and S0 tripled) plans like the plain drop.
    points = curve([(0.5, 0), (0.5, 0), (0.5, 0), (0.5, 1.2), (0.5, 1.2), (0.5, 2.5), (0.5, 2.5)])
    _check(points, EDGE)
    assert "".join(reference_walk.reference_plan(points, EDGE).folds) == "RLLR"


def test_long_lattice_walk():
    # One long walk (hundreds of segments) to cover many erasures in one plan.
    rng = np.random.default_rng(7)
    walks = [fine_lattice_walk(rng, steps=200) for _ in range(5)]
    walks = [xy for xy in walks if well_separated(xy)]
    assert len(walks) >= 3
    for xy in walks:
        _check(to_uv(xy, 10.0, np.array([5.0, 0.0])), 10.0)


@pytest.mark.parametrize(
    ("setting", "value"), [("OFFSET", -reference_walk.OFFSET), ("END_BACKOFF", 0.0)]
)
def test_the_comparison_is_sensitive(monkeypatch, setting, value):
    # A reference that offsets to the left, or one that lets the crossing at the last point
    # count, must disagree with the planner on many lattice walks.
    monkeypatch.setattr(reference_walk, setting, value)
    _, mismatches = _run(GENERATORS["fine_lattice_walk"], seed=3, count=200)
    assert len(mismatches) > 20
