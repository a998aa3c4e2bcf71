"""The strip planner keeps features thinner than a particle (docs/planning.md "The strip
planner"), and ``planner="paper"`` is exactly the seed paper's walk on every chain.

Primitives are built in the display frame (mm, Y out of the wall, Z up) with l = 10,
H = 300: each has a feature at most 0.2 l thick that the paper's walk erases. Every
chain must show its true section within l (front and thick-feature miss) with no curve
particle's centroid more than 1.5 l outside the section's region.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from support.meshes import box

from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.display.regions import boundary_curve
from chainfold.planner.display.stages import chain_curves, plan_display
from chainfold.planner.lattice.walk import plan_curve
from chainfold.planner.plan_checks import geometry_problems
from chainfold.planner.plan_model import DisplaySettings

L = 10.0
SETTINGS = DisplaySettings(
    chains=3, pitch=20.0, edge_length=L, height=300.0, particles_per_chain=300
)


def _merge(*meshes) -> trimesh.Trimesh:
    return trimesh.util.concatenate(list(meshes))


def roof_sheet():
    """A house u 0..80, v -260..-119 under a roof sheet 2 mm (0.2 l) thick reaching
    40 mm out past its front (inside lattice row 13, v -13 h .. -14 h)."""
    return _merge(box([-40, 0, -260], [40, 80, -119]), box([-40, 0, -119], [40, 120, -117]))


def balcony_slab():
    """A facade u 0..60 with a slab 2 mm thick 50 mm out at v -150."""
    return _merge(box([-40, 0, -280], [40, 60, -40]), box([-40, 60, -152], [40, 110, -150]))


def floating_bar():
    """A bar 2 mm thick and 60 mm deep, floating 30 mm in front of the wall."""
    return box([-40, 30, -101], [40, 90, -99])


def mast():
    """A block u 0..80, v -280..-150 with a mast 2 mm wide rising 100 mm from its roof."""
    return _merge(box([-40, 0, -280], [40, 80, -150]), box([-40, 49, -150], [40, 51, -50]))


def holed_sphere():
    """A sphere of radius 100 in front of the wall with a hole punched in its top."""
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=100.0)
    sphere.apply_translation([0, 100, -150])
    centres = sphere.triangles_center
    keep = ~((centres[:, 2] > -80) & (np.abs(centres[:, 0]) < 30))
    sphere.update_faces(keep)
    return sphere


def facing_sheet():
    """A single-sided sheet facing the viewer, 60 mm out from the wall, v -250..-50."""
    vertices = np.array([[-40, 60, -250], [40, 60, -250], [40, 60, -50], [-40, 60, -50]], float)
    return trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], process=False)


def slot_behind_a_tab():
    """A block u 0..100 with a slot 16 mm tall and 40 mm deep (v -188.5..-172.5, u 60..97.5),
    a tab 2.5 mm wide hanging 2 mm at its mouth and the lip below set back 2.5 mm (the
    CesiumMilkTruck's chain 5): grown by a particle, the tab would seal the slot."""
    return _merge(
        box([-40, 0, -250], [40, 97.5, -188.5]),
        box([-40, 0, -172.5], [40, 100, -100]),
        box([-40, 0, -188.5], [40, 60, -172.5]),
        box([-40, 97.5, -174.5], [40, 100, -172.5]),
    )


def body_on_a_stalk():
    """A body u 30..90, v -240..-150 held 30 mm in front of the wall by a stalk 0.3 mm thick
    (the bunny's chain 15, the cube_gears' chain 10): its back is a particle thick and open."""
    return _merge(box([-40, 30, -240], [40, 90, -150]), box([-40, 0, -168.3], [40, 30.5, -168]))


def comb(top=-100.0, period=19.0, count=6, thickness=3.0):
    """Sheets ``thickness`` thick, ``period`` apart (about 2 h), 80 mm out from the wall (the
    truss_bridge's and radio_tower's bars): grown by a whole particle each, they would
    close the gaps between them, which a viewer sees into."""
    sheets = [
        box([-40, 0, top - k * period - thickness], [40, 80, top - k * period])
        for k in range(count)
    ]
    return _merge(*sheets)


def lip():
    """A block u 0..60, v -207..-100 with a lip 2 mm thick reaching 11 mm out of its
    bottom edge (house_1's chain 12)."""
    return _merge(box([-40, 0, -207], [40, 60, -100]), box([-40, 60, -208], [40, 71, -206]))


PRIMITIVES = {
    "roof sheet": roof_sheet,
    "balcony slab": balcony_slab,
    "floating bar": floating_bar,
    "mast": mast,
    "holed sphere": holed_sphere,
    "facing sheet": facing_sheet,
    "slot behind a tab": slot_behind_a_tab,
    "body on a stalk": body_on_a_stalk,
    "comb": comb,
    "lip": lip,
}


@pytest.mark.parametrize("name", PRIMITIVES)
def test_every_chain_shows_its_thin_feature(name):
    plan = plan_display(PRIMITIVES[name](), SETTINGS)
    assert plan.extra["planner"] == "strip"
    for chain in plan.chains:
        f = chain.fidelity
        assert chain.status == "ok", (name, chain.index)
        assert f.front_miss_mm <= L, (name, chain.index, f)
        assert f.thick_miss_mm <= L, (name, chain.index, f)
        assert f.outside_mm <= 1.5 * L, (name, chain.index, f)
        assert not chain.warnings or all("bridged" in w for w in chain.warnings), chain.warnings


@pytest.mark.parametrize("name", ["roof sheet", "balcony slab", "mast", "comb"])
def test_the_paper_walk_erases_those_features(name):
    # what the strip planner is for: the paper's walk drops each of these thin features
    plan = plan_display(PRIMITIVES[name](), SETTINGS, planner="paper")
    worst = max(c.fidelity.front_miss_mm for c in plan.chains)
    assert worst > 2 * L
    assert all(any("thinner than a particle" in w for w in c.warnings) for c in plan.chains)


@pytest.mark.parametrize("name", PRIMITIVES)
def test_paper_planner_is_exactly_the_paper_walk(name):
    mesh = PRIMITIVES[name]()
    curves = chain_curves(mesh.vertices, mesh.faces, SETTINGS)
    plan = plan_chains(curves, SETTINGS, planner="paper")
    assert plan.extra["planner"] == "paper"
    n = SETTINGS.particles_per_chain
    for item, chain in zip(curves, plan.chains, strict=True):
        np.testing.assert_array_equal(chain.curve, item.curve)
        # the contract's extended plan: the curve continued straight down from its end
        length = (n + 2) * tol.EXTENSION_PER_PARTICLE * L
        walk = plan_curve(np.vstack([item.curve, item.curve[-1] + (0, -length)]), L)
        k = chain.curve_particles
        assert chain.folds[:k] == walk.folds[:k]
        folded = [f for f in chain.folds if f != "S"]
        assert tuple(folded) == walk.folds[: len(folded)]


@pytest.mark.parametrize("period", [18.0, 20.0, 24.0])
@pytest.mark.parametrize("shift", np.linspace(0.0, 1.0, 7))
def test_a_comb_of_sheets_about_2h_apart_keeps_its_gaps(period, shift):
    """Sheets 3 mm thick, more than 2 h apart, at every alignment with the lattice rows:
    each shows as a strip out along one row and back along the next, and the gaps between
    them (what a viewer sees between the sheets) stay within l of a particle."""
    h = L * np.sqrt(3.0) / 2
    plan = plan_display(comb(top=-100.0 - shift * h, period=period), SETTINGS)
    for chain in plan.chains:
        f = chain.fidelity
        assert chain.status == "ok"
        assert f.front_miss_mm <= L and f.thick_miss_mm <= L, (chain.index, f)
        assert f.outside_mm <= 1.5 * L, (chain.index, f)


def ball_on_a_rod(shift=0.0):
    """A ball 9 mm across on a rod 0.3 mm thick, 33 mm out at v -63, 10.7 mm above a bar with
    two spikes (the radio tower's chain 11), moved down by ``shift``: grown down to the next
    row the rod would share a row with the spikes' tops and close the recess between them."""
    parts = [
        box([-40, 0, -63.3], [40, 33, -63]),
        box([-40, 30, -64], [40, 39, -55]),
        box([-40, 0, -80], [40, 35, -79]),
        box([-40, 22, -79], [40, 22.3, -74]),
        box([-40, 34.7, -79], [40, 35, -74]),
    ]
    mesh = _merge(*parts)
    mesh.apply_translation([0, 0, -shift])
    return mesh


@pytest.mark.parametrize("shift", np.linspace(0.0, 1.0, 5, endpoint=False))
def test_a_ball_on_a_rod_above_a_spiked_bar_is_shown_at_every_alignment(shift):
    plan = plan_display(ball_on_a_rod(shift * L * np.sqrt(3.0) / 2), SETTINGS)
    for chain in plan.chains:
        f = chain.fidelity
        assert chain.status == "ok"
        assert f.front_miss_mm <= L and f.thick_miss_mm <= L, (chain.index, f)
        assert f.outside_mm <= 1.5 * L, (chain.index, f)


def test_a_curve_without_region_is_planned_between_curve_and_wall():
    # an edited curve has no region: the strip planner closes it behind the wall; a
    # sliver 1 mm thick out to u = 60 then shows as a strip
    curve = np.array([[10, 0], [10, -20], [60, -20], [60, -21], [10, -21], [10, -300]], float)
    settings = SETTINGS.with_(chains=1)
    strip = plan_chains([ChainCurve(0, 0.0, curve)], settings)
    paper = plan_chains([ChainCurve(0, 0.0, curve)], settings, planner="paper")
    assert strip.chains[0].fidelity.front_miss_mm <= L
    assert paper.chains[0].fidelity.front_miss_mm > 4 * L
    assert strip.chains[0].fidelity.thick_miss_mm is None  # no region: not available


@settings(max_examples=40, deadline=None)
@given(
    top=st.floats(-250, -40),
    depth=st.floats(20, 80),
    height=st.floats(20, 120),
    thickness=st.floats(0.1, 8),
    reach=st.floats(10, 80),
    at=st.floats(0, 1),
)
def test_a_sheet_out_of_a_block_is_always_shown(top, depth, height, thickness, reach, at):
    """Property: a block on the wall with a sheet 0.01 l .. 0.8 l thick sticking out of its
    front anywhere along its height: the strip planner's chain keeps the contract (forward
    kinematics, roles, K*) and shows the front within l, the block within l, every centroid
    within 1.5 l of the region."""
    bottom = max(top - height, -290.0)
    sheet_top = top - at * (top - bottom - thickness)
    region = shapely.union_all(
        [
            shapely.box(-20, -300, 10, 0),
            shapely.box(0, bottom, depth, top),
            shapely.box(depth - 1, sheet_top - thickness, depth + reach, sheet_top),
        ]
    )
    settings_ = SETTINGS.with_(chains=1)
    curve = boundary_curve(region, settings_)
    plan = plan_chains([ChainCurve(0, 0.0, curve, (), region)], settings_)
    assert geometry_problems(plan) == []
    f = plan.chains[0].fidelity
    assert f.front_miss_mm <= L and f.thick_miss_mm <= L, f
    assert f.outside_mm <= 1.5 * L, f


def test_a_region_the_strip_planner_cannot_regularise_falls_back_to_the_paper_walk(monkeypatch):
    from chainfold.planner.display import chain_plans

    def broken(*args, **kwargs):
        raise shapely.errors.GEOSException("TopologyException: side location conflict")

    mesh = roof_sheet()
    curves = chain_curves(mesh.vertices, mesh.faces, SETTINGS)
    paper = plan_chains(curves, SETTINGS, planner="paper")
    monkeypatch.setattr(chain_plans, "strip_curve", broken)
    chain_plans.MEMO.clear()  # chains of these shapes may have been planned before
    fallback = plan_chains(curves, SETTINGS)
    for a, b in zip(paper.chains, fallback.chains, strict=True):
        assert a.folds == b.folds
        assert any("planned by the paper's walk" in w for w in b.warnings)
        (fell_back,) = [w for w in b.warnings if getattr(w, "code", None) == "strip_fallback"]
        assert fell_back.fields["chain"] == b.index and "side location" in fell_back.fields["error"]


@pytest.mark.parametrize("planner", ["strip", "paper"])
def test_curve_particle_counts_are_the_plans_k_j(planner):
    from chainfold.planner.display.chain_plans import curve_particle_counts

    mesh = roof_sheet()
    curves = chain_curves(mesh.vertices, mesh.faces, SETTINGS)
    plan = plan_chains(curves, SETTINGS, planner=planner)
    counts = curve_particle_counts(curves, SETTINGS, planner=planner)
    assert counts == [c.curve_particles for c in plan.chains]


def test_a_display_without_a_model_plans_the_same_with_both_planners():
    from chainfold.planner.display.stages import wall_curves

    settings = DisplaySettings()
    curves = wall_curves(settings)
    strip = plan_chains(curves, settings)
    paper = plan_chains(curves, settings, planner="paper")
    for a, b in zip(strip.chains, paper.chains, strict=True):
        assert a.folds == b.folds and a.warnings == b.warnings == ()
        assert a.fidelity.front_miss_mm == 0 and a.fidelity.thick_miss_mm == 0
