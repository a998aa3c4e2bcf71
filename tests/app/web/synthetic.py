"""Display plans made with plan_curve on synthetic curves, for tests that need no mesh.

Chain j's curve is the wall line with a smooth bump of depth ``depth`` mm centred
on the display, so neighbouring chains differ and the plan has both fold sides.
"""

from __future__ import annotations

import numpy as np

from chainfold.planner import plan_curve
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings


def bump_curve(settings: DisplaySettings, x: float, depth: float) -> np.ndarray:
    """(m, 2) curve from S0 down to (s + l/2, -H) with a bump out of the wall."""
    u0 = settings.start_point[0]
    v = np.linspace(0.0, -settings.height, 41)
    half_width = max(settings.width / 2, 1.0)
    across = max(0.0, 1.0 - (x / half_width) ** 2)
    along = np.sin(np.pi * v / -settings.height) ** 2
    return np.column_stack([u0 + depth * across * along, v])


def synthetic_plan(settings: DisplaySettings | None = None, depth: float = 60.0) -> DisplayPlan:
    """A DisplayPlan whose chains follow bump curves; every particle role is 'curve'."""
    settings = settings or DisplaySettings(chains=6, pitch=25.0, height=200.0)
    chains = []
    for j, x in enumerate(settings.chain_x()):
        curve = bump_curve(settings, float(x), depth)
        plan = plan_curve(curve, settings.edge_length)
        pose = forward(plan.folds, settings.edge_length, settings.start_point)
        chains.append(
            ChainPlan(
                index=j,
                x=float(x),
                status="ok",
                curve=curve,
                folds=plan.folds,
                roles=("curve",) * len(plan.folds),
                vertices=tuple(pose.contract_vertices()),
                error_mm=0.0,
                curve_particles=len(plan.folds),
            )
        )
    return DisplayPlan(edge_length=settings.edge_length, chains=tuple(chains), display=settings)
