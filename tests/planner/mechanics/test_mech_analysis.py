"""analyze_plan: feasibility, problems, motor load, JSON form, and speed on a full display."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from support.mech_helpers import display_plan, wavy_display

from chainfold.assets import bundled_path
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.mechanics.analysis import analyze_plan, peak_thread_force
from chainfold.planner.mechanics.paper_model import thread_force_limit_n
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplaySettings

P = HardwareProfile()


RIGID = P.with_(straight_particles="rigid")


def test_straight_top_fold_hanging_and_rigid():
    # Top to bottom, the first run swings the whole straight chain below particle 0.
    # Hanging plumb, the 139 squares only rise with the exit rung: 139 times the
    # single-square figure (0.026 N) plus the folder's own weight, a few N. As a rigid
    # arm (corner stops) they swing out sideways: 430 N at the peak. At the moment the
    # strap unlocks (phi = 0) both need the same 3.08 N: the straps (31.9 N) unlock,
    # the rigid arm's swing then breaks the 40 N thread and overloads the motor.
    plan = display_plan("L" + "S" * 139)
    hanging = analyze_plan(plan, P, "top-to-bottom")
    assert 139 * 0.026 < hanging.peak_force_n < 139 * 0.026 + 0.1
    assert hanging.feasible and hanging.strap_within_limit and hanging.thread_within_limit
    rigid = analyze_plan(plan, RIGID, "top-to-bottom")
    assert rigid.unlock_force_n == pytest.approx(hanging.unlock_force_n)
    assert rigid.unlock_force_n == pytest.approx(3.079, abs=1e-3)
    assert rigid.peak_force_n == pytest.approx(430.0, abs=0.05)
    assert rigid.strap_within_limit and rigid.chains[0].unlock_force_n < thread_force_limit_n(P)
    assert not rigid.thread_within_limit and not rigid.motor_within_limit
    assert not rigid.feasible and not rigid.chains[0].feasible
    assert any(
        "chain 0: run 0 (particle 0) pulls the thread with 430.0 N at its peak, the thread "
        "holds 40 N" in p
        for p in rigid.problems
    )
    assert not any("unlocks against" in p for p in rigid.problems)


def test_weak_straps_fail_at_unlock_not_at_the_peak():
    # straps that release 2 N (below the 3.08 N at unlock) fail; 3.2 N straps pass
    # although the swing's peak (3.63 N) is above them: past dead centre the thread folds
    plan = display_plan("L" + "S" * 139)
    for limit, folds in ((2.0, False), (3.2, True)):
        straps = P.with_(sma_force_n=P.sma_force_n * limit / thread_force_limit_n(P))
        analysis = analyze_plan(plan, straps, "top-to-bottom")
        assert analysis.feasible is folds and analysis.strap_within_limit is folds
        assert analysis.peak_force_n > limit
    weak = analyze_plan(plan, P.with_(sma_force_n=0.05), "top-to-bottom")
    assert any("run 0 (particle 0) unlocks against F_w = 3.1 N" in p for p in weak.problems)
    assert weak.sma_force_needed_n > 0.05


def test_stronger_thread_makes_it_feasible():
    plan = display_plan("L" + "S" * 139)
    strong = RIGID.with_(thread_strength_n=500.0, spool_max_torque_nmm=20000.0)
    assert analyze_plan(plan, strong, "top-to-bottom").feasible


def test_motor_load_adds_the_chains_and_both_threads():
    # Identical chains fold in step: the motor carries C times one chain's two threads.
    one = analyze_plan(display_plan("LRLLS"), P, "bottom-to-top")
    three = analyze_plan(display_plan("LRLLS", "LRLLS", "LRLLS"), P, "bottom-to-top")
    assert one.motor_load_peak_n == pytest.approx(2 * one.peak_force_n)
    assert three.motor_load_peak_n == pytest.approx(3 * one.motor_load_peak_n)
    assert three.motor_hold_n == pytest.approx(3 * 2 * one.hold_force_n)


def test_motor_limit_is_reported_and_judged():
    plan = display_plan("L" + "S" * 30)
    weak = P.with_(spool_max_torque_nmm=10.0)  # 10 N mm / 20 mm = 0.5 N
    analysis = analyze_plan(plan, weak, "top-to-bottom")
    assert not analysis.motor_within_limit
    assert any("motor load peaks at" in p for p in analysis.problems)
    assert analysis.strap_within_limit and not analysis.feasible
    # the prototype's gearmotor class: 981 N mm at 20 mm is 49 N
    assert analyze_plan(plan, P, "top-to-bottom").motor_within_limit


def test_without_a_motor_limit_the_load_is_reported_not_judged():
    plan = display_plan("L" + "S" * 30)
    analysis = analyze_plan(plan, P.with_(spool_max_torque_nmm=None), "top-to-bottom")
    assert analysis.motor_within_limit is None
    assert analysis.motor_load_peak_n > 0
    assert not any("motor load" in p for p in analysis.problems)


def test_power_on_limit_is_a_problem():
    plan = display_plan("LLS", "LLS")
    from chainfold.planner.plan_model import MotorRun

    run = MotorRun(((0, 0), (0, 1), (1, 0), (1, 1)))
    # 10 mm particles take 1050 * 10 / 33.03 = 317.9 ms of motor each and pass dead
    # centre after 2 of their 11.4 counts, so the driver asks for
    # 500 + (1.25 * 2 * 2 / 11.4 * 317.9 + 300) + 200 = 1139 ms of power
    analysis = analyze_plan(plan, P.with_(max_power_on_ms=1100.0), schedule=(run,))
    assert not analysis.feasible
    assert any(
        "needs 1139 ms of power, the straps and the device allow 1100 ms" in p
        for p in analysis.problems
    )
    # the straps' heat limit binds the same way: 1287 ms at the hottest strap's 311 mA
    hot = P.with_(strap_max_heat_fraction=2.0)  # -1000 ln(1 - 2 / 3.59) = 814 ms
    assert any("allow 814 ms" in p for p in analyze_plan(plan, hot, schedule=(run,)).problems)


def test_a_run_may_fold_both_sides_of_a_chain():
    from chainfold.planner.plan_model import MotorRun

    plan = display_plan("LRS")
    run = MotorRun(((0, 0), (0, 1)))
    # the H-bridge feeds each folder's strap on its own (docs/hardware.md): no profile
    # field restricts the sides of a run any more
    assert "sides_per_run" not in P.to_dict()
    analysis = analyze_plan(plan, P, schedule=(run,))
    assert not any("L and R" in p for p in analysis.problems)


def test_overflow_chain_is_idle_and_named():
    plan = display_plan("LRS", "LLL", statuses=["ok", "overflow"])
    analysis = analyze_plan(plan, P)
    idle = analysis.chains[1]
    assert idle.status == "overflow" and idle.peak_run == -1
    assert np.all(idle.step_force_n == 0)
    assert "chain 1 is overflow and does not fold" in analysis.problems


def test_single_curve_plan_uses_the_profile_mass():
    from dataclasses import replace

    plan = replace(display_plan("LS"), display=None)
    heavy = analyze_plan(plan, P.with_(particle_mass_g=9.0))
    light = analyze_plan(plan, P)
    assert heavy.peak_force_n == pytest.approx(2 * light.peak_force_n)


def test_json_form_is_complete(tmp_path):
    analysis = analyze_plan(display_plan("LRLS", "RLLS"), P, "optimised")
    data = json.loads(json.dumps(analysis.to_dict()))
    assert data["order"] == "optimised"
    assert data["runs_count"] == len(data["runs"]) == len(analysis.schedule)
    assert len(data["chains"]) == 2
    assert len(data["chains"][0]["step_force_n"]) == len(analysis.runs)
    assert data["total_time_ms"] == pytest.approx(sum(r["time_ms"] for r in data["runs"]))
    assert analysis.step_forces.shape == (2, len(analysis.runs))


def test_full_display_is_analysed_well_under_a_second():
    plan = wavy_display(chains=24, particles=160, height=300.0)
    assert plan.folded_per_chain > 40
    start = time.perf_counter()
    analysis = analyze_plan(plan, P, "bottom-to-top")
    elapsed = time.perf_counter() - start
    assert len(analysis.runs) == plan.folded_per_chain
    assert elapsed < 1.0, f"analysis took {elapsed:.2f} s"


@pytest.mark.parametrize("order", ["plan", "bottom-to-top", "optimised"])
def test_the_summary_s_statics_peak_is_the_analysis_peak(order):
    # chainfold plan's summary computes the forces alone (planner.mechanics.verdict)
    plan = plan_display(
        load_mesh(bundled_path("examples", "head")),
        DisplaySettings(chains=5, pitch=40.0, particles_per_chain=90, height=200.0),
    )
    profile = HardwareProfile()
    analysis = analyze_plan(plan, profile, order)
    assert peak_thread_force(plan, profile, order) == analysis.unlock_force_n > 0


def test_the_hardest_folder_not_the_average_at_one_angle():
    # two folders of one run: the top one lifts the bottom one and everything below, the
    # bottom one little. At one common angle the thread would need the average of their
    # needs; along the minimum-energy path it needs the hardest one's.
    from chainfold.planner.plan_model import MotorRun

    plan = display_plan("LSSSSSRS")
    run = MotorRun(((0, 0), (0, 6)))
    both = analyze_plan(plan, P.with_(thread_friction=0.0), schedule=(run,))
    alone = [  # each folder alone, the other one straight
        analyze_plan(display_plan(folds), P.with_(thread_friction=0.0), schedule=(run,))
        for folds, run in (
            ("LSSSSSSS", MotorRun(((0, 0),))),
            ("SSSSSSRS", MotorRun(((0, 6),))),
        )
    ]
    hardest = max(a.peak_force_n for a in alone)
    assert both.peak_force_n == pytest.approx(hardest, rel=0.1)  # the other folder moved
    assert both.common_angle_peak_n < 0.75 * both.peak_force_n


def test_capstan_friction_raises_the_peak_at_the_spool_not_the_unlock():
    # top to bottom, the last folder has 3 folded particles above it: its pull at the
    # spool is its own times e^(0.2 pi / 3 * 3) = 1.875; the strap's load stays local
    plan = display_plan("LRLRSS")
    free = analyze_plan(plan, P.with_(thread_friction=0.0), "top-to-bottom")
    rough = analyze_plan(plan, P.with_(thread_friction=0.2), "top-to-bottom")
    np.testing.assert_allclose(rough.chains[0].unlock_step_n, free.chains[0].unlock_step_n)
    ratio = rough.chains[0].step_force_n / free.chains[0].step_force_n
    np.testing.assert_allclose(ratio, np.exp(0.2 * np.pi / 3 * np.arange(4)), rtol=1e-9)


def test_the_shape_s_hold_loads_the_straps_at_unlock():
    # bottom to top: particle 0 unlocks while the thread holds the three folds below it;
    # the thread's tension then is at least their largest hold
    plan = display_plan("LRLLSS")
    analysis = analyze_plan(plan, P, "bottom-to-top")
    chain = analysis.chains[0]
    before = analyze_plan(display_plan("SRLLSS"), P, "bottom-to-top")  # the shape so far
    assert before.hold_force_n > 0
    assert chain.unlock_step_n[-1] >= before.hold_force_n - 1e-12
    assert np.all(chain.unlock_step_n <= chain.step_force_n + 1e-12)


def test_the_common_angle_figure_is_low_on_the_one_chain_building():
    # the bundled building planned as one chain of 40 particles (100 mm high, 24 fold),
    # optimised: in its worst run the hardest folder needs about 1.4 x what the folders
    # would need at one common angle
    from chainfold.planner.mechanics.analysis import plan_loads

    plan = plan_display(
        load_mesh(bundled_path("examples", "building")),
        DisplaySettings(chains=1, particles_per_chain=40, height=100.0),
    )
    assert plan.folded_per_chain == 24
    loads = plan_loads(plan, P.with_(thread_friction=0.0), "optimised")
    assert max(len(run.particles) for run in loads.schedule) > 1
    ratio = loads.peak_n[:, 0] / np.maximum(loads.common_n[:, 0], 1e-12)
    assert ratio.max() == pytest.approx(1.40, abs=0.02)
    assert np.all(ratio >= 1 - 1e-9)  # the path never needs less than the average
