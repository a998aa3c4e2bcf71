"""The transaction-level 1-Wire bus shows the same wire as the bit-level one.

Ground truth is the bit-level ``SimBus`` (every DS2413's programme slot by slot, after
the datasheet). Both buses get the same random chain (dead nodes included) and the same
random traffic — resets, byte writes (random bytes and the driver's own Match ROM / PIO
Access sequences), reads, search triplets, single slots — and must answer every step
alike and leave every node with the same latches.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.hardware import ds2413
from chainfold.hardware.driver.onewire import (
    MATCH_ROM,
    READ_ROM,
    SEARCH_ROM,
    SKIP_ROM,
    read_status,
    search,
    write_latch,
)
from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.rom import random_roms
from chainfold.hardware.sim.bus import BitMaster, Ds2413Node, SimBus
from chainfold.hardware.sim.fast_bus import FastBus


def _pair(seed: int, count: int, dead: set[int]):
    roms = random_roms(np.random.default_rng(seed), count)
    bits = [Ds2413Node(r, alive=i not in dead) for i, r in enumerate(roms)]
    fast = [Ds2413Node(r, alive=i not in dead) for i, r in enumerate(roms)]
    return roms, BitMaster(SimBus(bits)), FastBus(fast), bits, fast


def _latches(nodes):
    return [(n.pioa_latch, n.piob_latch) for n in nodes]


_STEP = st.one_of(
    st.tuples(st.just("reset")),
    st.tuples(st.just("write"), st.binary(min_size=1, max_size=4)),
    st.tuples(st.just("match"), st.integers(0, 200), st.integers(0, 255), st.booleans()),
    st.tuples(st.just("rom"), st.sampled_from([SKIP_ROM, READ_ROM, SEARCH_ROM, 0x00])),
    st.tuples(st.just("read"), st.integers(1, 3)),
    st.tuples(st.just("triplet"), st.integers(0, 1)),
    st.tuples(st.just("slot"), st.integers(0, 1)),
    st.tuples(st.just("transaction"), st.integers(0, 200), st.integers(0, 255), st.booleans()),
)


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    count=st.integers(0, 12),
    dead=st.sets(st.integers(0, 11), max_size=3),
    steps=st.lists(_STEP, max_size=40),
)
def test_random_traffic_shows_the_same_wire(seed, count, dead, steps):
    roms, bits, fast, bit_nodes, fast_nodes = _pair(seed, count, dead)
    for step in steps:
        kind = step[0]
        if kind == "reset":
            assert bits.reset() == fast.reset()
        elif kind == "write":
            bits.write(step[1])
            fast.write(step[1])
        elif kind == "match":  # Match ROM of a rung (or a wrong ROM), then a PIO access
            _, which, value, good = step
            rom = roms[which % len(roms)].data if roms else bytes(8)
            inverted = value ^ 0xFF if good else value
            data = bytes([MATCH_ROM]) + rom + bytes([ds2413.PIO_ACCESS_WRITE, value, inverted])
            bits.write(data)
            fast.write(data)
        elif kind == "rom":
            bits.write(bytes([step[1]]))
            fast.write(bytes([step[1]]))
        elif kind == "read":
            assert bits.read(step[1]) == fast.read(step[1])
        elif kind == "transaction":  # one OW_ACCESS transaction: a switch write read back
            _, which, value, good = step
            rom = roms[which % len(roms)].data if roms else bytes(8)
            inverted = value ^ 0xFF if good else value
            data = bytes([MATCH_ROM]) + rom + bytes([ds2413.PIO_ACCESS_WRITE, value, inverted])
            presence = bits.reset()
            bits.write(data)
            assert fast.transaction(data, 2) == (presence, bits.read(2))
        elif kind == "triplet":
            assert bits.triplet(step[1]) == fast.triplet(step[1])
        else:
            assert bits.bus.slot(step[1]) == fast.slot(step[1])
        assert _latches(bit_nodes) == _latches(fast_nodes)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    count=st.integers(1, 40),
    dead=st.sets(st.integers(0, 39), max_size=4),
    writes=st.lists(st.tuples(st.integers(0, 39), st.booleans(), st.booleans()), max_size=12),
)
def test_the_drivers_search_and_switch_accesses_agree(seed, count, dead, writes):
    """What the driver does (search, Match-ROM PIO writes, PIO reads, a Skip-ROM idle)
    gives the same ROMs, latches and status bytes on both buses."""
    roms, bits, fast, bit_nodes, fast_nodes = _pair(seed, count, dead)
    assert _both(search, bits, fast)
    for which, upper, lower in writes:
        rom = roms[which % count]
        assert _both(write_latch, bits, fast, rom, ds2413.Latch(upper, lower))
        assert _both(read_status, bits, fast, rom)
    assert _both(write_latch, bits, fast, None, ds2413.OFF)
    assert _latches(bit_nodes) == _latches(fast_nodes)


def _both(operation, bits, fast, *args) -> bool:
    """The same result (or the same error: a dead switch does not answer) on both buses."""
    outcomes = []
    for master in (bits, fast):
        try:
            outcomes.append(operation(master, *args))
        except DeviceFault as error:
            outcomes.append(str(error))
    return outcomes[0] == outcomes[1]


def test_a_large_bus_searches_fast():
    """161 rungs (the default chain): the search is no longer a slot per node."""
    import time

    roms, _, fast, _, _ = _pair(7, 161, set())
    start = time.process_time()
    found = search(fast)
    assert sorted(found) == sorted(roms)
    assert time.process_time() - start < 0.5
