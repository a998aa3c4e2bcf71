"""The simulated chain: the H-bridge wire by wire, strap heat, folding past dead centre,
the reset-rung fault and release."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.hardware.ds2413 import Latch
from chainfold.hardware.rom import random_roms
from chainfold.hardware.sim.bus import Ds2413Node
from chainfold.hardware.sim.chain import SimChain, node_high, strap_side
from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.faults import parse_faults
from chainfold.planner.mechanics import thermal
from chainfold.planner.mechanics.bridges import plan_latches
from chainfold.planner.mechanics.electrics import strap_current_ma
from chainfold.planner.mechanics.profile import HardwareProfile

PROFILE = HardwareProfile()
CPP = 37.5


def chain(particles=3, stuck=frozenset(), resets=frozenset(), strap_ma=None):
    nodes = [Ds2413Node(r) for r in random_roms(np.random.default_rng(0), particles + 1)]
    return SimChain(
        nodes, CPP, PROFILE, strap_ma=strap_ma, stuck=frozenset(stuck), resets=frozenset(resets)
    )


def set_latch(node, latch):
    value = Latch.pio_byte(latch)
    node.pioa_latch, node.piob_latch = value & 1, value >> 1 & 1


def feed(c, particle, side):
    """The safety rule's latches for one folder: 'L' -> rung p's PIOB 0 (X HIGH), 'R' ->
    rung p+1's PIOA 0 (Y HIGH)."""
    if side == "L":
        c.nodes[particle].piob_latch = 0
    else:
        c.nodes[particle + 1].pioa_latch = 0


def test_the_circuit_wire_by_wire():
    # a half-bridge is an inverter: PIO latch 0 -> P-MOSFET on -> node HIGH (powered only)
    assert node_high(0, True) and not node_high(1, True)
    assert not node_high(0, False) and not node_high(1, False)  # data mode: rail < 0 V
    # the sign of X - Y picks the diode: X HIGH, Y LOW -> L; X LOW, Y HIGH -> R
    assert strap_side(True, False) == "L" and strap_side(False, True) == "R"
    assert strap_side(True, True) is None and strap_side(False, False) is None
    # every latch combination of the two rungs around particle 0: only rung 0's PIOB
    # (X) and rung 1's PIOA (Y) matter
    c = chain(particles=1)
    for a0, b0, a1, b1 in np.ndindex(2, 2, 2, 2):
        c.nodes[0].pioa_latch, c.nodes[0].piob_latch = a0, b0
        c.nodes[1].pioa_latch, c.nodes[1].piob_latch = a1, b1
        want = {(0, 1): {0: "L"}, (1, 0): {0: "R"}}.get((b0, a1), {})
        assert c.heating() == want, (a0, b0, a1, b1)
        assert c.heating(powered=False) == {}


def test_power_up_latches_are_idle_and_each_side_draws_its_own_strap_current():
    c = chain(particles=4)
    assert c.heating() == {}  # every latch 1: every node LOW
    feed(c, 0, "L")
    feed(c, 2, "R")
    assert c.heating() == {0: "L", 2: "R"}
    c.heat_for(1.0, True)
    one = strap_current_ma(PROFILE)
    assert one == pytest.approx((20 - 5.6 - 0.7) / (48.83 + 0.1) * 1000)  # the paper's 280 mA
    assert c.drawn_ma() == pytest.approx(2 * one)  # both paths alike
    c.heat_for(1.0, False)
    assert c.drawn_ma() == 0.0


def test_a_node_high_on_both_sides_of_a_particle_heats_neither_strap():
    c = chain(particles=2)
    feed(c, 0, "R")  # rung 1's PIOA: Y_0 HIGH -> particle 0 R
    feed(c, 1, "L")  # rung 1's PIOB: X_1 HIGH -> particle 1 L
    assert c.heating() == {0: "R", 1: "L"}
    c.nodes[0].piob_latch = 0  # X_0 HIGH as well: X_0 = Y_0, particle 0 dark
    assert c.heating() == {1: "L"}


