"""A bit-level simulated 1-Wire bus with DS2413 nodes.

Every time slot is a wired AND: the master releases (1) or pulls low (0), every
node releases or pulls low, and everyone sees the result. A node is a generator
that yields the bit it drives in the next slot and receives the line's value,
so ROM functions (Match, Skip, Search, Read) and the DS2413's PIO Access
Write/Read are modelled at the level of the wire, after the DS2413 datasheet.
Master byte operations are LSB first.

Two shortcuts keep a bus of a hundred nodes fast without changing what the wire
shows: a node's programme starts at its first time slot, not at the reset, and a
Match ROM written as whole bytes sends to sleep at once every node whose ROM it
does not name (those nodes only release the line until they would have dropped
out, so the slots' values are the master's bits either way).
"""

from __future__ import annotations

from collections.abc import Generator

from chainfold.hardware import ds2413
from chainfold.hardware.driver.onewire import MATCH_ROM, READ_ROM, SEARCH_ROM, SKIP_ROM
from chainfold.hardware.rom import RomId

__all__ = ["Ds2413Node", "SimBus", "BitMaster"]

_Program = Generator[int, int, None]


class Ds2413Node:
    """One DS2413: its ROM, its two output latches, its 1-Wire state machine.

    ``alive`` False models a node that does not answer (no presence, no slots); its
    latches stay at their power-up 1, so electrically it is an idle rung.
    """

    def __init__(self, rom: RomId, alive: bool = True) -> None:
        self.rom = rom
        self.alive = alive
        self.watch: set | None = None  # a set this node is in while a latch is 0 (its chain's)
        self._a = self._b = 1  # power-up: both transistors off
        self.asleep = True
        self.output = 1
        self._program: _Program | None = None

    @property
    def pioa_latch(self) -> int:
        return self._a

    @pioa_latch.setter
    def pioa_latch(self, value: int) -> None:
        self._a = value
        self._watched()

    @property
    def piob_latch(self) -> int:
        return self._b

    @piob_latch.setter
    def piob_latch(self, value: int) -> None:
        self._b = value
        self._watched()

    def _watched(self) -> None:
        if self.watch is not None:
            if self._a == 0 or self._b == 0:
                self.watch.add(self)
            else:
                self.watch.discard(self)

    def power_up(self) -> None:
        """A reset of the chip (a brown-out): both latches back to 1, every node LOW."""
        self.pioa_latch = self.piob_latch = 1

    @property
    def latch(self) -> ds2413.Latch:
        return ds2413.Latch(upper=self.pioa_latch == 0, lower=self.piob_latch == 0)

    def status(self) -> int:
        # An output whose transistor is off reads high (the half-bridge input pulls it up).
        return ds2413.status_byte(
            self.pioa_latch, self.pioa_latch, self.piob_latch, self.piob_latch
        )

    def reset(self) -> bool:
        """Reset pulse; returns this node's presence."""
        self._program = None
        if not self.alive:
            self.asleep = True
            return False
        self.asleep = False
        self.output = 1  # the programme's first slot only listens
        return True

    def sleep(self) -> None:
        """Drop out until the next reset (as on a ROM mismatch)."""
        self.asleep, self._program, self.output = True, None, 1

    def slot(self, line: int) -> None:
        """The line's value in the slot just ended; prepares the next slot's output."""
        if self.asleep:
            return
        if self._program is None:
            self._program = self._run()
            next(self._program)
        self.output = self._program.send(line)

    # -- the node's programme, one bit per yield ---------------------------------
    def _receive_bit(self):
        line = yield 1
        return line

    def _receive_byte(self):
        value = 0
        for i in range(8):
            value |= (yield from self._receive_bit()) << i
        return value

    def _send_byte(self, value: int):
        for i in range(8):
            yield value >> i & 1

    def _sleep(self):
        # Waits for the next reset; the bus skips sleeping nodes.
        self.asleep = True
        while True:
            yield 1

    def _run(self):
        command = yield from self._receive_byte()
        if command == MATCH_ROM:
            for i in range(64):
                if (yield from self._receive_bit()) != self.rom.bit(i):
                    yield from self._sleep()
        elif command == SEARCH_ROM:
            for i in range(64):
                bit = self.rom.bit(i)
                yield bit
                yield bit ^ 1
                if (yield from self._receive_bit()) != bit:
                    yield from self._sleep()
        elif command == READ_ROM:
            for byte in self.rom.data:
                yield from self._send_byte(byte)
        elif command != SKIP_ROM:
            yield from self._sleep()
        yield from self._function()

    def _function(self):
        command = yield from self._receive_byte()
        if command == ds2413.PIO_ACCESS_READ:
            while True:
                yield from self._send_byte(self.status())
        if command != ds2413.PIO_ACCESS_WRITE:
            yield from self._sleep()
        while True:
            value = yield from self._receive_byte()
            inverted = yield from self._receive_byte()
            if inverted != value ^ 0xFF:
                yield from self._sleep()  # the datasheet: no change, no confirmation
            self.pioa_latch = value & 1
            self.piob_latch = value >> 1 & 1
            yield from self._send_byte(ds2413.CONFIRM)
            yield from self._send_byte(self.status())


class SimBus:
    """One 1-Wire bus: a list of nodes and wired-AND time slots."""

    def __init__(self, nodes: list[Ds2413Node]) -> None:
        self.nodes = nodes
        self._awake: list[Ds2413Node] = []
        self._fresh = False  # no slot since the last reset

    def reset(self) -> bool:
        presence = [node.reset() for node in self.nodes]
        self._awake = [n for n, p in zip(self.nodes, presence, strict=True) if p]
        self._fresh = True
        return any(presence)

    def write(self, data: bytes) -> None:
        """The master writes whole bytes, LSB first."""
        if self._fresh and len(data) >= 9 and data[0] == MATCH_ROM:
            named = bytes(data[1:9])
            for node in self._awake:
                if node.rom.data != named:
                    node.sleep()
            self._awake = [n for n in self._awake if not n.asleep]
        for byte in data:
            for i in range(8):
                self.slot(byte >> i & 1)

    def slot(self, master_bit: int) -> int:
        """One time slot: the master drives ``master_bit`` (1 = release, read)."""
        self._fresh = False
        line = master_bit
        for node in self._awake:
            line &= node.output
        for node in self._awake:
            node.slot(line)
        self._awake = [n for n in self._awake if not n.asleep]
        return line


class BitMaster:
    """The master's byte and triplet primitives composed from bus time slots."""

    def __init__(self, bus: SimBus) -> None:
        self.bus = bus

    def reset(self) -> bool:
        return self.bus.reset()

    def write(self, data: bytes) -> None:
        self.bus.write(data)

    def read(self, count: int) -> bytes:
        out = bytearray()
        for _ in range(count):
            out.append(sum(self.bus.slot(1) << i for i in range(8)))
        return bytes(out)

    def triplet(self, direction: int) -> tuple[int, int, int]:
        id_bit = self.bus.slot(1)
        cmp_bit = self.bus.slot(1)
        if id_bit != cmp_bit:
            taken = id_bit
        elif id_bit == 0:
            taken = direction & 1
        else:
            taken = 1
        self.bus.slot(taken)
        return id_bit, cmp_bit, taken

    def triplets(self, directions: list[int]) -> list[tuple[int, int, int]]:
        return [self.triplet(d) for d in directions]
