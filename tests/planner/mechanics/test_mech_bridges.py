"""The strap circuit as the host plans it: the H-bridge truth table, the safety rule's
latches, the writes, and what a reset rung can do."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.planner.mechanics.bridges import (
    IDLE,
    SIDE_CODES,
    heated_codes,
    heated_side,
    plan_latch_codes_many,
    plan_latches,
    wanted_latches,
    wanted_sides,
)

STATES = [(False, False), (False, True), (True, False), (True, True)]  # (upper, lower)


def test_truth_table_by_hand():
    # X_p = rung p's lower node, Y_p = rung p+1's upper node: X high and Y low heats the
    # left strap, X low and Y high the right one, equal nodes nothing
    table = {(x, y): heated_side(x, y) for x, y in itertools.product((False, True), repeat=2)}
    assert table == {
        (True, False): "L",
        (False, True): "R",
        (False, False): None,
        (True, True): None,
    }


def test_vectorised_table_reads_x_from_the_upper_rung_and_y_from_the_lower():
    for upper_rung, lower_rung in itertools.product(STATES, repeat=2):
        lat = np.array([upper_rung, lower_rung])
        want = SIDE_CODES[heated_side(upper_rung[1], lower_rung[0])]
        assert heated_codes(lat).tolist() == [want]


def test_idle_is_the_power_up_latch_and_heats_nothing():
    assert IDLE == (False, False)
    assert heated_codes(np.zeros((7, 2), dtype=bool)).tolist() == [0] * 6


def test_wanted_sides_refuses_what_cannot_fold():
    assert wanted_sides(3, {1: "R"}) == [None, "R", None]
    with pytest.raises(ValueError):
        wanted_sides(3, {1: "S"})
    with pytest.raises(ValueError):
        wanted_sides(3, {3: "L"})


def test_the_feeding_node_is_the_only_high_one():
    # chain of 4: particle 0 'L' (rung 0's lower), particle 2 'R' (rung 3's upper),
    # particle 3 'L' (rung 3's lower): rung 3 feeds two folders at once
    lat = wanted_latches(np.array([1, 0, 2, 1]))
    assert lat.tolist() == [
        [False, True],
        [False, False],
        [False, False],
        [True, True],
        [False, False],
    ]
    assert heated_codes(lat).tolist() == [1, 0, 2, 1]


def _by_hand(wanted, known):
    """The rule written out rung by rung: rung r's upper HIGH iff particle r - 1 folds
    'R', its lower HIGH iff particle r folds 'L'; written iff unknown or different."""
    count = len(wanted)
    writes = {}
    for r in range(count + 1):
        state = (r >= 1 and wanted[r - 1] == "R", r < count and wanted[r] == "L")
        if known[r] is None or tuple(known[r]) != state:
            writes[r] = state
    return writes


sides = st.sampled_from([None, "L", "R"])
latches = st.one_of(st.none(), st.sampled_from(STATES))


@settings(max_examples=200, deadline=None)
@given(data=st.data(), count=st.integers(0, 8))
def test_plan_heats_exactly_the_wanted_straps_and_writes_only_what_changes(data, count):
    wanted = data.draw(st.lists(sides, min_size=count, max_size=count))
    known = data.draw(st.lists(latches, min_size=count + 1, max_size=count + 1))
    plan = plan_latches(wanted, known)
    final = [plan.writes.get(r, known[r]) for r in range(count + 1)]
    assert all(s is not None for s in final)  # an unknown latch is always written
    assert np.array_equal(np.array(final, dtype=bool).reshape(-1, 2), plan.final)
    assert [heated_side(final[p][1], final[p + 1][0]) for p in range(count)] == wanted
    assert plan.writes == _by_hand(wanted, known)
    assert list(plan.writes) == sorted(plan.writes)  # top to bottom
    assert plan.count == len(plan.writes)
    assert not plan.final.flags.writeable


@settings(max_examples=200, deadline=None)
@given(data=st.data(), count=st.integers(1, 10))
def test_a_reset_rung_only_cancels_folds(data, count):
    # a DS2413 that browns out returns to its power-up latch (both nodes LOW): whatever
    # rungs reset after the plan is written, every strap that heats is a wanted one
    wanted = data.draw(st.lists(sides, min_size=count, max_size=count))
    known = data.draw(st.lists(latches, min_size=count + 1, max_size=count + 1))
    lat = np.array(plan_latches(wanted, known).final)
    reset = data.draw(st.lists(st.integers(0, count), min_size=1, max_size=count + 1))
    lat[reset] = IDLE
    codes = [SIDE_CODES[w] for w in wanted]
    for got, want in zip(heated_codes(lat).tolist(), codes, strict=True):
        assert got in (0, want)


def test_writes_by_hand():
    idle = [IDLE] * 9
    # from idle (after discovery): one write per folder's feeding rung
    assert plan_latches(wanted_sides(8, {3: "L"}), idle).writes == {3: (False, True)}
    assert plan_latches(wanted_sides(8, {3: "R"}), idle).writes == {4: (True, False)}
    assert plan_latches(wanted_sides(8, {1: "L", 5: "R"}), idle).count == 2
    # an 'R' folder above an 'L' folder share their feeding rung: one write
    assert plan_latches(wanted_sides(8, {2: "R", 3: "L"}), idle).writes == {3: (True, True)}
    # steady state: particle 3 'L' folded last run; now particle 2 'L': set rung 2,
    # return rung 3 to idle (the paper's k = 2)
    after = [IDLE] * 3 + [(False, True)] + [IDLE] * 5
    assert plan_latches(wanted_sides(8, {2: "L"}), after).writes == {
        2: (False, True),
        3: (False, False),
    }
    # nothing to fold, known idle: nothing to write; unknown rungs go to idle
    assert plan_latches([None] * 8, idle).count == 0
    assert plan_latches([None] * 2, [None, IDLE, None]).writes == {0: IDLE, 2: IDLE}


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="need 3 rungs"):
        plan_latches([None, None], [IDLE])
    with pytest.raises(ValueError, match="'L', 'R' or nothing"):
        plan_latches(["S"], [IDLE, IDLE])
    with pytest.raises(ValueError):
        plan_latch_codes_many(np.zeros((1, 2), np.int8), np.zeros((1, 2, 2), bool))
    with pytest.raises(ValueError):
        plan_latch_codes_many(np.zeros(2, np.int8), np.zeros((3, 2), bool))


def test_a_chain_of_no_particles():
    plan = plan_latches([], [IDLE])
    assert plan.count == 0 and plan.final.tolist() == [[False, False]]
    assert plan_latches([], [None]).writes == {0: IDLE}


@settings(max_examples=60, deadline=None)
@given(data=st.data(), chains=st.integers(1, 4), count=st.integers(1, 6))
def test_chains_planned_together_get_the_plans_each_gets_alone(data, chains, count):
    # the fold-time model plans every chain of a run in one call
    wanted = [data.draw(st.lists(sides, min_size=count, max_size=count)) for _ in range(chains)]
    known = [
        data.draw(st.lists(st.sampled_from(STATES), min_size=count + 1, max_size=count + 1))
        for _ in range(chains)
    ]
    unknown = np.array(
        [data.draw(st.lists(st.booleans(), min_size=count + 1, max_size=count + 1))] * chains
    )
    codes = np.array([[SIDE_CODES[w] for w in row] for row in wanted], dtype=np.int8)
    together = plan_latch_codes_many(codes, np.array(known, dtype=bool), unknown)
    for g, (plan, w, k) in enumerate(zip(together, wanted, known, strict=True)):
        alone = plan_latches(w, [None if u else s for u, s in zip(unknown[g], k, strict=True)])
        assert plan.writes == alone.writes
        assert np.array_equal(plan.final, alone.final)


def test_docstring_examples_hold():
    import doctest

    from chainfold.planner.mechanics import bridges

    result = doctest.testmod(bridges)
    assert result.attempted >= 6 and result.failed == 0


@settings(max_examples=80, deadline=None)
@given(data=st.data(), count=st.integers(1, 8))
def test_the_virtual_chain_heats_what_the_plan_wants(data, count):
    # ground truth the planner did not produce: the virtual chain decides what heats from
    # its own DS2413 latches, wire by wire (hardware/sim/chain.py); a reset rung there
    # (the chip's power-up) only cancels folds too
    from chainfold.hardware.rom import random_roms
    from chainfold.hardware.sim.bus import Ds2413Node
    from chainfold.hardware.sim.chain import SimChain
    from chainfold.planner.mechanics.profile import HardwareProfile

    wanted = data.draw(st.lists(sides, min_size=count, max_size=count))
    known = data.draw(st.lists(latches, min_size=count + 1, max_size=count + 1))
    nodes = [Ds2413Node(rom) for rom in random_roms(np.random.default_rng(count), count + 1)]
    for node, state in zip(nodes, known, strict=True):
        if state is not None:  # what an earlier plan left
            node.pioa_latch, node.piob_latch = int(not state[0]), int(not state[1])
    for r, (upper, lower) in plan_latches(wanted, known).writes.items():
        nodes[r].pioa_latch, nodes[r].piob_latch = int(not upper), int(not lower)
    chain = SimChain(nodes, 10.0, HardwareProfile())
    assert chain.heating() == {p: w for p, w in enumerate(wanted) if w is not None}
    assert chain.heating(powered=False) == {}  # data mode: nothing conducts
    for r in data.draw(st.lists(st.integers(0, count), max_size=count + 1)):
        nodes[r].power_up()
    assert all(wanted[p] == side for p, side in chain.heating().items())