def test_strap_heat_follows_the_thermal_model_with_each_straps_current():
    currents = np.array([[280.0, 200.0], [311.0, 150.0]])
    c = chain(particles=2, strap_ma=currents)
    feed(c, 0, "R")  # 200 mA
    feed(c, 1, "L")  # 311 mA
    steps = [(100.0, True), (321.0, True), (250.0, False), (5.0, True)]
    h = np.zeros((2, 2))
    flowing = np.array([[0.0, 200.0], [311.0, 0.0]])
    for dt, on in steps:
        c.heat_for(dt, on)
        h = thermal.heat_after(h, flowing if on else 0.0, dt, PROFILE)
        np.testing.assert_allclose(c.heat, h, rtol=1e-12)
    # the peak is the largest heat ever reached: at the end of the first 421 ms
    peak = thermal.heat_after(0.0, np.array([200.0, 311.0]), 421.0, PROFILE)
    np.testing.assert_allclose(c.heat_peak, peak, rtol=1e-12)
    # 311 mA unlocks sooner than t_SMA,min, 200 mA much later
    assert thermal.unlock_time_ms(PROFILE, 311.0) < 421.0 < thermal.unlock_time_ms(PROFILE, 200.0)


def test_a_strap_unlocks_at_t_sma_and_relocks_below_the_relock_fraction():
    c = chain()
    feed(c, 1, "L")
    t_unlock = thermal.unlock_time_ms(PROFILE, c.strap_ma[1, 0])
    assert t_unlock == pytest.approx(421.0, abs=0.5)  # the profile's strap: 280 mA at 20 V
    c.heat_for(t_unlock - 1.0, True)
    assert not c.can_take_up()
    c.heat_for(1.0, True)
    assert c.can_take_up() and c.heat_side[1] == "L"
    c.heat_for(1.0, False)
    relock = thermal.relock_time_ms(PROFILE, float(c.heat[1, 0]))
    c.heat_for(relock - 5.0, False)
    assert c.can_take_up()  # cooling, still above the relock fraction
    c.heat_for(10.0, False)
    assert not c.can_take_up()


def test_a_fold_counts_only_at_its_full_counts():
    c = chain()
    feed(c, 1, "R")
    c.heat_for(500.0, True)
    assert not c.take_up(CPP - 1.0)  # one count short: still straight (no early snap)
    assert c.states == ["S", "S", "S"]
    assert not c.take_up(0.99)
    assert c.states == ["S", "S", "S"]
    assert c.take_up(0.01)
    assert c.states == ["S", "R", "S"]
    assert c.release_to(CPP - 0.5)  # let out half a count: no longer folded
    assert c.states == ["S", "S", "S"]


def test_past_dead_centre_the_thread_folds_whatever_the_heat():
    c = chain()
    feed(c, 0, "L")
    c.heat_for(430.0, True)
    dead_centre = PROFILE.dead_centre_fraction * CPP
    c.take_up(dead_centre - 0.5)  # before dead centre
    c.heat_for(5000.0, False)  # power off, the strap cools far below its relock heat
    assert c.heat[0, 0] < PROFILE.strap_relock_fraction
    assert not c.can_take_up()  # still before dead centre: locked again, nothing moves
    c2 = chain()
    feed(c2, 0, "L")
    c2.heat_for(430.0, True)
    c2.take_up(dead_centre + 0.1)  # past dead centre
    c2.heat_for(5000.0, False)
    assert c2.can_take_up()
    assert c2.take_up(CPP)  # the motor pulls it all the way
    assert c2.states == ["L", "S", "S"]


def test_a_stuck_strap_heats_but_never_unlocks():
    c = chain(stuck={1})
    feed(c, 1, "L")
    c.heat_for(2000.0, True)
    assert c.heat[1, 0] > 1.0 and c.heat_peak[1] > 1.0
    assert not c.can_take_up()
    assert not c.take_up(5.0)


