"""Checking a handed chain order with current probes, against the circuit's rule: every
claimed order but the true one is caught, and the true one draws nothing at all."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from chainfold.hardware.driver.localize import Probe
from chainfold.hardware.driver.verify_order import order_probes, wrong_orders
from chainfold.hardware.rom import random_roms

STRAP_MA = 280.0


def circuit(truth):
    """A bus current per probe from the true order: particle (x, y) draws one strap when
    x's lower node and y's upper node differ (docs/hardware.md "The strap circuit")."""

    def current(probe: Probe) -> float:
        pairs = zip(truth, truth[1:], strict=False)
        return STRAP_MA * sum((x in probe.lower) != (y in probe.upper) for x, y in pairs)

    return current


@pytest.mark.parametrize(("rungs", "chunk"), [(2, 1), (3, 1), (4, 2), (5, 1), (6, 3), (6, 8)])
def test_every_wrong_order_is_caught_and_the_true_one_draws_nothing(rungs, chunk):
    truth = random_roms(np.random.default_rng(rungs), rungs)
    current = circuit(truth)
    for claim in itertools.permutations(truth):
        currents = [current(p) for p in order_probes(claim, chunk)]
        assert (max(currents) == 0) == (list(claim) == list(truth)), claim


def test_no_probe_sets_more_nodes_high_than_its_chunk_allows():
    order = random_roms(np.random.default_rng(1), 41)
    probes = order_probes(order, chunk=3)
    assert max(len(p.upper) + len(p.lower) for p in probes) <= 6
    # 40 particles in 14 chunks of 3 (the last of 1), up to 6 bits each, and the top
    assert len(probes) <= 14 * 6 + 1


def test_buses_are_checked_in_lockstep_and_drop_out_at_their_first_current():
    rng = np.random.default_rng(7)
    good, bad = random_roms(rng, 5), random_roms(rng, 5)
    truths = {0: good, 1: bad}
    claims = {0: good, 1: [bad[0], bad[2], bad[1], *bad[3:]]}
    phases = []

    def measure(tests):
        phases.append(sorted(tests))
        return {bus: circuit(truths[bus])(probe) for bus, probe in tests.items()}

    assert wrong_orders(claims, 2, measure, threshold_ma=STRAP_MA / 2) == [1]
    assert phases[0] == [0, 1] and phases[-1] == [0]  # bus 1 left early, bus 0 went on
    assert len(phases) == len(order_probes(good, 2))
