"""plan_display / plan_chains: the particle rule (curve, tail, spare, K*), overflow, warnings."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from support.meshes import box

from chainfold.planner import plan_curve
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.display.edits import CurveOverride
from chainfold.planner.display.stages import chain_curves, edit_curves, plan_display
from chainfold.planner.display.summary import summarize
from chainfold.planner.errors import InputError
from chainfold.planner.files import load_mesh, plan_from_dict, plan_to_dict
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.lattice.metrics import directed_hausdorff
from chainfold.planner.plan_checks import geometry_problems, schema_problems
from chainfold.planner.plan_model import DisplaySettings

H_ROW = 10 * np.sqrt(3) / 2


def _check_particle_rule(plan, settings):
    n = settings.particles_per_chain
    ok = [c for c in plan.chains if c.status == "ok"]
    k_star = max(c.curve_particles for c in ok)
    assert plan.folded_per_chain == k_star
    for chain in plan.chains:
        assert len(chain.folds) == n
        if chain.status == "ok":
            k = chain.curve_particles
            assert chain.roles == ("curve",) * k + ("tail",) * (k_star - k) + ("spare",) * (
                n - k_star
            )
            assert chain.folded_count == k_star
            assert all(f == "S" for f in chain.folds[k_star:])
        # the vertices are forward kinematics of the folds from the bracket
        expected = forward(
            chain.folds, settings.edge_length, settings.start_point
        ).contract_vertices()
        for got, want in zip(chain.vertices, expected, strict=True):
            np.testing.assert_allclose(got, want, atol=1e-9)
    assert geometry_problems(plan) == []
    assert schema_problems(plan_to_dict(plan)) == []


def test_straight_wall_chains_fold_the_straight_descent(settings):
    # nothing in any chain plane: every curve is the wall drop from (10, 0) to (10, -100);
    # K_j counts the triangles entered before the curve's end, which is the planned
    # triangles of the curve alone plus the one it ends in
    plan = plan_display(box([500, 0, -10], [510, 5, 0]), settings)
    alone = plan_curve([[10, 0], [10, -100]], 10)
    for chain in plan.chains:
        assert chain.status == "ok" and chain.warnings == ()
        assert chain.curve_particles == len(alone.folds) + 1
        np.testing.assert_allclose(chain.curve, [[10, 0], [10, -100]])
        assert chain.folds[: len(alone.folds)] == alone.folds
    _check_particle_rule(plan, settings)


def test_shorter_curves_get_tails_and_the_rest_is_spare(settings):
    # a box only in chain 0's plane (x = -20): chain 0 is longer, chains 1 and 2 get tails
    plan = plan_display(box([-25, 0, -60], [-15, 30, -20]), settings)
    k = [c.curve_particles for c in plan.chains]
    assert k[0] > k[1] == k[2]
    assert plan.chains[1].roles.count("tail") == k[0] - k[1]
    assert plan.chains[1].roles.count("spare") == settings.particles_per_chain - k[0]
    _check_particle_rule(plan, settings)


def test_tail_continues_the_extended_plan_straight_down(settings):
    plan = plan_display(box([-25, 0, -60], [-15, 30, -20]), settings)
    chain = plan.chains[2]
    tail = [v for v, r in zip(chain.vertices, chain.roles, strict=True) if r == "tail"]
    assert (
        tail and min(t[:, 1].max() for t in tail) < -100 + H_ROW
    )  # at or below the display's bottom
    # the tail particles stay near the straight line below the curve's end (u = 10)
    assert all(abs(t[:, 0].mean() - 10) < 10 for t in tail)


def test_overflow_is_reported_never_truncated(settings):
    few = settings.with_(particles_per_chain=15)
    plan = plan_display(box([-25, 0, -60], [-15, 30, -20]), few)
    assert [c.status for c in plan.chains] == ["overflow", "overflow", "overflow"]
    for chain in plan.chains:
        assert len(chain.folds) == 15 and "S" not in chain.folds
        assert chain.curve_particles > 15
        assert (
            f"its curve needs {chain.curve_particles} particles, the chain has 15"
            in chain.warnings[-1]
        )
    assert plan.folded_per_chain == 0
    assert summarize(plan).overflows == 3 and not summarize(plan).all_fit
    assert geometry_problems(plan) == []


def test_one_overflowing_chain_takes_no_part_in_k_star(settings):
    deep = trimesh.util.concatenate([box([-25, 0, -90], [-15, 200, -10])])
    plan = plan_display(deep, settings)
    assert plan.chains[0].status == "overflow"
    assert [c.status for c in plan.chains[1:]] == ["ok", "ok"]
    assert plan.folded_per_chain == plan.chains[1].curve_particles
    _check_particle_rule(plan, settings)


def test_error_is_the_directed_hausdorff_distance(settings):
    plan = plan_display(box([-40, 0, -60], [40, 33, -20]), settings)
    for chain in plan.chains:
        covered = np.array(
            [v for v, r in zip(chain.vertices, chain.roles, strict=True) if r == "curve"]
        )
        assert chain.error_mm == pytest.approx(directed_hausdorff(chain.curve, covered), abs=0.05)


def test_small_standoff_warns_that_particles_reach_behind_the_wall(settings):
    plan = plan_display(box([500, 0, -10], [510, 5, 0]), settings.with_(standoff=2.0))
    # (the box lies beside the display: the low-relief warning says so too)
    assert [w for w in plan.extra["warnings"] if w.code == "standoff"] == [
        "standoff 2 mm is less than l/2 = 5 mm: "
        "particles of a straight descent reach behind the wall"
    ]
    other = plan_display(box([500, 0, -10], [510, 5, 0]), settings).extra["warnings"]
    assert [w.code for w in other] == ["low_relief"]


def test_replanning_from_edited_curves_needs_no_slicing(settings):
    mesh = box([-40, 0, -60], [40, 30, -20])
    curves = chain_curves(mesh.vertices, mesh.faces, settings)
    edited = [c.curve for c in curves]
    edited[1] = np.array([[10.0, 0], [40, -50], [10, -100]])
    plan = plan_chains(edited, settings)
    np.testing.assert_allclose(plan.chains[1].curve, edited[1])
    assert plan.chains[0].curve_particles == plan_chains(curves, settings).chains[0].curve_particles
    _check_particle_rule(plan, settings)
    overridden = plan_display(mesh, settings, curve_overrides={1: edited[1]})
    np.testing.assert_allclose(overridden.chains[1].curve, edited[1])


def test_a_curve_override_drops_the_warnings_of_the_section_it_replaces():
    three = DisplaySettings(chains=3, pitch=30.0, particles_per_chain=80, height=120.0)
    floating = box([-40, 20, -80], [40, 50, -30])  # off the wall: every section is bridged
    curves = chain_curves(floating.vertices, floating.faces, three)
    assert [[w.code for w in c.warnings] for c in curves] == [["bridged"]] * 3
    override = CurveOverride(
        float(three.chain_x()[1]), np.array([[10.0, 0], [40, -50], [10, -100]])
    )
    edited = edit_curves(curves, (override,), three)
    assert [[w.code for w in c.warnings] for c in edited] == [["bridged"], [], ["bridged"]]
    assert edited[1].region is None and edited[0] is curves[0]


def test_an_override_by_the_sliced_curve_itself_plans_the_chain_as_sliced():
    three = DisplaySettings(chains=3, pitch=30.0, particles_per_chain=80, height=120.0)
    mesh = box([-40, 0, -80], [40, 30, -30])
    plain = plan_display(mesh, three)
    same = plan_display(mesh, three, curve_overrides={1: plain.chains[1].curve})
    assert plan_to_dict(same) == plan_to_dict(plain)
    assert plain.chains[1].fidelity.thick_miss_mm is not None  # measured on the region


def test_plan_chains_checks_its_input(settings):
    with pytest.raises(InputError, match="a display of 3 chains needs as many curves, got 1"):
        plan_chains([np.array([[10.0, 0], [10, -100]])], settings)
    with pytest.raises(InputError, match="curve override for chain 5"):
        plan_display(box([0, 0, -1], [1, 1, 0]), settings, curve_overrides={5: np.zeros((2, 2))})


def test_progress_is_reported_from_0_to_1(settings):
    seen = []
    plan_display(
        box([-40, 0, -60], [40, 30, -20]), settings, progress=lambda f, m: seen.append((f, m))
    )
    fractions = [f for f, _ in seen]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0 and fractions == sorted(fractions)
    assert {m for _, m in seen} >= {"slicing", "chain curves", "planning", "done"}


def test_loaded_mesh_records_its_source_and_round_trips(settings):
    data = box([0, 0, 0], [40, 20, 30]).export(file_type="stl")
    loaded = load_mesh(data, name="b.stl", units="cm")
    plan = plan_display(loaded, settings)
    assert plan.source.name == "b.stl" and plan.source.sha256 == loaded.sha256
    assert plan.source.extra["unit_scale"] == 10.0 and plan.source.extra["fill"] == "bridge"
    again = plan_from_dict(plan_to_dict(plan))
    np.testing.assert_allclose(again.source.transform, plan.source.transform)
    assert [c.folds for c in again.chains] == [c.folds for c in plan.chains]
    _check_particle_rule(again, settings)


def test_default_display_plans_every_bundled_example_without_overflow():
    from chainfold.assets import bundled_names, bundled_path

    settings = DisplaySettings()
    names = bundled_names("examples")
    assert set(names) >= {"building", "head", "wave", "pyramid"}
    for name in names:
        plan = plan_display(load_mesh(bundled_path("examples", name)), settings)
        assert summarize(plan).all_fit, name
        _check_particle_rule(plan, settings)


def test_chain_curve_items_keep_their_warnings(settings):
    curves = [
        ChainCurve(j, x, np.array([[10.0, 0], [10, -100]]), ("w",))
        for j, x in enumerate(settings.chain_x())
    ]
    plan = plan_chains(curves, settings)
    assert all(c.warnings == ("w",) for c in plan.chains)
