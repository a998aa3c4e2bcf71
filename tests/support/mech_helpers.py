"""Helpers of the mechanics tests: small hand-made plans and synthetic displays."""

from __future__ import annotations

import numpy as np

from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings

L = 10.0
H = L * np.sqrt(3) / 2
S0 = np.array([10.0, 0.0])  # s = l/2, so S0 = (s + l/2, 0)
MASS_G = 4.5
W = MASS_G / 1000 * 9.81  # one particle's weight in N


def chain_plan(index: int, folds: str, status: str = "ok", x: float = 0.0) -> ChainPlan:
    """A chain with the given folds ('L'/'R'/'S'), roles from them, vertices from kinematics;
    ``x`` its place on the wall."""
    pose = forward(tuple(folds), L, S0)
    roles = tuple("spare" if f == "S" else "curve" for f in folds)
    return ChainPlan(
        index=index,
        x=x,
        status=status,
        curve=np.array([S0, S0 - [0, L]]),
        folds=tuple(folds),
        roles=roles,
        vertices=tuple(pose.contract_vertices()),
        error_mm=0.0,
    )


def display_plan(*folds: str, statuses=None, schedule=None, mass_g: float = MASS_G):
    """A display plan of one chain per ``folds`` string (all the same length)."""
    statuses = statuses or ["ok"] * len(folds)
    settings = DisplaySettings(
        chains=len(folds),
        pitch=20.0,
        edge_length=L,
        particles_per_chain=len(folds[0]),
        height=100.0,
        particle_mass_g=mass_g,
    )
    pitch = settings.pitch
    chains = tuple(  # x_j = (j - (C - 1) / 2) pitch, the chains centred on the wall
        chain_plan(j, f, s, (j - (len(folds) - 1) / 2) * pitch)
        for j, (f, s) in enumerate(zip(folds, statuses, strict=True))
    )
    return DisplayPlan(edge_length=L, chains=chains, display=settings, schedule=schedule)


def wavy_display(chains: int = 4, particles: int = 40, height: float = 100.0) -> DisplayPlan:
    """A display planned by the lead's pipeline from synthetic bump curves."""
    from chainfold.planner.display.chain_plans import plan_chains

    settings = DisplaySettings(
        chains=chains, pitch=20.0, edge_length=L, particles_per_chain=particles, height=height
    )
    s0 = settings.start_point
    curves = []
    for j in range(chains):
        v = np.linspace(0, -height, 40)
        amp = 0.2 * height * np.sin(np.pi * j / max(chains - 1, 1))
        curves.append(np.column_stack([s0[0] + amp * np.sin(np.pi * -v / height) ** 2, v]))
    return plan_chains(curves, settings)
