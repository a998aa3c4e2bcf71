"""A transaction-level 1-Wire bus: the bit-level bus's wire, computed without a slot per node.

``SimBus`` (hardware/sim/bus.py) runs every DS2413's programme one time slot at a time,
so a bus of 161 nodes costs ~10^5 generator steps per ROM search and ~10^3 per switch
write. This bus shows the same wire for any sequence of resets, slots, byte writes and
reads (``tests/hardware/sim/test_hw_fast_bus.py`` compares both on random chains, dead nodes
and random traffic), with three observations:

- Every awake node is in the same phase of the same programme (they all heard the same
  bits since the reset), so one phase describes the bus: the ROM command, Match ROM,
  Search ROM, Read ROM, the function command, PIO Access Read, PIO Access Write.
- The nodes still awake in a ROM phase are those whose first k ROM bits (wire order)
  equal the bits the line carried: with the ROMs sorted by their bits read in wire order
  (``_key``: bit 0 the most significant), that is one contiguous range, found by
  bisection. A search triplet's two read slots are the AND of bit k over the range: the
  first node's bit k, and the complement of the last node's.
- A node that sends (a ROM, a status byte) pulls the line low for a 0; the line is the
  master's bit AND every sender's bit, so one AND over the range gives each slot.

Whole bytes in a receiving phase, a byte-aligned Match ROM and whole status bytes take
one step each instead of eight slots. Dead nodes (``alive`` False) never answer and are
left out; a node's latches are the ``Ds2413Node``'s own, so the chain's circuit reads
them as before.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Sequence
from enum import Enum, auto

from chainfold.hardware import ds2413
from chainfold.hardware.driver.onewire import MATCH_ROM, READ_ROM, SEARCH_ROM, SKIP_ROM
from chainfold.hardware.sim.bus import Ds2413Node

__all__ = ["FastBus"]

_BITS = 64
_TOP = 1 << _BITS


def _key(data: bytes) -> int:
    """A ROM's 64 bits in wire order read as one number, bit 0 the most significant."""
    value = int.from_bytes(data, "little")
    return int(f"{value:064b}"[::-1], 2)


class _Phase(Enum):
    IDLE = auto()  # every node asleep (or none present) until the next reset
    ROM_COMMAND = auto()
    MATCH = auto()
    SEARCH = auto()
    READ_ROM = auto()
    FUNCTION = auto()
    PIO_READ = auto()  # the nodes send their status byte, again and again
    PIO_DATA = auto()  # PIO Access Write: the data byte
    PIO_INVERTED = auto()  # ... its complement
    PIO_CONFIRM = auto()  # the nodes send AA, then their status byte


