"""The plan file of one curve (``chainfold plan-curve``): one chain, every particle a curve one."""

from __future__ import annotations

from chainfold.planner import limits
from chainfold.planner.display.chain_plans import ChainCurve, chain_plan
from chainfold.planner.lattice.walk import CurvePlan, plan_curve
from chainfold.planner.plan_model import ChainPlan, DisplayPlan

__all__ = ["single_chain_plan"]


def single_chain_plan(points, edge_length) -> tuple[DisplayPlan, CurvePlan]:
    """Plan ``points`` (M, 2) float mm, the first S0, and wrap the result as a plan file with
    one chain (index 0, x 0): K = K* = N, the particles the walk placed.

    The chain is built as a display's chains are (chain_plans.chain_plan): its curve is the
    curve as planned (repeated points removed), its error and fidelity figures the same
    measures.
    """
    curve = plan_curve(points, edge_length)
    limits.PARTICLES.check(len(curve.folds), "the planned chain")
    k = len(curve.folds)
    chain: ChainPlan = chain_plan(ChainCurve(0, 0.0, curve.points), curve, k, k, k, curve.start)
    return DisplayPlan(edge_length=curve.edge_length, chains=(chain,)), curve
