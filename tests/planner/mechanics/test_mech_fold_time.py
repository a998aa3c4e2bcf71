"""Time of a schedule from T(N, k): switch writes, bus configuration, first init, unfold, change."""

from __future__ import annotations

import pytest
from support.mech_helpers import display_plan

from chainfold.planner.mechanics.fold_time import (
    change_time_ms,
    plan_sides,
    run_switches,
    run_timings,
    schedule_time_ms,
    switch_writes,
    unfold_time_ms,
)
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import MotorRun

# buses configured one after another; per-particle figures measured on 10 mm particles, so
# the paper's 1050 ms and 37.7 counts hold for the 10 mm test plans
P = HardwareProfile().with_(measured_edge_mm=10.0)
PARALLEL = P.with_(bus_configuration="parallel")


def _runs(*runs):
    return tuple(MotorRun(tuple(r)) for r in runs)


L8 = {0: "LLLLLLLL"}


def test_first_run_after_discovery_writes_one_rung_per_folder():
    # The latches start idle (every node LOW): 'L' at 3 sets rung 3's lower node HIGH,
    # 'R' at 3 rung 4's upper: one write each, no broadcast. The paper counts the two
    # rungs of the particle (k = 2 from its own count, run_switches).
    assert run_switches(MotorRun(((0, 3),))) == (1, 2)
    assert switch_writes(_runs([(0, 3)]), L8) == [{0: 1}]
    assert switch_writes(_runs([(0, 3)]), {0: "SSSRSSSS"}) == [{0: 1}]


def test_one_particle_per_run_writes_two_rungs_in_steady_state():
    # bottom to top, 'L' each: run 0 sets rung 7's lower (1); every later run sets its
    # folder's rung and returns the previous folder's rung to idle (2): the paper's k = 2
    runs = _runs(*[[(0, k)] for k in range(7, -1, -1)])
    assert switch_writes(runs, L8) == [{0: 1}] + [{0: 2}] * 7
    # 'R' each, top to bottom: rung k + 1's upper each time, the previous one back (2)
    runs = _runs(*[[(0, k)] for k in range(8)])
    assert switch_writes(runs, {0: "R" * 8}) == [{0: 1}] + [{0: 2}] * 7
    # 'R' at 2, then 'L' at 3: both fed from rung 3 (its upper, then its lower): 1 write
    assert switch_writes(_runs([(0, 2)], [(0, 3)]), {0: "SSRLSSSS"}) == [{0: 1}, {0: 1}]


def test_neighbours_and_mixed_sides():
    # The paper's count shares the rung between neighbours (3, not 4)...
    assert run_switches(MotorRun(((0, 3), (0, 4)))) == (2, 3)
    assert run_switches(MotorRun(((0, 3), (0, 6)))) == (2, 4)
    # ...the H-bridge needs one write per feeding rung, whatever the sides: 3 L + 4 L:
    # rungs 3 and 4 (lower); 3 L + 4 R: rungs 3 (lower) and 5 (upper); 3 R + 4 L: both
    # fed from rung 4 (upper and lower HIGH): one write
    assert switch_writes(_runs([(0, 3), (0, 4)]), L8) == [{0: 2}]
    assert switch_writes(_runs([(0, 3), (0, 4)]), {0: "SSSLRSSS"}) == [{0: 2}]
    assert switch_writes(_runs([(0, 3), (0, 6)]), {0: "SSSLSSRS"}) == [{0: 2}]
    assert switch_writes(_runs([(0, 3), (0, 4)]), {0: "SSSRLSSS"}) == [{0: 1}]


def test_earlier_folders_are_switched_off():
    # "LLL", bottom to top: run 0 rung 2 (1); run 1 rung 1 on, rung 2 back (2); run 2
    # rung 0 on, rung 1 back (2)
    assert switch_writes(_runs([(0, 2)], [(0, 1)], [(0, 0)]), {0: "LLL"}) == [
        {0: 1},
        {0: 2},
        {0: 2},
    ]
    # a batch of two, then one more: rungs 0 and 1 (2); rung 2 on, 0 and 1 back (3)
    assert switch_writes(_runs([(0, 0), (0, 1)], [(0, 2)]), {0: "LLL"}) == [{0: 2}, {0: 3}]


