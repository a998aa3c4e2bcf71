"""The virtual chain decides a stall from its own mechanics (hardware/sim/mechanics.py,
not the planner's statics); both must agree on which plans fold."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support.mech_helpers import display_plan

from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.sim.mechanics import ChainMechanics, strap_limit_n
from chainfold.planner.files import write_profile
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.orders import make_schedule
from chainfold.planner.mechanics.paper_model import thread_force_limit_n
from chainfold.planner.mechanics.profile import HardwareProfile

session_module = pytest.importorskip("chainfold.hardware.driver.session")

RATED = HardwareProfile().with_(name="rated", sma_force_n=1.47)


def _fold_on_the_sim(plan, profile, path):
    """(folded as planned, error text) of the plan's schedule on the virtual chain."""
    write_profile(profile, path)
    chains, particles = len(plan.chains), len(plan.chains[0].folds)
    url = (
        f"chainfoldsim://?chains={chains}&particles={particles}&seed=1&speed=max"
        f"&edge={plan.edge_length:g}&profile={path}"
    )
    session = session_module.DeviceSession(url, profile=profile)
    session.connect()
    try:
        session.fold(plan)
    except DeviceFault as fault:
        return False, str(fault)
    finally:
        states = session.rig.link.port.controller.snapshot()["chains"]
        session.close()
    return [s["particles"] for s in states] == [list(c.folds) for c in plan.chains], ""


def test_the_strap_limits_agree():
    assert strap_limit_n(RATED) == pytest.approx(thread_force_limit_n(RATED))


def _sim_loads(mech: ChainMechanics, states, k: int, side: str):
    """(tension at unlock, peak at the spool) of particle ``k`` folding alone, by the
    virtual chain's own mechanics."""
    table = mech.tension_table(states, {k: side})
    hold = mech.hold_n(states)
    return max(table[0], hold), max(table.max(), hold) * mech.spool_factor(states, k)


@pytest.mark.parametrize("profile", [RATED, RATED.with_(tail_mass_g=16.0, rubber_band_n=0.05)])
@pytest.mark.parametrize("order", ["bottom-to-top", "top-to-bottom"])
def test_the_sims_loads_are_the_statics_loads(profile, order):
    # one chain state at a time, independent implementations: the sim's tension at unlock
    # and at the peak (with the shape's hold, the tail, the bands and the capstan
    # friction) against the analysis's
    plan = display_plan("RLLRLLSS", mass_g=profile.particle_mass_g)
    analysis = analyze_plan(plan, profile, order)
    assert profile.thread_friction > 0
    mech = ChainMechanics(plan.edge_length, profile)
    states = ["S"] * 8
    for r, run in enumerate(analysis.schedule):
        ((_, k),) = run.particles
        unlock, peak = _sim_loads(mech, states, k, plan.chains[0].folds[k])
        assert unlock == pytest.approx(analysis.chains[0].unlock_step_n[r], rel=1e-6)
        assert peak == pytest.approx(analysis.chains[0].step_force_n[r], rel=1e-6)
        states[k] = plan.chains[0].folds[k]


@pytest.mark.parametrize("order", ["bottom-to-top", "top-to-bottom"])
def test_a_heavy_cantilever_stalls_exactly_where_the_statics_say(order, tmp_path):
    # a horizontal strip of 21 triangles under the top fold, 13.5 g particles: bottom to top
    # the last fold needs about 21 * 23 * 0.132 / (4 cos 30) = 18 N (folds with a rated
    # wire's 31.9 N); 27 g doubles it beyond. Top to bottom every fold lifts hanging squares.
    for mass in (13.5, 27.0):
        profile = RATED.with_(particle_mass_g=mass)
        plan = display_plan("LL" + "RL" * 10, mass_g=mass)
        plan = dataclasses.replace(plan, schedule=make_schedule(plan, profile, order))
        feasible = analyze_plan(plan, profile).feasible
        folded, error = _fold_on_the_sim(plan, profile, tmp_path / "p.json")
        assert folded == feasible, (mass, order, error)
        if not folded:
            assert "STALL" in error and "a strap did not unlock" in error


@st.composite
def small_plans(draw):
    folds = "".join(draw(st.lists(st.sampled_from("LR"), min_size=2, max_size=7)))
    folds += "S" * draw(st.integers(0, 3))
    mass = draw(st.floats(5.0, 60.0))
    order = draw(st.sampled_from(["bottom-to-top", "top-to-bottom", "optimised"]))
    margin = draw(st.sampled_from([0.6, 0.9, 1.1, 1.6]))  # the straps' limit / at unlock
    return folds, mass, order, margin


