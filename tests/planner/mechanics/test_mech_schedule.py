"""Fold orders, the shared-motor rule, validation, and the optimised order."""

from __future__ import annotations

import numpy as np
import pytest
from support.mech_helpers import S0, L, W, display_plan, wavy_display

from chainfold.planner.errors import InputError
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.bridges import SIDE_CODES, heated_codes
from chainfold.planner.mechanics.chain_frames import bracket, fold_signs
from chainfold.planner.mechanics.electrics import max_particles_per_chain
from chainfold.planner.mechanics.fold_order import best_orders, order_step_forces
from chainfold.planner.mechanics.fold_time import latch_plans, plan_sides
from chainfold.planner.mechanics.orders import FoldOrder, make_schedule, parse_order
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.mechanics.schedule import (
    folded_indices,
    mixed_side_chains,
    schedule_from_orders,
    validate_schedule,
)
from chainfold.planner.mechanics.statics import display_mechanics, group_forces
from chainfold.planner.plan_model import MotorRun

PROFILE = HardwareProfile()


@pytest.fixture(scope="module")
def wavy():
    return wavy_display(chains=4, particles=40, height=100.0)


def test_bottom_to_top_is_the_plan_files_default(wavy):
    assert make_schedule(wavy, PROFILE, "bottom-to-top") == wavy.default_schedule()
    assert make_schedule(wavy, PROFILE, FoldOrder.PLAN) == wavy.default_schedule()


def test_top_to_bottom_reverses_it(wavy):
    down = make_schedule(wavy, PROFILE, "top-to-bottom")
    assert down == tuple(reversed(wavy.default_schedule()))


def test_plan_order_uses_the_plans_own_schedule():
    own = (MotorRun(((0, 0), (1, 1))), MotorRun(((0, 1), (1, 0))))
    plan = display_plan("LRS", "RLS", schedule=own)
    assert make_schedule(plan, PROFILE, "plan") == own


def test_overflow_chains_do_not_fold():
    plan = display_plan("LRS", "LLL", statuses=["ok", "overflow"])
    assert make_schedule(plan, PROFILE, "bottom-to-top") == (
        MotorRun(((0, 1),)),
        MotorRun(((0, 0),)),
    )


def test_parse_order_lists_the_choices():
    assert parse_order("Top_To_Bottom") is FoldOrder.TOP_TO_BOTTOM
    with pytest.raises(InputError, match="choose one of: plan, bottom-to-top"):
        parse_order("sideways")


@pytest.mark.parametrize(
    ("runs", "message"),
    [
        ([[(0, 0), (1, 0)], [(0, 1)], [(1, 1)]], "run 1 must fold the same number"),
        ([[(0, 0), (1, 0)], [(0, 0), (1, 1)]], "particle 0 of chain 0 is folded twice"),
        ([[(0, 2), (1, 0)]], "particle 2 of chain 0 is straight"),
        ([[(0, 7), (1, 0)]], "chain 0 has no particle 7"),
        ([[(5, 0), (1, 0)]], "there is no chain 5"),
        ([[(0, 0), (1, 0)]], "leaves 1 folded particle.*chain 0 unfolded"),
        ([[]], "run 0 must fold the same number \\(at least 1\\)"),
    ],
)
def test_bad_schedules_are_refused(runs, message):
    plan = display_plan("LRS", "RLS")
    schedule = tuple(MotorRun(tuple(r)) for r in runs)
    with pytest.raises(InputError, match=message):
        validate_schedule(plan, schedule)


def test_overflow_chain_in_a_schedule_is_refused():
    plan = display_plan("LRS", "LLL", statuses=["ok", "overflow"])
    with pytest.raises(InputError, match="chain 1 is an overflow chain"):
        validate_schedule(plan, (MotorRun(((0, 0), (1, 0))),))


def test_unequal_chains_cannot_share_the_motor():
    plan = display_plan("LRS", "LSS")
    with pytest.raises(InputError, match="same number in every chain"):
        make_schedule(plan, PROFILE, "bottom-to-top")


def test_schedule_from_orders_batches():
    orders = np.array([[2, 1, 0], [0, 2, 1]])
    runs = schedule_from_orders([3, 5], orders, [2, 1])
    assert runs == (
        MotorRun(((3, 2), (3, 1), (5, 0), (5, 2))),
        MotorRun(((3, 0), (5, 1))),
    )
    with pytest.raises(InputError, match="do not split 3 folds"):
        schedule_from_orders([3, 5], orders, [2, 2])


