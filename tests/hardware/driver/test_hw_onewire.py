"""1-Wire search (AN187) and DS2413 transcripts on the bit-level simulated bus."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.hardware import ds2413
from chainfold.hardware.driver.onewire import read_status, search, write_latch
from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.rom import RomId, random_roms
from chainfold.hardware.sim.bus import BitMaster, Ds2413Node, SimBus


class RecordingMaster(BitMaster):
    """A BitMaster that records every triplet (id_bit, cmp_bit, taken)."""

    def __init__(self, bus):
        super().__init__(bus)
        self.record = []

    def triplet(self, direction):
        result = super().triplet(direction)
        self.record.append(result)
        return result


def bus_of(roms, dead=()):
    return SimBus([Ds2413Node(r, alive=i not in dead) for i, r in enumerate(roms)])


# -- DS2413 byte transcripts pinned to the datasheet -------------------------------------


def test_pio_access_write_transcript_from_the_datasheet():
    # CC 5A FC 03: Skip ROM, PIO Access Write, data FC (both latches 0), inverted 03.
    # Answer AA (confirmation) and F0: pins 0, latches 0, upper nibble = complement.
    node = Ds2413Node(random_roms(np.random.default_rng(0), 1)[0])
    master = BitMaster(SimBus([node]))
    assert master.reset()
    master.write(bytes.fromhex("CC5AFC03"))
    assert master.read(2) == bytes.fromhex("AAF0")
    # The write loop continues without a reset: FD 02 sets PIOA latch 1, PIOB latch 0:
    # status low nibble 0b0011 (PIOA pin 1, PIOA latch 1, PIOB 0, 0) -> C3.
    master.write(bytes.fromhex("FD02"))
    assert master.read(2) == bytes.fromhex("AAC3")
    assert node.latch == ds2413.Latch(upper=False, lower=True)


def test_pio_access_write_with_a_wrong_inverted_byte_is_refused():
    node = Ds2413Node(random_roms(np.random.default_rng(1), 1)[0])
    master = BitMaster(SimBus([node]))
    master.reset()
    master.write(bytes.fromhex("CC5AFC02"))  # 02 is not the complement of FC
    assert master.read(2) == bytes.fromhex("FFFF")  # no AA: the bus stays idle-high
    assert node.latch == ds2413.OFF  # latches unchanged (power-up: both off)


def test_pio_access_read_repeats_the_status_byte():
    node = Ds2413Node(random_roms(np.random.default_rng(2), 1)[0])
    master = BitMaster(SimBus([node]))
    master.reset()
    master.write(bytes.fromhex("CCF5"))
    # power-up: both latches 1, pins 1 -> low nibble 1111, upper nibble 0000
    assert master.read(3) == bytes.fromhex("0F0F0F")


def test_status_byte_encoding_and_decoding():
    assert ds2413.status_byte(0, 0, 0, 0) == 0xF0
    assert ds2413.status_byte(1, 1, 0, 0) == 0xC3
    assert ds2413.decode_status(0xC3).latch == ds2413.Latch(upper=False, lower=True)
    assert ds2413.decode_status(0xC4) is None  # upper nibble is not the complement


@pytest.mark.parametrize(
    ("latch", "data"),
    [
        (ds2413.Latch(), "5AFF00"),
        (ds2413.Latch(upper=True), "5AFE01"),
        (ds2413.Latch(lower=True), "5AFD02"),
        (ds2413.Latch(upper=True, lower=True), "5AFC03"),
    ],
)
def test_write_bytes(latch, data):
    assert ds2413.write_bytes(latch) == bytes.fromhex(data)


def test_match_rom_addresses_one_node_only():
    roms = random_roms(np.random.default_rng(3), 5)
    bus = bus_of(roms)
    master = BitMaster(bus)
    target = ds2413.Latch(upper=True, lower=False)
    assert write_latch(master, roms[2], target) == target
    assert [n.latch for n in bus.nodes] == [ds2413.OFF] * 2 + [target] + [ds2413.OFF] * 2
    assert read_status(master, roms[2]).latch == target


def test_write_to_an_absent_switch_is_a_fault():
    roms = random_roms(np.random.default_rng(4), 3)
    master = BitMaster(bus_of(roms[:2]))
    with pytest.raises(DeviceFault, match="did not confirm"):
        write_latch(master, roms[2], ds2413.Latch(upper=True))


# -- the search ----------------------------------------------------------------------------


def test_search_triplets_of_two_hand_made_roms():
    # Both have family 3A = 0b00111010, so bits 0..7 are forced: (id, cmp, taken) is
    # (0, 1, 0) where the bit is 0 and (1, 0, 1) where it is 1. Their serials start
    # 0x00 and 0x01: bit 8 is 0 in one and 1 in the other, both pull the id slot low
    # and both the complement slot -> (0, 0, 0), the first pass takes 0.
    low = RomId.make(0x3A, bytes([0x00, 1, 2, 3, 4, 5]))
    high = RomId.make(0x3A, bytes([0x01, 1, 2, 3, 4, 5]))
    master = RecordingMaster(bus_of([high, low]))
    found = search(master)
    assert found == [low, high]
    first_pass = master.record[:64]
    family_bits = [0, 1, 0, 1, 1, 1, 0, 0]
    assert first_pass[:8] == [(0, 1, 0) if b == 0 else (1, 0, 1) for b in family_bits]
    assert first_pass[8] == (0, 0, 0)
    # second pass: the last discrepancy (bit 8) is taken the other way
    assert master.record[64 + 8] == (0, 0, 1)
    assert len(master.record) == 128


def test_search_on_an_empty_bus_finds_nothing():
    assert search(BitMaster(SimBus([]))) == []


def test_search_skips_a_dead_node():
    roms = random_roms(np.random.default_rng(5), 6)
    found = search(BitMaster(bus_of(roms, dead={3})))
    assert sorted(found) == sorted(roms[:3] + roms[4:])


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**32 - 1), st.booleans())
def test_search_finds_every_rom_exactly_once(count, seed, similar):
    rng = np.random.default_rng(seed)
    if similar:
        # serials from a tiny alphabet share long prefixes: many discrepancies
        serials = {bytes(rng.integers(0, 2, size=6, dtype=np.uint8)) for _ in range(count)}
        roms = [RomId.make(0x3A, s) for s in serials]
    else:
        roms = random_roms(rng, count)
    rng.shuffle(roms)
    found = search(BitMaster(bus_of(roms)))
    assert len(found) == len(roms)
    assert set(found) == set(roms)
    # AN187 returns ROMs in ascending order of their bits read LSB first
    keys = [[r.bit(i) for i in range(64)] for r in found]
    assert keys == sorted(keys)