@settings(
    max_examples=16, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(case=small_plans())
def test_statics_and_the_virtual_chain_agree_on_which_plans_fold(case, tmp_path):
    folds, mass, order, margin = case
    # the straps' verdict alone: a thread and a motor that never limit
    profile = RATED.with_(particle_mass_g=mass, thread_strength_n=1e6, spool_max_torque_nmm=1e9)
    plan = display_plan(folds, folds, mass_g=mass)
    plan = dataclasses.replace(plan, schedule=make_schedule(plan, profile, order))
    at_unlock = analyze_plan(plan, profile).unlock_force_n
    # straps whose limit is ``margin`` times the plan's largest tension at unlock
    profile = profile.with_(sma_force_n=profile.sma_force_n * margin * at_unlock / 31.9358)
    analysis = analyze_plan(plan, profile)
    steps = np.array([c.unlock_step_n for c in analysis.chains])
    limit = thread_force_limit_n(profile)
    if np.any(np.abs(steps[steps > 0] / limit - 1) < 0.03):
        return  # a run within 3 % of the limit is too close to call on whole counts
    folded, error = _fold_on_the_sim(plan, profile, tmp_path / "p.json")
    assert folded == analysis.feasible == (margin > 1), (folds, mass, order, error)


def _fold_then_unfold(plan, profile, path, partial=True):
    write_profile(profile, path)
    particles = len(plan.chains[0].folds)
    url = (
        f"chainfoldsim://?chains=1&particles={particles}&seed=1&speed=max"
        f"&edge={plan.edge_length:g}&profile={path}&partial-unfold={int(partial)}"
    )
    session = session_module.DeviceSession(url, profile=profile)
    session.connect()
    try:
        session.fold(plan)
        session.unfold()
        return session.rig.link.port.controller.snapshot()["chains"][0]["particles"]
    finally:
        session.close()


def test_partial_unfolding_leaves_the_folds_that_cannot_overcome_their_resistance(tmp_path):
    from chainfold.planner.mechanics.chain_frames import bracket, fold_signs
    from chainfold.planner.mechanics.statics import hold_forces

    # without resistance every fold that gravity pulls opens, one after another, until
    # the chain hangs straight; with 0.1 N of resistance (an assumed figure) a fold whose
    # opening force stays below it is left folded, as the paper saw
    plan = display_plan("LLLLSS")
    free = HardwareProfile()
    assert _fold_then_unfold(plan, free, tmp_path / "p.json", partial=False) == ["S"] * 6
    assert _fold_then_unfold(plan, free, tmp_path / "p.json") == ["S"] * 6
    stiff = free.with_(unfold_resistance_n=0.1)
    left = _fold_then_unfold(plan, stiff, tmp_path / "p.json")
    kept = [k for k, s in enumerate(left) if s != "S"]
    assert kept, left
    # every fold left is one whose opening force (the statics' holding force of the shape
    # left) is within its resistance
    sign = fold_signs(left)
    b0, r0 = bracket(plan.display.start_point, plan.edge_length)
    weight = np.full(len(left), free.particle_weight_n)
    hold = hold_forces(sign, weight, plan.edge_length, b0, r0)
    assert np.all(hold[kept] <= 0.1)
    # rubber bands strong enough straighten everything
    banded = stiff.with_(rubber_band_n=1.0)
    assert _fold_then_unfold(plan, banded, tmp_path / "p.json") == ["S"] * 6


def test_the_top_fold_of_a_light_zigzag_stalls_below_its_force(tmp_path):
    # the property above once found particle 0 of 'LRLRLRLS' (5 g, bottom to top) folding
    # on the virtual chain with straps below the swing's peak (0.543 N): rightly so, the
    # strap only moves the hinge past dead centre, against the tension at unlock. Both
    # the statics and the virtual chain now judge it there: it stalls with straps below
    # its tension at unlock and folds with straps between that and the peak.
    folds, mass, order = "LRLRLRLS", 5.0, "bottom-to-top"
    profile = RATED.with_(particle_mass_g=mass)
    plan = display_plan(folds, folds, mass_g=mass)
    plan = dataclasses.replace(plan, schedule=make_schedule(plan, profile, order))
    analysis = analyze_plan(plan, profile)
    at_unlock, peak = analysis.unlock_force_n, analysis.peak_force_n
    assert analysis.chains[0].unlock_run == analysis.chains[0].peak_run == len(folds) - 2
    assert at_unlock < 0.9 * peak  # the top fold's swing peaks well above its start
    for limit, folds_ok in ((0.9 * at_unlock, False), ((at_unlock + peak) / 2, True)):
        straps = profile.with_(sma_force_n=profile.sma_force_n * limit / 31.9358)
        assert analyze_plan(plan, straps).feasible is folds_ok
        folded, error = _fold_on_the_sim(plan, straps, tmp_path / "p.json")
        assert folded is folds_ok, error
        if not folds_ok:
            assert "STALL" in error


def test_a_swing_beyond_the_threads_strength_stalls_past_the_unlock(tmp_path):
    # rigid straight particles below the top fold swing out as an arm: the strap unlocks
    # (little tension at 0 degrees), the swing's peak then needs more than the thread
    # holds. The statics say so, and the virtual chain stalls with its strap unlocked.
    plan = display_plan("L" + "S" * 20)
    rigid = RATED.with_(straight_particles="rigid", spool_max_torque_nmm=1e9)
    analysis = analyze_plan(plan, rigid, "top-to-bottom")
    assert analysis.strap_within_limit and analysis.thread_within_limit
    weak = rigid.with_(thread_strength_n=0.5 * analysis.peak_force_n)
    assert analysis.unlock_force_n < weak.thread_strength_n
    judged = analyze_plan(plan, weak, "top-to-bottom")
    assert judged.strap_within_limit and not judged.thread_within_limit and not judged.feasible
    plan = dataclasses.replace(plan, schedule=judged.schedule)
    folded, error = _fold_on_the_sim(plan, weak, tmp_path / "p.json")
    assert not folded and "STALL" in error
    folded, error = _fold_on_the_sim(plan, rigid, tmp_path / "p.json")
    assert folded, error
