"""One set of schedule rules for every caller: analysis, ``chainfold validate`` and the driver.

Each bad schedule is refused by all three with the same reason; before the rules were
shared, ``validate`` accepted a particle folded twice and the driver a schedule that
folds 1 of 13 particles.
"""

from __future__ import annotations

import dataclasses
import re

import pytest
from support.mech_helpers import display_plan

from chainfold.hardware.driver.plan_runs import plan_runs
from chainfold.hardware.driver.rig import ChainKnowledge
from chainfold.hardware.errors import PlanMismatch
from chainfold.hardware.rom import RomId
from chainfold.planner.errors import InputError
from chainfold.planner.mechanics.schedule import schedule_problems, validate_schedule
from chainfold.planner.plan_checks import geometry_problems
from chainfold.planner.plan_model import MotorRun

BAD = [
    ([[(0, 0), (1, 0)], [(0, 0), (1, 1)]], "particle 0 of chain 0 is folded twice"),
    ([[(0, 1), (1, 1)]], "leaves 1 folded particle.*chain 0 unfolded"),
    ([[(0, 0), (1, 0)], [(0, 1)], [(1, 1)]], "run 1 must fold the same number"),
    ([[(0, 2), (1, 0)], [(0, 1), (1, 1)]], "particle 2 of chain 0 is straight"),
]


def _plan(runs):
    plan = display_plan("LRS", "RLS")
    return dataclasses.replace(plan, schedule=tuple(MotorRun(tuple(r)) for r in runs))


def _knowledge(plan):
    rungs = [RomId.make(0x3A, bytes([n + 1, 0, 0, 0, 0, 0])) for n in range(4)]
    return [ChainKnowledge(rungs=list(rungs), localized=True) for _ in plan.chains]


@pytest.mark.parametrize(("runs", "message"), BAD)
def test_every_caller_refuses_the_same_schedule(runs, message):
    plan = _plan(runs)
    assert any(re.search(message, p) for p in schedule_problems(plan))
    with pytest.raises(InputError, match=message):
        validate_schedule(plan, plan.schedule)
    assert any(message.split(".*")[0] in p for p in geometry_problems(plan))
    with pytest.raises(PlanMismatch, match=message):
        plan_runs(plan, _knowledge(plan))


def test_a_good_schedule_passes_everywhere():
    plan = _plan([[(0, 1), (1, 1)], [(0, 0), (1, 0)]])
    assert schedule_problems(plan) == []
    assert [p for p in geometry_problems(plan) if p.startswith("schedule")] == []
    runs = plan_runs(plan, _knowledge(plan))
    assert runs == [{0: [(1, "R")], 1: [(1, "L")]}, {0: [(0, "L")], 1: [(0, "R")]}]


def test_mixed_sides_in_one_run_always_pass():
    # the H-bridge feeds each folder's strap on its own (docs/hardware.md "The strap
    # circuit"): a run may fold 'L' and 'R' of one chain, and no caller can forbid it
    plan = _plan([[(0, 0), (0, 1), (1, 0), (1, 1)]])
    assert schedule_problems(plan) == []
    assert plan_runs(plan, _knowledge(plan)) == [{0: [(0, "L"), (1, "R")], 1: [(0, "R"), (1, "L")]}]
    with pytest.raises(TypeError):
        schedule_problems(plan, one_side_per_chain=True)
