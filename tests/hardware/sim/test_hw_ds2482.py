"""The emulated DS2482-800 (hardware/sim/ds2482.py) against its datasheet, through I²C events.

Each test drives the chip as the firmware's TWI master does (START + address byte,
bytes written, bytes read, STOP) and checks what the datasheet says the chip
answers: codes and read-back values written out by hand from its tables, the busy
flag for the 1-Wire durations, refused commands while busy, and a 1-Wire search
through the Triplet command that must find exactly the ROMs put on the bus.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.hardware.rom import RomId, random_roms
from chainfold.hardware.sim.bus import Ds2413Node, SimBus
from chainfold.hardware.sim.cosim import ds2482_chips
from chainfold.hardware.sim.ds2482 import T_RESET_US, T_SLOT_US, Ds2482
from chainfold.hardware.sim.i2c import I2cBus

ADDRESS = 0x18


class Master:
    """A TWI master on an I2cBus with one DS2482 at ADDRESS; ``t`` advances by hand."""

    def __init__(self, buses: list[SimBus]) -> None:
        self.chip = Ds2482(buses + [SimBus([]) for _ in range(8 - len(buses))])
        self.twi = I2cBus({ADDRESS: self.chip})
        self.t = 0.0

    def write(self, *data: int) -> list[bool]:
        """One write transfer; the acknowledge of the address and of each byte."""
        acks = [self.twi.event(self.t, "S", ADDRESS << 1, 0)[0]]
        acks += [self.twi.event(self.t, "W", ADDRESS << 1, b)[0] for b in data]
        self.twi.event(self.t, "P", ADDRESS << 1, 0)
        return acks

    def read(self, count: int = 1) -> list[int]:
        self.twi.event(self.t, "S", ADDRESS << 1 | 1, 0)
        out = [
            self.twi.event(self.t, "R", ADDRESS << 1 | 1, int(i < count - 1))[1]
            for i in range(count)
        ]
        self.twi.event(self.t, "P", ADDRESS << 1 | 1, 0)
        return out

    def idle(self) -> int:
        """Poll the status (pointer on it) every 10 µs until 1WB clears; the status."""
        while True:
            status = self.read()[0]
            if not status & 0x01:
                return status
            self.t += 10.0


def nodes(count: int, seed: int = 0) -> list[Ds2413Node]:
    return [Ds2413Node(rom) for rom in random_roms(np.random.default_rng(seed), count)]


def test_device_reset_reads_rst_and_ll_and_the_address_is_acknowledged():
    m = Master([])
    assert m.write(0xF0) == [True, True]
    assert m.read() == [0x18]  # RST | LL, the datasheet's state after a reset
    # an address no chip has is not acknowledged
    assert I2cBus({ADDRESS: m.chip}).event(0.0, "S", 0x19 << 1, 0)[0] is False


def test_write_configuration_needs_the_complement_and_clears_rst():
    m = Master([])
    assert m.write(0xD2, 0x11) == [True, True, False]  # upper nibble not ~lower: refused
    assert m.read() == [0x18] and m.chip.config == 0  # ignored: pointer still on status
    assert m.write(0xD2, 0xE1) == [True, True, True]  # APU: 1 with its complement E
    assert m.read() == [0x01]  # read pointer on the configuration, upper nibble 0
    assert m.write(0xE1, 0xF0) == [True, True, True]
    assert m.read() == [0x08]  # RST cleared, LL still high


@pytest.mark.parametrize(
    ("channel", "code", "echo"),
    [(0, 0xF0, 0xB8), (1, 0xE1, 0xB1), (2, 0xD2, 0xAA), (3, 0xC3, 0xA3)]
    + [(4, 0xB4, 0x9C), (5, 0xA5, 0x95), (6, 0x96, 0x8E), (7, 0x87, 0x87)],
)
def test_channel_select_codes_and_their_read_back(channel, code, echo):
    m = Master([])
    assert m.write(0xC3, code) == [True, True, True]
    assert m.read() == [echo] and m.chip.channel == channel


def test_invalid_codes_pointers_and_extra_bytes_are_not_acknowledged():
    m = Master([])
    assert m.write(0xC3, 0x00) == [True, True, False] and m.chip.channel == 0
    assert m.write(0xE1, 0x00) == [True, True, False]  # no such register
    assert m.write(0x55) == [True, False]  # no such command
    assert m.write(0xB4, 0xFF) == [True, True, False]  # 1-Wire Reset has no parameter


def test_reset_keeps_1wb_set_for_its_duration_and_refuses_commands_meanwhile():
    bus = SimBus(nodes(2))
    m = Master([bus])
    assert m.write(0xB4) == [True, True]
    m.t = T_RESET_US - 1.0
    assert m.read()[0] & 0x01  # still busy just before t_RSTL + t_RSTH
    assert m.write(0xA5, 0xCC) == [True, False, False]  # refused while busy: nothing written
    assert m.chip.refused == 1
    assert m.write(0xE1, 0xF0) == [True, True, True]  # Set Read Pointer is always taken
    m.t = T_RESET_US
    assert m.read() == [0x1A]  # idle: RST (never configured), LL, PPD (two nodes answered)


def test_a_status_read_while_busy_holds_until_1wb_clears_and_an_idle_one_until_a_command():
    m = Master([SimBus(nodes(1))])
    m.write(0xB4)
    m.twi.event(m.t, "S", ADDRESS << 1 | 1, 0)
    _, status, hold = m.twi.event(m.t + 5.0, "R", ADDRESS << 1 | 1, 1)
    assert status & 0x01 and hold == pytest.approx(T_RESET_US)
    _, status, hold = m.twi.event(T_RESET_US, "R", ADDRESS << 1 | 1, 0)
    assert not status & 0x01 and hold == math.inf
    m.twi.event(T_RESET_US, "P", ADDRESS << 1 | 1, 0)


def test_no_presence_on_an_empty_channel():
    m = Master([])
    m.write(0xB4)
    m.t += T_RESET_US
    assert m.idle() & 0x02 == 0


def test_write_and_read_byte_time_eight_slots_and_read_rom_returns_the_rom():
    node = nodes(1, seed=3)[0]
    m = Master([SimBus([node])])
    m.write(0xB4)
    m.t += T_RESET_US
    assert m.idle() & 0x02
    start = m.t
    m.write(0xA5, 0x33)  # Read ROM
    assert m.read()[0] & 0x01
    m.t = start + 8 * T_SLOT_US
    assert not m.idle() & 0x01
    rom = []
    for _ in range(8):
        m.write(0x96)
        m.t += 8 * T_SLOT_US
        m.idle()
        m.write(0xE1, 0xE1)  # the data register
        rom.append(m.read()[0])
    assert bytes(rom) == node.rom.data


def test_single_bit_reads_the_line_into_sbr():
    m = Master([SimBus(nodes(1))])
    assert m.write(0x87, 0x80) == [True, True, True]  # a write-1 / read slot: line high
    m.t += T_SLOT_US
    assert m.idle() & 0x20


def search(m: Master) -> list[RomId]:
    """The AN187 search, each position through the Triplet command (78h)."""
    found: list[RomId] = []
    last_discrepancy = -1
    previous: list[int] = []
    while True:
        m.write(0xB4)
        m.t += T_RESET_US
        if not m.idle() & 0x02:
            return found
        m.write(0xA5, 0xF0)  # Search ROM
        m.t += 8 * T_SLOT_US
        m.idle()
        bits, discrepancy = [], -1
        for i in range(64):
            direction = previous[i] if i < last_discrepancy else int(i == last_discrepancy)
            m.write(0x78, 0x80 if direction else 0x00)
            m.t += 3 * T_SLOT_US
            status = m.idle()
            id_bit, cmp_bit, taken = status >> 5 & 1, status >> 6 & 1, status >> 7 & 1
            if id_bit and cmp_bit:
                return found  # nobody left on the bus
            if not id_bit and not cmp_bit and not taken:
                discrepancy = i
            bits.append(taken)
        found.append(RomId.from_bits(bits))
        previous, last_discrepancy = bits, discrepancy
        if last_discrepancy < 0:
            return found


@settings(max_examples=15, deadline=None)
@given(count=st.integers(1, 12), seed=st.integers(0, 2**16))
def test_a_triplet_search_finds_exactly_the_roms_on_the_bus(count, seed):
    population = nodes(count, seed)
    m = Master([SimBus(list(population))])
    found = search(m)
    assert sorted(r.data for r in found) == sorted(n.rom.data for n in population)
    assert all(r.crc_ok for r in found)


def test_triplet_takes_the_direction_on_a_discrepancy_and_the_forced_bit_otherwise():
    # two ROMs that differ in bit 0 (the family code's LSB): both bits read 0 there
    a = RomId.make(0x3A, bytes(6))
    b = RomId.make(0x3B, bytes(6))
    for direction, expected in ((0, a), (1, b)):
        m = Master([SimBus([Ds2413Node(a), Ds2413Node(b)])])
        m.write(0xB4)
        m.t += T_RESET_US
        m.idle()
        m.write(0xA5, 0xF0)
        m.t += 8 * T_SLOT_US
        m.idle()
        m.write(0x78, 0x80 if direction else 0x00)
        m.t += 3 * T_SLOT_US
        status = m.idle()
        assert (status >> 5 & 1, status >> 6 & 1, status >> 7 & 1) == (0, 0, direction)
        # the next position (bit 1 of 3A/3B is 1 for both): forced 1, no discrepancy
        m.write(0x78, 0x00)
        m.t += 3 * T_SLOT_US
        status = m.idle()
        assert (status >> 5 & 1, status >> 6 & 1, status >> 7 & 1) == (1, 0, expected.bit(1))


def test_the_board_has_three_chips_with_bus_j_on_chip_j_over_8_channel_j_mod_8():
    buses = [SimBus(nodes(1, seed=j)) for j in range(10)]
    twi = ds2482_chips(buses)
    assert sorted(twi.slaves) == [0x18, 0x19, 0x1A]
    assert twi.slaves[0x19].masters[1].bus is buses[9]
    assert twi.slaves[0x1A].masters[0].bus.nodes == []
