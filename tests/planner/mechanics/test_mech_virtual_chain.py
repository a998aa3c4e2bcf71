"""The real check of the time model: the virtual chain's simulated time for the same schedule.

The driver runs each schedule on the in-process simulator (``chainfoldsim://``, the
simulated clock at full speed); its per-run switch writes and device-clock times are
compared with ``run_timings``. The motor stops on whole encoder counts, rounded up (a
particle counts as folded only at its full counts: 12 for 11.4 a 10 mm particle), so a
run may take up to one count of motor time more than the model, and the sum up to one
count per run. A session's first fold follows discovery, which already paid
the first bus initialisation, and needs no re-synchronising reset.
"""

from __future__ import annotations

import dataclasses

import pytest
from support.mech_helpers import display_plan

from chainfold.planner.mechanics.fold_time import plan_sides, run_timings
from chainfold.planner.mechanics.orders import make_schedule
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import MotorRun

session_module = pytest.importorskip("chainfold.hardware.driver.session")
settings_module = pytest.importorskip("chainfold.hardware.settings")

P = HardwareProfile()
ONE_COUNT_MS = P.t_motor_per_particle_ms / P.counts_per_particle


def _simulate(plan):
    chains, particles = len(plan.chains), len(plan.chains[0].folds)
    url = f"chainfoldsim://?chains={chains}&particles={particles}&seed=3&speed=max"
    session = session_module.DeviceSession(url, settings=settings_module.DriverSettings())
    session.connect()
    try:
        job = session.fold(plan)
        states = session.rig.link.port.controller.snapshot()["chains"]
        return job.timings, [s["particles"] for s in states]
    finally:
        session.close()


HAND = (
    MotorRun(((0, 1), (0, 2), (1, 1), (1, 2))),
    MotorRun(((0, 3), (1, 3))),
    MotorRun(((0, 0), (1, 0))),
)


@pytest.mark.parametrize("order", ["bottom-to-top", "top-to-bottom", "optimised", "hand"])
def test_simulated_times_follow_the_model(order):
    plan = (
        display_plan("LLLLSS", "RRRRSS")
        if order == "hand"
        else display_plan("RLLRRLSS", "RLLRLRSS")
    )
    schedule = HAND if order == "hand" else make_schedule(plan, P, order)
    plan = dataclasses.replace(plan, schedule=schedule)
    simulated, _ = _simulate(plan)
    model = run_timings(
        schedule, P, plan_sides(plan), first_init=False, edge_length=plan.edge_length
    )
    assert [t.switches for t in simulated] == [m.switches for m in model]
    assert [t.particles for t in simulated] == [m.particles for m in model]
    first = model[0].time_ms - P.t_reset_ms  # the first fold after discovery is in sync
    expected = [first] + [m.time_ms for m in model[1:]]
    for sim, mod in zip(simulated, expected, strict=True):
        assert abs(sim.time_ms - mod) <= ONE_COUNT_MS + 1.0
    total = sum(t.time_ms for t in simulated)
    assert abs(total - sum(expected)) <= len(expected) * (ONE_COUNT_MS + 1.0)


@pytest.mark.parametrize("order", ["bottom-to-top", "top-to-bottom"])
def test_single_particle_runs_fold_the_plan(order):
    plan = display_plan("RLLRRLSS", "RLLRLRSS")
    plan = dataclasses.replace(plan, schedule=make_schedule(plan, P, order))
    _, states = _simulate(plan)
    assert states == [list(c.folds) for c in plan.chains]


def test_batched_runs_fold_the_plan():
    plan = dataclasses.replace(display_plan("LLLLSS", "RRRRSS"), schedule=HAND)
    _, states = _simulate(plan)
    assert states == [list(c.folds) for c in plan.chains]