def test_optimised_order_is_valid_and_no_worse(wavy):
    schedule = make_schedule(wavy, PROFILE, "optimised")
    validate_schedule(wavy, schedule)
    best = analyze_plan(wavy, PROFILE, schedule=schedule)
    for order in ("bottom-to-top", "top-to-bottom"):
        other = analyze_plan(wavy, PROFILE, order)
        assert best.peak_force_n <= other.peak_force_n * (1 + 1e-9)
        assert best.total_time_ms <= other.total_time_ms
    # batching: fewer runs than folds, none above the power-on limit
    assert len(schedule) < wavy.folded_per_chain
    # (the power-on limit for the plan's edge and the supply's current, as the search uses)
    most = min(
        PROFILE.max_particles_for_edge(wavy.edge_length),
        max_particles_per_chain(PROFILE, len(wavy.chains)),
    )
    assert all(r.timing.particles <= most for r in best.runs)


def test_optimised_batches_stay_within_the_unbatched_peak(wavy):
    mech = display_mechanics(wavy, PROFILE)
    folded = np.array([folded_indices(c) for c in wavy.chains])
    orders, peaks, names = best_orders(mech, folded)
    np.testing.assert_allclose(order_step_forces(mech, orders).max(axis=1), peaks)
    assert set(names) <= {"bottom-to-top", "top-to-bottom", "greedy-forward"}
    batched = analyze_plan(wavy, PROFILE, "optimised")
    assert batched.common_angle_peak_n <= peaks.max() * (1 + 1e-9)  # the search's own model


def test_optimised_runs_mix_sides_and_every_run_heats_exactly_its_folders(wavy):
    # any mix of 'L' and 'R' per chain and run is the circuit's normal case: the
    # optimiser batches both sides, and the latch plan of every run (what the driver
    # writes) heats exactly the run's folders, by the H-bridge's own truth table
    schedule = make_schedule(wavy, PROFILE, "optimised")
    validate_schedule(wavy, schedule)
    assert analyze_plan(wavy, PROFILE, schedule=schedule).feasible
    assert any(mixed_side_chains(wavy, run) for run in schedule)
    sides = plan_sides(wavy)
    for run, plans in zip(schedule, latch_plans(schedule, sides), strict=True):
        for j, latch_plan in plans.items():
            want = np.zeros(len(sides[j]), dtype=np.int8)
            for chain, k in run.particles:
                if chain == j:
                    want[k] = SIDE_CODES[sides[j][k]]
            assert heated_codes(latch_plan.final).tolist() == want.tolist()


def test_opposite_folds_together_cancel_the_swing_of_a_rigid_arm():
    # 'L' then 'R' folded in one run turn the part below by +phi and -phi: with rigid
    # squares (corner stops) the arm below stays upright instead of swinging out, so the
    # pair needs far less than particle 0 alone. Hanging squares never swing out, so
    # there the pair needs about what one fold does (one thread, twice the take-up).
    folds = "LR" + "S" * 20
    sign, weight = fold_signs(folds), np.full(len(folds), W)
    straight = np.zeros(len(folds), bool)
    b0, r0 = bracket(S0, L)
    together = group_forces(sign, weight, straight, [0, 1], L, b0, r0, plumb=False)
    alone = group_forces(sign, weight, straight, [0], L, b0, r0, plumb=False)
    assert together.max() < alone.max() / 4
    hanging = group_forces(sign, weight, straight, [0, 1], L, b0, r0)
    hanging_alone = group_forces(sign, weight, straight, [0], L, b0, r0)
    assert hanging.max() == pytest.approx(hanging_alone.max(), rel=0.05)


def test_slow_power_limit_means_no_batching(wavy):
    # a device limit between the power phases of one and two particles per chain
    # (HardwareProfile.power_request_ms): every run folds one particle per chain.
    one, two = (PROFILE.power_request_ms(n, edge_length=wavy.edge_length) for n in (1, 2))
    slow = PROFILE.with_(max_power_on_ms=(one + two) / 2)
    schedule = make_schedule(wavy, slow, "optimised")
    assert len(schedule) == wavy.folded_per_chain


def test_empty_plan_has_an_empty_schedule():
    plan = display_plan("SSS")
    assert make_schedule(plan, PROFILE, "optimised") == ()
    analysis = analyze_plan(plan, PROFILE, "optimised")
    assert analysis.total_time_ms == 0 and analysis.feasible and analysis.peak_chain == -1


def test_a_plan_whose_chains_all_overflow_has_no_runs():
    plan = display_plan("LLL", "RRR", statuses=["overflow", "overflow"])
    for order in ("bottom-to-top", "top-to-bottom", "optimised"):
        assert make_schedule(plan, PROFILE, order) == ()
        analysis = analyze_plan(plan, PROFILE, order)
        assert "chain 0 is overflow and does not fold" in analysis.problems
