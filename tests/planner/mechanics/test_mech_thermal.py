"""The strap's heat model (planner/mechanics/thermal.py): hand-worked figures, the exact
step against a fine integration of its own equation, vectorisation, and the power phase
it bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chainfold.planner.mechanics import electrics, thermal
from chainfold.planner.mechanics.profile import HardwareProfile

P = HardwareProfile()
H_INF_REF = 1.0 / (1.0 - math.exp(-0.421))  # a tau at 280 mA: 2.9103


def test_calibration_from_cold_at_the_reference_current():
    # h reaches 1 at t_SMA,min = 421 ms: a tau = 1 / (1 - e^(-421/1000)) = 2.910
    assert thermal.steady_heat(P, 280.0) == pytest.approx(H_INF_REF)
    assert thermal.unlock_time_ms(P, 280.0) == pytest.approx(421.0)
    assert float(thermal.heat_after(0.0, 280.0, 421.0, P)) == pytest.approx(1.0)


def test_steady_heat_goes_with_the_square_of_the_current():
    currents = np.array([140.0, 280.0, 560.0])
    np.testing.assert_allclose(
        thermal.steady_heat(P, currents), H_INF_REF * (currents / 280.0) ** 2
    )


def test_the_exact_step_solves_the_equation():
    # dh/dt = a (I/I_ref)^2 - h / tau, integrated in 1 us steps over 300 ms from h = 0.5
    a = thermal.heat_rate_per_ms(P)
    h, dt = 0.5, 1e-3
    for _ in range(300_000):
        h += dt * (a * (250.0 / 280.0) ** 2 - h / P.strap_tau_ms)
    assert float(thermal.heat_after(0.5, 250.0, 300.0, P)) == pytest.approx(h, rel=1e-5)


def test_steps_compose():
    once = thermal.heat_after(0.2, 300.0, 500.0, P)
    twice = thermal.heat_after(thermal.heat_after(0.2, 300.0, 200.0, P), 300.0, 300.0, P)
    assert float(once) == pytest.approx(float(twice))


def test_no_unlock_below_the_least_current():
    # h_inf = 1 at I_ref / sqrt(2.910) = 164.1 mA; below it the strap never unlocks
    least = thermal.min_unlock_current_ma(P)
    assert least == pytest.approx(280.0 / math.sqrt(H_INF_REF))
    assert least == pytest.approx(164.1, abs=0.05)
    assert thermal.unlock_time_ms(P, least * 0.999) == math.inf
    assert thermal.unlock_time_ms(P, least * 1.01) < math.inf
    # the lowest supply's weakest strap (15 V, R + 10 %: 162 mA) never unlocks
    assert thermal.unlock_time_ms(P, electrics.strap_current_range_ma(P)[0]) == math.inf


def test_unlock_time_is_vectorised_and_falls_with_the_current():
    times = thermal.unlock_time_ms(P, np.array([150.0, 200.0, 280.0, 311.0]))
    assert times.shape == (4,) and times[0] == math.inf
    assert np.all(np.diff(times[1:]) < 0)
    # 200 mA: h_inf = 2.910 * (200/280)^2 = 1.485, t = -1000 ln(1 - 1 / 1.485) = 1119 ms
    assert times[1] == pytest.approx(-1000 * math.log(1 - 1 / (H_INF_REF * (200 / 280) ** 2)))
    # a warm strap unlocks sooner
    assert thermal.unlock_time_ms(P, 280.0, h_from=0.5) < 421.0
    assert thermal.unlock_time_ms(P, 280.0, h_from=1.2) == 0.0


def test_relock_time():
    # unpowered, h falls as e^(-t / tau): from 1 below 0.4 in tau ln 2.5 = 916 ms
    assert thermal.relock_time_ms(P, 1.0) == pytest.approx(1000 * math.log(2.5))
    assert thermal.relock_time_ms(P, 0.3) == 0.0
    np.testing.assert_allclose(
        thermal.relock_time_ms(P, np.array([0.4, 0.8])), [0.0, 1000 * math.log(2.0)]
    )
    h = thermal.heat_after(1.0, 0.0, thermal.relock_time_ms(P, 1.0), P)
    assert float(h) == pytest.approx(P.strap_relock_fraction)


def test_longest_power_phase_and_energy():
    # to the heat limit 2.6: -1000 ln(1 - 2.6 / 2.910) = 2239 ms at 280 mA; a strap that
    # settles below the limit survives any phase
    assert thermal.max_power_on_ms(P, 280.0) == pytest.approx(-1000 * math.log(1 - 2.6 / H_INF_REF))
    assert thermal.max_power_on_ms(P, 250.0) == math.inf
    # I^2 R t_SMA: 0.28^2 * 48.83 * 421 = 1612 mJ
    assert thermal.unlock_energy_mj(P, 280.0) == pytest.approx(0.28**2 * 48.83 * 421.0)
    assert thermal.unlock_energy_mj(P, 150.0) == math.inf


def test_the_power_phase_fits_the_hottest_straps_limit():
    hottest = electrics.strap_current_range_ma(P)[1]  # 20 V, R - 10 %: 311 mA
    limit = float(thermal.max_power_on_ms(P, hottest))
    assert P.power_on_limit_ms == pytest.approx(limit)
    n = P.max_particles_per_run
    assert P.power_request_ms(n) <= limit < P.power_request_ms(n + 1)
    # the strap survives the requested phase: its heat stays within the limit
    heat = float(thermal.heat_after(0.0, hottest, P.power_request_ms(n), P))
    assert 1.0 < heat <= P.strap_max_heat_fraction


def test_heat_figures_for_the_report():
    figures = thermal.heat_figures(P)
    assert figures["currents"]["nominal"]["unlock_ms"] == pytest.approx(421.0, abs=0.1)
    assert figures["currents"]["least"]["unlock_ms"] is None
    assert figures["relock_after_unlock_ms"] == pytest.approx(916.3, abs=0.1)
    assert figures["power_on_limit_ms"] == pytest.approx(P.power_on_limit_ms)


def test_the_docstring_examples_hold():
    import doctest

    result = doctest.testmod(thermal)
    assert result.attempted >= 15 and result.failed == 0


@pytest.mark.parametrize("strap_ma", [200.0, 280.0, 311.0])
def test_the_virtual_chain_unlocks_its_strap_at_t_sma_of_its_current(strap_ma):
    # ground truth of the simulator's own state: a strap fed from rung 0's lower node
    # unlocks after t_SMA(I) of current (in 1 ms steps) and relocks after the relock time
    from chainfold.hardware.rom import random_roms
    from chainfold.hardware.sim.bus import Ds2413Node
    from chainfold.hardware.sim.chain import SimChain

    nodes = [Ds2413Node(rom) for rom in random_roms(np.random.default_rng(1), 2)]
    nodes[0].piob_latch = 0  # X_0 HIGH, Y_0 LOW: particle 0's left strap heats
    chain = SimChain(nodes, 10.0, P, strap_ma=strap_ma)
    assert chain.heating() == {0: "L"}
    elapsed = 0
    while not chain.unlocked[0, 0]:
        chain.heat_for(1.0, True)
        elapsed += 1
        assert elapsed < 5000
    assert elapsed == pytest.approx(thermal.unlock_time_ms(P, strap_ma), abs=1.0)
    h_off = float(chain.heat[0, 0])
    cooled = 0
    while chain.unlocked[0, 0]:
        chain.heat_for(1.0, False)
        cooled += 1
    assert cooled == pytest.approx(thermal.relock_time_ms(P, h_off), abs=1.0)
