"""Localization by a change of current, against an oracle built from the circuit rule.

The oracle knows nothing of the algorithms: particle p's strap pair sits between rung
p's lower node and rung p+1's upper node (docs/hardware.md "The strap circuit"); it
draws its left strap's current when the lower node alone is HIGH, its right strap's
when the upper node alone is, nothing when they are equal. A dead rung is in the
circuit (idle: both nodes LOW) but not in the discovered list.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.hardware.driver.localize import (
    ChainBroken,
    Probe,
    Thresholds,
    expected_probes,
    group_order,
    probe_batches,
    run_lockstep,
    sequential_order,
)
from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.rom import random_roms
from chainfold.planner.mechanics.electrics import (
    max_group_size,
    open_threshold_ma,
    strap_current_ma,
)
from chainfold.planner.mechanics.profile import HardwareProfile

PROFILE = HardwareProfile()
TH = Thresholds(open_threshold_ma(PROFILE))


class Circuit:
    """The bus current of a chain (``order`` top to bottom, dead rungs included) for a
    probe, from the strap rule; records each probe and how many straps it heated."""

    def __init__(self, order, straps_ma, noise_ma=0.0, seed=0):
        self.order = list(order)
        self.straps_ma = np.asarray(straps_ma, dtype=float)  # (N, 2): left, right
        self.noise = noise_ma
        self.rng = np.random.default_rng(seed)
        self.log: list[tuple[Probe, float]] = []  # each probe and the current it drew
        self.heated: list[int] = []

    def current(self, probe: Probe) -> float:
        total, heated = 0.0, 0
        for p in range(len(self.order) - 1):
            x = self.order[p] in probe.lower
            y = self.order[p + 1] in probe.upper
            if x != y:
                total += self.straps_ma[p, 0 if x else 1]
                heated += 1
        total += abs(self.rng.normal(0.0, self.noise))
        self.log.append((probe, total))
        self.heated.append(heated)
        return total

    @property
    def probes(self) -> list[Probe]:
        return [p for p, _ in self.log]

    def __call__(self, tests):
        return {bus: self.current(probe) for bus, probe in tests.items()}


def flat(order, ma=280.0):
    return Circuit(order, np.full((len(order) - 1, 2), ma))


def P(upper=(), lower=()):
    return Probe(frozenset(upper), frozenset(lower))


# -- hand-worked probe sequences on a 4-rung chain --------------------------------------------


@pytest.fixture
def four():
    """Rungs r0 < r1 < r2 < r3 (search order); the chain is r2, r0, r3, r1 top to bottom."""
    r0, r1, r2, r3 = sorted(random_roms(np.random.default_rng(2), 4))
    return (r0, r1, r2, r3), [r2, r0, r3, r1]


def test_the_papers_walk_on_four_rungs(four):
    (r0, r1, r2, r3), order = four
    circuit = flat(order)
    assert run_lockstep({0: sequential_order([r0, r1, r2, r3], TH)}, circuit) == {0: order}
    I = 280.0  # noqa: N806
    assert circuit.log == [
        (P(lower=[r0]), I),  # baseline: particle 1 (r0 -> r3) heats its left strap
        (P([r1], [r0]), 2 * I),  # r1 has particle 2 above it (r3 lower LOW): 2I, another rung
        (P([r2], [r0]), I),  # r2 is the top: nothing above it, I stays (noted)
        (P([r3], [r0]), 0.0),  # r3 directly below r0: both nodes of particle 1 HIGH
        (P(lower=[r3]), I),  # from r3; r2 (the top) is no candidate any more
        (P([r1], [r3]), 0.0),
        (P(lower=[r1]), 0.0),  # r1 is the bottom
        (P(upper=[r0]), I),  # up from r0: particle 0 heats its right strap
        (P([r0], [r2]), 0.0),  # r2 directly above r0
        (P(upper=[r2]), 0.0),  # r2 is the top
    ]


def test_group_testing_on_four_rungs_in_groups_of_two(four):
    (r0, r1, r2, r3), order = four
    circuit = flat(order)
    assert run_lockstep({0: group_order([r0, r1, r2, r3], TH, 2)}, circuit) == {0: order}
    I = 280.0  # noqa: N806
    assert circuit.log == [
        (P([r0, r1]), 2 * I),  # group {r0, r1}: particles 0 and 2 heat their right straps
        (P([r0, r1], [r0]), 3 * I),  # +I: r0's neighbour below is not in the group
        (P([r0, r1], [r1]), 2 * I),  # no change: r1 is the bottom
        (P([r0, r1], [r2]), I),  # -I: r2's neighbour is in the group
        (P([r0, r1], [r3]), I),  # -I: r3's too; both members claimed, the group is done
        (P([r1]), I),  # index bit 0 (r1): baseline
        (P([r1], [r2]), 2 * I),  # +I: r2's neighbour is r0 (index 0); r3's is r1, the rest
        (P([r2, r3]), I),  # group {r2, r3}: r2 is the top (nothing above), particle 1 heats
        (P([r2, r3], [r0]), 0.0),  # -I: r0's neighbour is in the group
        (P([r3]), I),  # index bit 0 (r3)
        (P([r3], [r0]), 0.0),  # -I: it is r3
        (P([r2]), 0.0),  # the one rung nobody claims has no particle above: the top
    ]


# -- random orders, random dead nodes ---------------------------------------------------------


def straps(rng, n, voltage, tol=PROFILE.strap_resistance_tolerance):
    """(n, 2) strap currents at ``voltage`` with resistances within +-tol."""
    r = PROFILE.strap_resistance_ohm * rng.uniform(1 - tol, 1 + tol, (n, 2))
    return np.vectorize(lambda x: strap_current_ma(PROFILE, voltage, x))(r)


METHODS = {
    "sequential": lambda roms: sequential_order(roms, TH),
    "group": lambda roms: group_order(roms, TH, max_group_size(PROFILE, 1)),
    "group of 3": lambda roms: group_order(roms, TH, 3),
}


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 40),
    st.integers(0, 2**32 - 1),
    st.sampled_from(sorted(METHODS)),
    st.sampled_from([15.0, 20.0]),
)
def test_every_order_is_found_within_the_strap_budget(rungs, seed, method, voltage):
    rng = np.random.default_rng(seed)
    order = random_roms(rng, rungs)
    search = list(rng.permutation(order))
    circuit = Circuit(order, straps(rng, rungs - 1, voltage), noise_ma=3.0, seed=seed)
    assert run_lockstep({0: METHODS[method](search)}, circuit) == {0: order}
    budget = 2 if method == "sequential" else (3 if method == "group of 3" else 7) + 1
    assert max(circuit.heated) <= budget


@settings(max_examples=60, deadline=None)
@given(
    st.integers(3, 40),
    st.integers(0, 2**32 - 1),
    st.sampled_from(sorted(METHODS)),
    st.sampled_from(["top", "middle", "bottom"]),
)
def test_a_dead_node_names_where_the_order_breaks(rungs, seed, method, where):
    rng = np.random.default_rng(seed)
    order = random_roms(rng, rungs)
    k = {"top": 0, "bottom": rungs - 1, "middle": int(rng.integers(1, rungs - 1))}[where]
    live = [r for i, r in enumerate(order) if i != k]
    circuit = Circuit(order, straps(rng, rungs - 1, 20.0), noise_ma=3.0, seed=seed)
    with pytest.raises(ChainBroken) as caught:
        run_lockstep({3: METHODS[method](list(rng.permutation(live)))}, circuit)
    error = caught.value
    assert error.bus == 3 and str(error).startswith("chain 3: the order breaks ")
    assert "does not answer on the bus (dead or silent)" in str(error)
    assert f"of {rungs} rungs ordered" in str(error)
    assert error.position == k  # rungs above the break
    if k == 0:
        assert error.rom == order[1] and "above rung 1" in str(error)
        assert error.segments == [order[1:]]
    else:
        assert error.rom == order[k - 1] and f"below rung {k} ({order[k - 1]})" in str(error)
        assert error.segments == [p for p in (order[:k], order[k + 1 :]) if p]


def test_two_dead_nodes_give_three_pieces_top_first():
    order = random_roms(np.random.default_rng(11), 30)
    live = sorted(r for i, r in enumerate(order) if i not in (8, 19))
    with pytest.raises(ChainBroken, match="below rung 8 .*8 \\+ .* of 30 rungs") as caught:
        run_lockstep({0: group_order(live, TH, 7)}, flat(order))
    assert caught.value.segments[0] == order[:8]
    assert sorted(map(len, caught.value.segments[1:])) == [10, 10]


def test_an_open_strap_is_not_taken_for_a_dead_node():
    order = random_roms(np.random.default_rng(12), 12)
    circuit = flat(order)
    circuit.straps_ma[5] = 0.0  # particle 5's straps are open
    for method in (sequential_order(sorted(order), TH), group_order(sorted(order), TH, 7)):
        with pytest.raises(ChainBroken, match="pieces .* each start at a top"):
            run_lockstep({0: method}, circuit)


# -- thresholds over the supply range and the strap tolerance ---------------------------------


@pytest.mark.parametrize("voltage", [15.0, 20.0])
def test_thresholds_separate_every_case_at_the_worst_straps(voltage):
    r, tol = PROFILE.strap_resistance_ohm, PROFILE.strap_resistance_tolerance
    least = strap_current_ma(PROFILE, voltage, r * (1 + tol))
    most = strap_current_ma(PROFILE, voltage, r * (1 - tol))
    noise = 10.0
    for one in (least, most):
        assert not TH.is_open(one - noise) and TH.is_open(noise)
        # the paper's walk: I stays I (the top), never read as two straps
        assert not TH.two_straps(one + noise, one)
    for base, extra in ((least, most), (most, least), (least, least), (most, most)):
        assert TH.two_straps(base + extra - noise, base + noise)
    for base_straps in range(0, 8):  # group: the baseline's straps cancel, only +-I counts
        for base in (base_straps * least, base_straps * most):
            for one in (least, most):
                assert TH.change(base + one - noise, base + noise) == 1
                assert TH.change(base - one + noise, base) == -1
                assert TH.change(base + noise, base) == 0


@pytest.mark.parametrize("voltage", [15.0, 20.0])
@pytest.mark.parametrize("extreme", [-1.0, 1.0, 0.0])
def test_both_methods_at_the_ends_of_the_supply_and_the_tolerance(voltage, extreme):
    rng = np.random.default_rng(int(voltage) + int(extreme))
    order = random_roms(rng, 25)
    r = PROFILE.strap_resistance_ohm * (1 + extreme * PROFILE.strap_resistance_tolerance)
    resistances = np.full((24, 2), r) if extreme else r * rng.choice([0.9, 1.1], (24, 2))
    currents = np.vectorize(lambda x: strap_current_ma(PROFILE, voltage, x))(resistances)
    for method in (sequential_order, lambda roms, th: group_order(roms, th, 7)):
        circuit = Circuit(order, currents, noise_ma=3.0)
        assert run_lockstep({0: method(sorted(order), TH)}, circuit) == {0: order}


# -- lockstep, batches and counts -------------------------------------------------------------


def test_lockstep_probes_several_buses_per_phase_and_names_the_broken_one():
    rng = np.random.default_rng(3)
    a, b, c = random_roms(rng, 9), random_roms(rng, 4), random_roms(rng, 6)
    circuits = {0: flat(a), 1: flat(b), 2: flat(c)}
    phases = []

    def probe(tests):
        phases.append(sorted(tests))
        return {bus: circuits[bus].current(p) for bus, p in tests.items()}

    algorithms = {
        0: group_order(sorted(a), TH, 3),
        1: group_order(sorted(b), TH, 3),
        2: group_order(sorted(c[:2] + c[3:]), TH, 3),  # rung 2 of bus 2 is dead
    }
    with pytest.raises(ChainBroken, match="^chain 2: the order breaks below rung 2") as caught:
        run_lockstep(algorithms, probe)
    assert caught.value.bus == 2
    assert phases[0] == [0, 1, 2]  # one power phase for every bus while each has probes
    assert [0] in phases  # bus 0, the longest, went on alone to its end


def test_the_supply_decides_the_buses_per_phase_and_the_group_size():
    assert probe_batches(PROFILE, [0]) == ([[0]], 7)  # the sense's 2.5 A: 8 straps
    assert probe_batches(PROFILE, range(8)) == ([list(range(8))], 7)  # 20 A / (8 x 311 mA)
    batches, g = probe_batches(PROFILE, range(24))  # 2 straps per bus: the paper's walk
    assert batches == [list(range(24))] and g == 1
    weak = HardwareProfile(supply_current_a=1.0)  # 3 straps at once in all
    batches, g = probe_batches(weak, range(4))
    assert [len(b) for b in batches] == [1, 1, 1, 1] and g == 2
    with pytest.raises(DeviceFault, match="cannot heat two straps"):
        probe_batches(HardwareProfile(supply_current_a=0.5), [0])
    assert probe_batches(PROFILE, []) == ([], 0)


def test_group_testing_needs_about_a_third_of_the_papers_probes():
    order = random_roms(np.random.default_rng(1), 85)
    counts = {}
    for name, method in (("sequential", sequential_order), ("group", None)):
        circuit = flat(order)
        algorithm = method(sorted(order), TH) if method else group_order(sorted(order), TH, 7)
        assert run_lockstep({0: algorithm}, circuit)[0] == order
        writes = sum(
            len({r for r in order if (r in p.upper, r in p.lower) != (r in q.upper, r in q.lower)})
            for q, p in zip([P(), *circuit.probes], circuit.probes, strict=False)
        )
        counts[name] = (len(circuit.probes), writes)
        estimate = expected_probes("group" if method is None else "pairwise", [85], 7)
        assert 0.7 < estimate / len(circuit.probes) < 1.4, (name, estimate, counts[name])
    assert counts["group"][0] < 0.5 * counts["sequential"][0]
    assert counts["group"][1] < 0.5 * counts["sequential"][1]  # and fewer switch writes


def test_a_chain_of_one_particle_and_the_degenerate_group():
    top, bottom = random_roms(np.random.default_rng(4), 2)
    for algorithm in (sequential_order([bottom, top], TH), group_order([bottom, top], TH, 7)):
        assert run_lockstep({0: algorithm}, flat([top, bottom])) == {0: [top, bottom]}
    order = random_roms(np.random.default_rng(5), 6)
    groups_of_one, walk = flat(order), flat(order)
    run_lockstep({0: group_order(sorted(order), TH, 1)}, groups_of_one)
    run_lockstep({0: sequential_order(sorted(order), TH)}, walk)
    assert groups_of_one.log == walk.log  # a group of one is the paper's walk, cheaper
