"""One ChainPlan builder (planner.display.chain_plans.chain_plan) for a display's chains and
``chainfold plan-curve``'s one chain, worked by hand on straight descents: a straight
descent's particles advance half a triangle height h each, folding R L L R ...
(docs/planning.md "The walk")."""

import numpy as np
import pytest

from chainfold.planner.display.chain_plans import ChainCurve, chain_plan
from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.files import plan_to_dict
from chainfold.planner.lattice.metrics import lattice_hausdorff
from chainfold.planner.lattice.walk import plan_curve
from chainfold.planner.plan_checks import plan_problems

L = 10.0
H = L * np.sqrt(3) / 2  # triangle height h


@pytest.fixture(scope="module")
def descent():
    """The walk of a straight descent of 6 h from S0 = (10, 0): 11 particles."""
    walk = plan_curve(np.array([[10.0, 0.0], [10.0, -6 * H]]), L)
    assert walk.folds == ("R", "L", "L", "R", "R", "L", "L", "R", "R", "L", "L")
    return walk


def _chain(walk, k, k_star, n):
    return chain_plan(ChainCurve(2, 50.0, walk.points), walk, k, k_star, n, walk.start)


def test_a_chain_that_fits_folds_k_star_and_hangs_its_spares(descent):
    chain = _chain(descent, 4, 4, 6)
    assert chain.status == "ok" and chain.index == 2 and chain.x == 50.0
    assert chain.folds == ("R", "L", "L", "R", "S", "S")
    assert chain.roles == ("curve",) * 4 + ("spare",) * 2
    assert chain.curve_particles == 4 and len(chain.vertices) == 6


def test_a_chain_shorter_than_k_star_folds_tail_particles(descent):
    chain = _chain(descent, 3, 4, 6)
    assert chain.folds == ("R", "L", "L", "R", "S", "S")
    assert chain.roles == ("curve",) * 3 + ("tail",) + ("spare",) * 2


def test_a_chain_over_its_budget_overflows_on_its_first_n_particles(descent):
    chain = _chain(descent, 5, 5, 4)
    assert chain.status == "overflow"
    assert chain.folds == ("R", "L", "L", "R") and chain.roles == ("curve",) * 4
    assert [w.code for w in chain.warnings] == ["overflow"]


def test_the_error_is_the_curve_miss_of_the_curve_particles(descent):
    # four curve particles reach 2 h down; the curve ends 6 h down: it misses by 4 h
    chain = _chain(descent, 4, 4, 6)
    assert chain.error_mm == pytest.approx(4 * H)
    assert chain.fidelity.curve_miss_mm == chain.error_mm
    assert chain.fidelity.worst_point.tolist() == pytest.approx([10.0, -6 * H])
    assert [w.code for w in chain.warnings] == ["miss"]  # by more than l


def test_plan_curve_builds_its_chain_as_a_display_does():
    # 2.5 h: four particles reach 2 h, the curve's end lies h / 2 below them
    plan, _ = single_chain_plan([[10, 0], [10, -2.5 * H]], L)
    chain = plan.chains[0]
    assert chain.folds == ("R", "L", "L", "R") and chain.roles == ("curve",) * 4
    assert chain.error_mm == pytest.approx(H / 2)
    assert chain.fidelity is not None and chain.fidelity.curve_miss_mm == chain.error_mm
    assert plan_problems(plan_to_dict(plan)) == []  # what `chainfold validate` checks


@pytest.mark.parametrize(
    "points, edge",
    [
        ([[10, 0], [16, -2 * H], [10, -5 * H]], L),
        ([[5, 0], [40, -30], [5, -60], [50, -100]], 8.0),
    ],
)
def test_the_error_is_the_directed_hausdorff_distance_to_the_cells(points, edge):
    plan, walk = single_chain_plan(points, edge)
    chain = plan.chains[0]
    assert chain.error_mm > 0
    assert chain.error_mm == lattice_hausdorff(walk.points, walk.cells, walk.lattice)