class FastBus:
    """One 1-Wire bus of DS2413 nodes, with the master's primitives (``OneWireMaster``).

    ``nodes`` in any order (the bus's wiring); ``reset``, ``write``, ``read``,
    ``triplet``, ``triplets`` and ``slot`` behave as ``SimBus`` with a ``BitMaster``.
    """

    def __init__(self, nodes: list[Ds2413Node]) -> None:
        self.nodes = nodes
        alive = sorted((_key(n.rom.data), i) for i, n in enumerate(nodes) if n.alive)
        self._keys = [k for k, _ in alive]
        self._sorted = [nodes[i] for _, i in alive]
        self._index = {n.rom.data: i for i, n in enumerate(self._sorted)}  # ROM -> position
        self._lo, self._hi = 0, 0
        self._phase = _Phase.IDLE
        self._count = 0  # bits of the current field done (ROM bit k; bit of a byte)
        self._value = 0  # bits received so far (LSB first) / the byte being sent
        self._sub = 0  # search: which of the triplet's three slots comes next
        self._data = 0  # PIO write: the data byte received
        self._send = 0  # what the senders' AND gives for the current byte/ROM

    # -- the master's primitives -----------------------------------------------------------
    def reset(self) -> bool:
        """Reset pulse; True when any live node answers with presence."""
        self._lo, self._hi = 0, len(self._keys)
        self._count = self._value = self._sub = 0
        self._phase = _Phase.ROM_COMMAND if self._keys else _Phase.IDLE
        return bool(self._keys)

    def write(self, data: bytes) -> None:
        """The master writes whole bytes, LSB first."""
        fresh = self._phase is _Phase.ROM_COMMAND and self._count == 0
        if fresh and len(data) >= 9 and data[0] == MATCH_ROM:
            # a whole Match ROM: the node it names, at once
            index = self._index.get(bytes(data[1:9]))
            if index is None:
                self._phase = _Phase.IDLE
                return
            self._lo, self._hi = index, index + 1
            self._function()
            data = data[9:]
        for byte in data:
            if not self._byte_written(byte):
                for i in range(8):
                    self.slot(byte >> i & 1)

    def read(self, count: int) -> bytes:
        out = bytearray()
        for _ in range(count):
            byte = self._byte_read()
            if byte is None:
                byte = 0
                for i in range(8):
                    byte |= self.slot(1) << i
            out.append(byte)
        return bytes(out)

    def transaction(self, data: bytes, reads: int) -> tuple[bool, bytes]:
        """A reset pulse, ``data`` written, ``reads`` bytes read: (presence, bytes read).
        A Match-ROM PIO Access Write read back (the driver's switch write) takes one step:
        the node's latches, its AA and status byte, and the bus left as slot by slot."""
        presence = self.reset()
        if (
            reads == 2
            and len(data) == 12
            and data[0] == MATCH_ROM
            and data[9] == ds2413.PIO_ACCESS_WRITE
            and data[11] == data[10] ^ 0xFF
        ):
            index = self._index.get(bytes(data[1:9]))
            if index is None:
                self._phase = _Phase.IDLE
                return presence, b"\xff\xff"
            node = self._sorted[index]
            node.pioa_latch, node.piob_latch = data[10] & 1, data[10] >> 1 & 1
            self._lo, self._hi = index, index + 1
            self._phase, self._count, self._value = _Phase.PIO_DATA, 0, 0  # the next pair
            return presence, bytes((ds2413.CONFIRM, node.status()))
        self.write(data)
        return presence, self.read(reads)

    def triplet(self, direction: int) -> tuple[int, int, int]:
        id_bit = self.slot(1)
        cmp_bit = self.slot(1)
        if id_bit != cmp_bit:
            taken = id_bit
        elif id_bit == 0:
            taken = direction & 1
        else:
            taken = 1
        self.slot(taken)
        return id_bit, cmp_bit, taken

    def triplets(self, directions: Sequence[int]) -> list[tuple[int, int, int]]:
        out = []
        for d in directions:
            if self._phase is not _Phase.SEARCH or self._sub != 0:
                out.append(self.triplet(d))
                continue
            # a whole triplet at once: the range's first and last nodes' bit k
            shift = _BITS - 1 - self._count
            id_bit = self._keys[self._lo] >> shift & 1
            cmp_bit = ~self._keys[self._hi - 1] >> shift & 1
            taken = id_bit if id_bit != cmp_bit else (d & 1 if id_bit == 0 else 1)
            self._narrow(taken)
            out.append((id_bit, cmp_bit, taken))
        return out

    # -- one time slot ----------------------------------------------------------------------
    def slot(self, master_bit: int) -> int:
        """One time slot: the master drives ``master_bit`` (1 = release, read); the line."""
        phase, m = self._phase, master_bit & 1
        if phase is _Phase.IDLE:
            return m
        if phase is _Phase.MATCH:
            self._narrow(m)
            return m
        if phase is _Phase.SEARCH:
            return self._search_slot(m)
        if phase in (_Phase.READ_ROM, _Phase.PIO_READ, _Phase.PIO_CONFIRM):
            line = m & (self._send >> self._count & 1)
            self._count += 1
            self._sent_bit()
            return line
        # a receiving phase: the nodes release the line
        self._value |= m << self._count
        self._count += 1
        if self._count == 8:
            value, self._value, self._count = self._value, 0, 0
            self._received(value)
        return m

    def _search_slot(self, m: int) -> int:
        k, lo, hi = self._count, self._lo, self._hi
        shift = _BITS - 1 - k
        if self._sub == 0:
            self._sub = 1
            return m & (self._keys[lo] >> shift & 1)  # AND of bit k: the range's first node's
        if self._sub == 1:
            self._sub = 2
            return m & (~self._keys[hi - 1] >> shift & 1)  # AND of its complement: the last's
        self._sub = 0
        self._narrow(m)
        return m

    def _narrow(self, bit: int) -> None:
        """ROM bit k (wire order) on the line was ``bit``: the nodes whose bit differs sleep."""
        k = self._count
        self._count = k + 1
        self._prefix(bit, 1)
        if self._phase is not _Phase.IDLE and self._count == _BITS:
            self._function()

    def _prefix(self, value: int, width: int) -> None:
        """Keep the nodes whose next ``width`` ROM bits (key order) read ``value``."""
        keys, lo, hi = self._keys, self._lo, self._hi
        shift = _BITS - (self._count)
        base = (keys[lo] >> (shift + width)) << (shift + width) if lo < hi else 0
        start = base | value << shift
        self._lo = bisect_left(keys, start, lo, hi)
        self._hi = bisect_left(keys, start + (1 << shift), self._lo, hi)
        if self._lo == self._hi:
            self._phase = _Phase.IDLE

    def _sent_bit(self) -> None:
        """After a slot of a sending phase: the next byte (or the end of the ROM)."""
        phase = self._phase
        if phase is _Phase.READ_ROM:
            if self._count == _BITS:
                self._function()
        elif self._count == 8:
            self._count = 0
            if phase is _Phase.PIO_CONFIRM and self._sub == 0:
                self._sub, self._send = 1, self._status()
            elif phase is _Phase.PIO_CONFIRM:
                self._phase, self._value = _Phase.PIO_DATA, 0
            else:
                self._send = self._status()

    def _received(self, value: int) -> None:
        """A whole byte received in a receiving phase."""
        phase = self._phase
        if phase is _Phase.ROM_COMMAND:
            if value == MATCH_ROM:
                self._phase = _Phase.MATCH
            elif value == SEARCH_ROM:
                self._phase, self._sub = _Phase.SEARCH, 0
            elif value == READ_ROM:
                self._phase = _Phase.READ_ROM
                self._send = self._and_of(lambda n: int.from_bytes(n.rom.data, "little"))
            elif value == SKIP_ROM:
                self._function()
            else:
                self._phase = _Phase.IDLE
        elif phase is _Phase.FUNCTION:
            if value == ds2413.PIO_ACCESS_READ:
                self._phase, self._send = _Phase.PIO_READ, self._status()
            elif value == ds2413.PIO_ACCESS_WRITE:
                self._phase = _Phase.PIO_DATA
            else:
                self._phase = _Phase.IDLE
        elif phase is _Phase.PIO_DATA:
            self._data, self._phase = value, _Phase.PIO_INVERTED
        elif phase is _Phase.PIO_INVERTED:
            if value != self._data ^ 0xFF:
                self._phase = _Phase.IDLE  # the datasheet: no change, no confirmation
                return
            for node in self._sorted[self._lo : self._hi]:
                node.pioa_latch = self._data & 1
                node.piob_latch = self._data >> 1 & 1
            self._phase, self._send, self._sub = _Phase.PIO_CONFIRM, ds2413.CONFIRM, 0

    def _function(self) -> None:
        self._phase, self._count, self._value = _Phase.FUNCTION, 0, 0

    def _status(self) -> int:
        return self._and_of(Ds2413Node.status)

    def _and_of(self, bits_of) -> int:
        """The wired AND of every awake node's bits (what their sending shows on the line)."""
        out = -1
        for node in self._sorted[self._lo : self._hi]:
            out &= bits_of(node)
        return out

    # -- whole bytes in one step --------------------------------------------------------------
    def _byte_written(self, byte: int) -> bool:
        """A whole byte written at a byte boundary, handled at once (False: slot by slot)."""
        phase = self._phase
        if phase is _Phase.IDLE:
            return True
        if phase is _Phase.MATCH and self._count % 8 == 0:
            value = int(f"{byte:08b}"[::-1], 2)  # its bits in key order
            self._count += 8
            self._prefix(value, 8)
            if self._phase is not _Phase.IDLE and self._count == _BITS:
                self._function()
            return True
        if self._count == 0 and phase in (
            _Phase.ROM_COMMAND,
            _Phase.FUNCTION,
            _Phase.PIO_DATA,
            _Phase.PIO_INVERTED,
        ):
            self._received(byte)
            return True
        return False

    def _byte_read(self) -> int | None:
        """A whole byte of read slots at a byte boundary, at once (None: slot by slot)."""
        phase = self._phase
        if phase is _Phase.IDLE:
            return 0xFF
        if self._count == 0 and phase in (_Phase.PIO_READ, _Phase.PIO_CONFIRM):
            byte = self._send & 0xFF
            self._count = 8
            self._sent_bit()
            return byte
        return None