def test_a_reset_rung_cancels_the_fold_it_feeds_and_never_starts_one():
    c = chain(particles=4, resets={2})
    feed(c, 1, "R")  # fed from rung 2's PIOA: cancelled by the reset
    feed(c, 2, "L")  # fed from rung 2's PIOB: cancelled too
    feed(c, 3, "R")  # fed from rung 4: untouched
    assert c.heating() == {1: "R", 2: "L", 3: "R"}  # the latches as written
    c.heat_for(500.0, True)  # the power phase starts: rung 2 back to its power-up latches
    assert (c.nodes[2].pioa_latch, c.nodes[2].piob_latch) == (1, 1)
    assert c.heating() == {3: "R"}
    assert c.drawn_ma() == pytest.approx(c.strap_ma[3, 1])
    assert c.heat[:3].max() == 0.0 and c.unlocked[3, 1]
    c.take_up(CPP)
    assert c.states == ["S", "S", "S", "R"]  # only the fold nobody cancelled
    # idle from power-up everywhere: a reset of any rung starts nothing
    for rung in range(5):
        idle = chain(particles=4, resets={rung})
        idle.heat_for(500.0, True)
        assert idle.heating() == {} and idle.drawn_ma() == 0.0


def test_the_reset_happens_at_the_start_of_every_power_phase():
    c = chain(particles=2, resets={1})
    feed(c, 0, "R")
    c.heat_for(10.0, True)
    assert c.heating() == {}
    c.heat_for(10.0, False)
    feed(c, 0, "R")  # written again between two phases
    assert c.heating() == {0: "R"}
    c.heat_for(10.0, True)
    assert c.heating() == {} and c.drawn_ma() == 0.0


def test_a_dead_node_is_an_idle_rung_that_never_answers():
    config = SimConfig(particles=3, faults=parse_faults(["dead-node:2"]))
    world = VirtualController(config, port=None)
    c = world.chains[0]
    dead = c.nodes[2]
    assert not dead.reset() and (dead.pioa_latch, dead.piob_latch) == (1, 1)
    feed(c, 1, "L")  # X_1 HIGH against the dead rung's LOW upper node: L conducts
    feed(c, 2, "R")  # Y_2 HIGH against the dead rung's LOW lower node: R conducts
    assert c.heating() == {1: "L", 2: "R"}


def test_per_strap_resistances_are_drawn_within_the_tolerance():
    config = SimConfig(chains=2, particles=50, seed=4, strap_spread=True)
    tol = config.profile.strap_resistance_tolerance
    r = config.profile.strap_resistance_ohm
    low = strap_current_ma(config.profile, None, r * (1 + tol))
    high = strap_current_ma(config.profile, None, r * (1 - tol))
    a, b = config.strap_currents_ma(0), config.strap_currents_ma(1)
    assert a.shape == (50, 2) and low <= a.min() and a.max() <= high
    assert a.std() > 0 and not np.array_equal(a, b)
    np.testing.assert_array_equal(
        a, SimConfig(particles=50, seed=4, strap_spread=True).strap_currents_ma(0)
    )
    assert np.all(SimConfig(particles=5).strap_currents_ma(0) == strap_current_ma(PROFILE))


@settings(max_examples=100, deadline=None)
@given(data=st.data(), count=st.integers(1, 8))
def test_the_hosts_latch_plan_heats_exactly_the_wanted_straps_in_the_simulated_circuit(data, count):
    # the host plans with planner.mechanics.bridges, the virtual chain decides from its own
    # wire-by-wire model: they must agree on every particle, from any latches
    wanted = data.draw(st.lists(st.sampled_from([None, "L", "R"]), min_size=count, max_size=count))
    states = st.sampled_from([(False, False), (False, True), (True, False), (True, True)])
    known = data.draw(st.lists(states, min_size=count + 1, max_size=count + 1))
    c = chain(particles=count)
    for node, (upper, lower) in zip(c.nodes, known, strict=True):
        set_latch(node, Latch(upper=upper, lower=lower))
    plan = plan_latches(wanted, known)
    for i, latch in plan.writes.items():
        set_latch(c.nodes[i], Latch(*latch))
    heating = c.heating()
    assert [heating.get(p) for p in range(count)] == wanted
