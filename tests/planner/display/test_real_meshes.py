"""Every real mesh ($CHAINFOLD_MESHES) loads, slices and plans (skipped without the folder)."""

from __future__ import annotations

import numpy as np
import pytest
from support.meshes import ABSENT, MESHES, REAL_MESHES

from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import chain_curves, place_model, plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.lattice.walk import plan_curve
from chainfold.planner.plan_checks import geometry_problems
from chainfold.planner.plan_model import DisplaySettings

pytestmark = pytest.mark.skipif(not REAL_MESHES, reason=ABSENT)


@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_real_mesh_loads_slices_and_plans(name):
    loaded = load_mesh(MESHES / name)
    plan = plan_display(loaded, DisplaySettings())
    assert len(plan.chains) == 24
    for chain in plan.chains:
        assert chain.status in ("ok", "overflow")
        if chain.status == "overflow":
            assert any("overflow" in w for w in chain.warnings)
        assert chain.curve[:, 0].min() >= DisplaySettings().start_point[0] - 1e-6
    assert geometry_problems(plan) == []


#: The goals of docs/plan-file.md "Fidelity" for a chain that fits, in units of l.
FRONT_GOAL, THICK_GOAL, OUTSIDE_GOAL = 1.0, 1.0, 1.5


#: Models that miss the goals with the defaults (docs/defaults.md); the chains say why in
#: their warnings. None since the fidelity2 branch: the truck's slot, the bunny's and
#: cube_gears' bodies on thin necks, the truss bridge's and the radio tower's bars now meet
#: them (tests/planner/display/test_strip_planner.py has a primitive of each case).
DEFAULT_MISSES: dict[str, str] = {}


@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_real_mesh_fidelity_with_defaults(request, name):
    """Default settings, strip planner: every chain that fits follows its true section
    (front and thick-feature miss within l, centroids within 1.5 l of the region), every
    chain that misses by more than l says why, and the figures are printed per model."""
    if name in DEFAULT_MISSES:
        request.applymarker(pytest.mark.xfail(reason=DEFAULT_MISSES[name], strict=False))
    settings = DisplaySettings()
    l = settings.edge_length
    plan = plan_display(load_mesh(MESHES / name), settings)
    assert plan.extra["planner"] == "strip"
    fits = [c for c in plan.chains if c.fits]
    for chain in plan.chains:
        f = chain.fidelity
        assert f.curve_miss_mm == pytest.approx(chain.error_mm)
        if max(f.front_miss_mm, f.curve_miss_mm) > l:
            assert any("overflow" in w or "misses its section" in w for w in chain.warnings)

    def worst(key):
        return max((getattr(c.fidelity, key) / l for c in fits), default=0.0)

    front, thick, outside = worst("front_miss_mm"), worst("thick_miss_mm"), worst("outside_mm")
    print(
        f"\n{name}: {len(fits)} of {len(plan.chains)} chains fit; over them worst front miss "
        f"{front:.2f} l, thick-feature miss {thick:.2f} l, outside the region {outside:.2f} l"
    )
    assert front <= FRONT_GOAL and thick <= THICK_GOAL and outside <= OUTSIDE_GOAL


#: Models whose every chain the strip planner cannot yet bring within the goals, and why.
KNOWN_MISSES: dict[str, str] = {}


@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_real_mesh_fidelity_with_a_budget_every_chain_fits(request, name):
    """The planner on every chain, apart from the fit: N = 1000 particles, so none
    overflows. Every chain within the goals, but for the models KNOWN_MISSES names."""
    if name in KNOWN_MISSES:
        request.applymarker(pytest.mark.xfail(reason=KNOWN_MISSES[name], strict=False))
    settings = DisplaySettings(particles_per_chain=1000)
    l = settings.edge_length
    plan = plan_display(load_mesh(MESHES / name), settings)
    assert all(c.fits for c in plan.chains)
    for chain in plan.chains:
        f = chain.fidelity
        assert f.front_miss_mm <= FRONT_GOAL * l, (chain.index, f)
        assert f.thick_miss_mm <= THICK_GOAL * l, (chain.index, f)
        assert f.outside_mm <= OUTSIDE_GOAL * l, (chain.index, f)


@pytest.mark.parametrize("name", REAL_MESHES or ["none"])
def test_paper_planner_is_exactly_the_paper_walk_on_real_models(name):
    """--planner paper: every chain's folds are the seed paper's walk of its curve extended
    straight down (CONTRACT "Particles of a display"), whatever the model."""
    settings = DisplaySettings()
    loaded = load_mesh(MESHES / name)
    placed = place_model(loaded, Placement(), settings)
    curves = chain_curves(placed.vertices, placed.faces, settings)
    plan = plan_chains(curves, settings, planner="paper")
    length = (settings.particles_per_chain + 2) * tol.EXTENSION_PER_PARTICLE * settings.edge_length
    for item, chain in zip(curves, plan.chains, strict=True):
        extended = np.vstack([item.curve, item.curve[-1] + (0, -length)])
        walk = plan_curve(extended, settings.edge_length)
        folded = tuple(f for f in chain.folds if f != "S")
        assert folded == walk.folds[: len(folded)], chain.index
        assert chain.curve is item.curve or np.array_equal(chain.curve, item.curve)
