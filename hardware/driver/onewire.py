"""Host-side 1-Wire: ROM functions, the search algorithm (Maxim AN187), DS2413 access.

Everything works over a ``OneWireMaster``: reset/presence, byte write/read and
the search triplet, the primitives a DS2480B/DS2482-style master (and the
chainfold controller) offers. The functions are tested on the bit-level bus of
``sim_bus`` and run unchanged over the serial link.

A master may also offer ``access``: several transactions (each a reset, bytes written,
bytes read) in one call — the controller's ``OW_ACCESS`` extension, one serial round
trip for what takes four commands otherwise (docs/protocol.md "Transactions"). The bus
sees the same bytes either way; ``write_latches`` and ``search`` use it where offered.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence
from typing import Protocol

from chainfold.hardware import ds2413
from chainfold.hardware.errors import DeviceFault
from chainfold.hardware.rom import RomId

__all__ = [
    "OneWireMaster",
    "SEARCH_ROM",
    "MATCH_ROM",
    "SKIP_ROM",
    "READ_ROM",
    "search",
    "write_latch",
    "write_latches",
    "latch_access",
    "read_status",
    "Access",
]

SEARCH_ROM = 0xF0
MATCH_ROM = 0x55
SKIP_ROM = 0xCC
READ_ROM = 0x33

#: One transaction: the bytes written after a reset pulse, and how many are read then.
Access = tuple[bytes, int]


class OneWireMaster(Protocol):
    """The primitives of one 1-Wire bus."""

    def reset(self) -> bool:
        """Reset pulse; True when at least one device answered with presence."""

    def write(self, data: bytes) -> None: ...

    def read(self, count: int) -> bytes: ...

    def triplet(self, direction: int) -> tuple[int, int, int]:
        """Read a bit and its complement, then write the chosen direction.

        Returns (id_bit, cmp_bit, taken): taken is the forced bit when they differ,
        ``direction`` when both are 0 (a discrepancy), 1 when both are 1 (nobody).
        """

    def triplets(self, directions: list[int]) -> list[tuple[int, int, int]]:
        """``triplet`` once per direction, in order (one frame over the serial link)."""


def search(master: OneWireMaster) -> list[RomId]:
    """Every ROM on the bus, each once, in search order (AN187); each CRC checked.

    Raises DeviceFault when the bus stops answering mid-search or a ROM's CRC is wrong.
    """
    roms: list[RomId] = []
    last_discrepancy = -1
    previous: RomId | None = None
    access = getattr(master, "access", None)
    while True:
        if access is not None:
            present = access([(bytes([SEARCH_ROM]), 0)])[0][0]
        else:
            present = master.reset()
            if present:
                master.write(bytes([SEARCH_ROM]))
        if not present:
            return roms
        # The direction of every bit is known before the pass (AN187): the previous
        # ROM's bit below the last discrepancy, 1 at it, 0 above it.
        directions = [
            previous.bit(i) if i < last_discrepancy else int(i == last_discrepancy)
            for i in range(64)
        ]
        bits: list[int] = []
        last_zero = -1
        for index, (id_bit, cmp_bit, taken) in enumerate(master.triplets(directions)):
            if id_bit and cmp_bit:
                raise DeviceFault(f"1-Wire search lost every device at bit {index}")
            if not id_bit and not cmp_bit and taken == 0:
                last_zero = index
            bits.append(taken)
        rom = RomId.from_bits(bits)
        if not rom.crc_ok:
            raise DeviceFault(f"1-Wire search found ROM {rom} with a wrong CRC")
        roms.append(rom)
        previous = rom
        last_discrepancy = last_zero
        if last_discrepancy < 0:
            return roms


def _select(master: OneWireMaster, rom: RomId | None) -> None:
    if not master.reset():
        raise DeviceFault("no presence pulse on the 1-Wire bus")
    master.write(bytes([SKIP_ROM]) if rom is None else bytes([MATCH_ROM]) + rom.data)


def _selector(rom: RomId | None) -> bytes:
    return bytes([SKIP_ROM]) if rom is None else bytes([MATCH_ROM]) + rom.data


@functools.lru_cache(maxsize=1 << 16)
def latch_access(rom: RomId | None, latch: ds2413.Latch) -> Access:
    """The transaction that sets one DS2413's latches (``rom`` None: every switch, Skip
    ROM): select, PIO Access Write, then read the confirmation and the status byte."""
    return _selector(rom) + ds2413.write_bytes(latch), 2


@functools.lru_cache(maxsize=16)
def _plain_confirmation(latch: ds2413.Latch) -> bytes:
    """AA and the status byte of a switch holding ``latch`` whose pins read as its latches."""
    a, b = int(not latch.upper), int(not latch.lower)
    return bytes((ds2413.CONFIRM, ds2413.status_byte(a, a, b, b)))


def _confirmed(rom: RomId | None, latch: ds2413.Latch, presence: bool, answer: bytes):
    """The latch a switch confirmed for a PIO write, or DeviceFault."""
    if presence and answer == _plain_confirmation(latch):
        return latch  # the common answer, decoded once (the checks below pass on it)
    if not presence:
        raise DeviceFault("no presence pulse on the 1-Wire bus")
    confirm, status = answer
    decoded = ds2413.decode_status(status)
    if confirm != ds2413.CONFIRM or decoded is None:
        name = "every switch" if rom is None else f"switch {rom}"
        raise DeviceFault(f"{name} did not confirm its PIO write (got {confirm:02X} {status:02X})")
    if rom is not None and decoded.latch != latch:
        raise DeviceFault(f"switch {rom} latched {decoded.latch} instead of {latch}")
    return decoded.latch


def write_latch(master: OneWireMaster, rom: RomId | None, latch: ds2413.Latch) -> ds2413.Latch:
    """Set one DS2413's half-bridges (``rom`` None: every device, Skip ROM).

    Checks the 0xAA confirmation and the status byte; returns the latch read back.
    Raises DeviceFault when the switch does not confirm (absent, dead, bad transfer).
    """
    return next(write_latches(master, [(rom, latch)]))[1]


def write_latches(
    master: OneWireMaster,
    writes: Sequence[tuple[RomId | None, ds2413.Latch]],
    resync: bool = False,
) -> Iterator[tuple[RomId | None, ds2413.Latch]]:
    """Set several switches in order, each confirmed: yields (rom, latch read back) as each
    is confirmed and raises DeviceFault at the first that is not (``write_latch``).

    ``resync``: a bare reset pulse first (the first after a power phase re-synchronises
    the master). With a master that offers ``access`` every transaction goes in as few
    calls as it takes (the later ones of a batch have run when an earlier one fails: a
    caller counts their latches unknown); otherwise one reset, write, write, read each.
    """
    access = getattr(master, "access", None)
    if access is not None:
        accesses = [(b"", 0)] * resync + [latch_access(rom, latch) for rom, latch in writes]
        answers = access(accesses)[resync:] if accesses else []
        for (rom, latch), (presence, answer) in zip(writes, answers, strict=True):
            yield rom, _confirmed(rom, latch, presence, answer)
        return
    if resync:
        master.reset()
    for rom, latch in writes:
        presence = master.reset()
        if presence:
            master.write(_selector(rom))
            master.write(ds2413.write_bytes(latch))
            answer = master.read(2)
        yield rom, _confirmed(rom, latch, presence, answer if presence else b"")


def read_status(master: OneWireMaster, rom: RomId) -> ds2413.PioStatus:
    """One DS2413's PIO status (PIO Access Read), read twice and compared."""
    _select(master, rom)
    master.write(bytes([ds2413.PIO_ACCESS_READ]))
    first, second = master.read(2)
    decoded = ds2413.decode_status(first)
    if decoded is None or first != second:
        raise DeviceFault(f"switch {rom} gave an unreadable PIO status ({first:02X} {second:02X})")
    return decoded