def test_the_driver_and_the_model_plan_the_same_writes():
    # the host driver's fold_latches and the fold-time model both use bridges.plan_latches
    from chainfold.hardware.driver.switches import fold_latches
    from chainfold.hardware.ds2413 import Latch
    from chainfold.hardware.rom import RomId

    roms = [RomId(bytes([0x3A, i, 0, 0, 0, 0, 0, 0])) for i in range(9)]
    known = dict.fromkeys(roms, Latch())
    sides = {0: "SSRLSSRS"}
    runs = _runs([(0, 2), (0, 3)], [(0, 6)])
    model = switch_writes(runs, sides)
    driver = []
    for run in runs:
        writes = fold_latches(roms, {k: sides[0][k] for _, k in run.particles}, known)
        known.update(writes)
        driver.append({0: len(writes)})
    assert driver == model == [{0: 1}, {0: 2}]
    assert known[roms[3]] == Latch() and known[roms[7]] == Latch(upper=True)
    # a bus whose latches are unknown (a failed current check) is written rung by rung,
    # the rungs that feed nothing to idle; an idle chain folding nothing writes nothing
    unknown = dict.fromkeys(roms, None)
    writes = fold_latches(roms, {6: "R"}, unknown)
    assert list(writes) == roms and writes[roms[7]] == Latch(upper=True)
    assert all(writes[r] == Latch() for r in roms if r != roms[7])
    assert fold_latches(roms, {}, dict.fromkeys(roms, Latch())) == {}
    assert fold_latches([], {}, {}) == {}


def test_sequential_buses_add_the_chains_writes():
    # each chain: one write per folder's rung (2); sequential 2 + 2, parallel 2
    run = MotorRun(((0, 3), (0, 4), (1, 1), (1, 7)))
    sides = {0: "L" * 8, 1: "L" * 8}
    (sequential,) = run_timings((run,), P, sides)
    (parallel,) = run_timings((run,), PARALLEL, sides)
    assert (sequential.switches, parallel.switches) == (2 + 2, 2)


def test_schedule_time_by_hand():
    # Three chains of "LLS", bottom to top: two runs of N = 1, writing 1 and then 2 rungs
    # per chain. Sequential buses, k = 3 then 6: 205 (first init) + 3*22 + 500 + 1050 =
    # 1821, then 78 + 132 + 500 + 1050 = 1760. Parallel buses, k = 1 then 2: 1777 + 1672.
    plan = display_plan("LLS", "LLS", "LLS")
    assert schedule_time_ms(plan, None, P) == 1821 + 1760
    assert schedule_time_ms(plan, None, PARALLEL) == 1777 + 1672
    assert schedule_time_ms(plan, None, PARALLEL, first_init=False) == 1650 + 1672


def test_batched_run_by_hand():
    # One run folding both particles of each of two chains "LLS": rungs 0 and 1 (lower)
    # per chain, k = 4 on sequential buses: 205 + 4*22 + 500 + 2*1050 = 2893 ms
    plan = display_plan("LLS", "LLS")
    run = MotorRun(((0, 0), (0, 1), (1, 0), (1, 1)))
    (timing,) = run_timings((run,), P, plan_sides(plan))
    assert (timing.particles, timing.switches, timing.time_ms) == (2, 4, 2893.0)
    assert timing.power_request_ms == P.power_request_ms(2, 1050.0, edge_length=10.0)
    assert schedule_time_ms(plan, (run,), P) == 2893.0


def test_unfold_and_change():
    # K* = 2 folded per chain, released at the measured t_mot: 2 * 1050 ms.
    # Changing to two chains of "LLL" (three runs of 1, 2, 2 writes per chain, see
    # test_earlier_folders_are_switched_off; no first init):
    # 112 + (78 + 2*22 + 1550) + (78 + 4*22 + 1550) + (78 + 4*22 + 1550).
    old = display_plan("LLS", "LLS")
    new = display_plan("LLL", "LLL")
    assert unfold_time_ms(old, P) == pytest.approx(2100.0)
    assert change_time_ms(old, new, P) == pytest.approx(2100.0 + 1672 + 1716 + 1716)


def test_motor_time_scales_with_the_edge():
    # the prototype's figures are for 33.03 mm particles; a 10 mm particle takes up
    # 10 mm of thread, 1050 * 10 / 33.03 = 317.9 ms of motor
    prototype = HardwareProfile()
    plan = display_plan("LS")
    (timing,) = run_timings(
        plan.effective_schedule(), prototype, plan_sides(plan), edge_length=10.0
    )
    # one write: rung 0's lower node HIGH for particle 0's left strap
    assert timing.time_ms == pytest.approx(205 + 22 + 500 + 1050 * 10 / 33.03)
    assert schedule_time_ms(plan, None, prototype) == pytest.approx(timing.time_ms)
    assert unfold_time_ms(plan, prototype) == pytest.approx(1050 * 10 / 33.03)
