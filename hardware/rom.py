"""64-bit 1-Wire ROM IDs: family code, 48-bit serial number, CRC8.

A ROM is written as 16 upper-case hex digits in wire order: the family code
first, the CRC last (the state-file and command-line form).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.hardware.crc import crc8_maxim
from chainfold.planner.errors import InputError

__all__ = ["DS2413_FAMILY", "RomId", "random_roms"]

#: Family code of the DS2413 dual-channel addressable switch.
DS2413_FAMILY = 0x3A


@dataclass(frozen=True, order=True)
class RomId:
    """One device's ROM ID as its 8 bytes in wire order (family code first)."""

    data: bytes

    def __post_init__(self) -> None:
        if not isinstance(self.data, bytes) or len(self.data) != 8:
            raise InputError(f"a ROM ID is 8 bytes, got {self.data!r}")
        object.__setattr__(self, "_hash", hash(self.data))

    def __hash__(self) -> int:  # computed once: ROMs key the driver's sets and maps
        return self._hash

    @classmethod
    def from_hex(cls, text: str) -> RomId:
        """A ROM from 16 hex digits in wire order; refuses a bad CRC."""
        try:
            data = bytes.fromhex(text)
        except (ValueError, TypeError):
            raise InputError(f"a ROM ID is 16 hex digits, got {text!r}") from None
        rom = cls(data) if len(data) == 8 else None
        if rom is None:
            raise InputError(f"a ROM ID is 16 hex digits, got {text!r}")
        if not rom.crc_ok:
            raise InputError(f"ROM ID {text} has a wrong CRC")
        return rom

    @classmethod
    def from_bits(cls, bits: list[int]) -> RomId:
        """A ROM from its 64 bits in wire order (LSB of the family code first)."""
        value = sum(int(b) << i for i, b in enumerate(bits))
        return cls(value.to_bytes(8, "little"))

    @classmethod
    def make(cls, family: int, serial: bytes) -> RomId:
        """A ROM with a valid CRC from a family code and a 6-byte serial number."""
        body = bytes([family]) + bytes(serial)
        return cls(body + bytes([crc8_maxim(body)]))

    @property
    def family(self) -> int:
        return self.data[0]

    @property
    def crc_ok(self) -> bool:
        return crc8_maxim(self.data) == 0

    def bit(self, index: int) -> int:
        """Bit ``index`` (0..63) in wire order."""
        return (self.data[index // 8] >> (index % 8)) & 1

    def hex(self) -> str:
        return self.data.hex().upper()

    def __str__(self) -> str:
        return self.hex()


def random_roms(rng: np.random.Generator, count: int, family: int = DS2413_FAMILY) -> list[RomId]:
    """``count`` distinct valid ROM IDs with random serial numbers."""
    roms: dict[bytes, RomId] = {}
    while len(roms) < count:
        rom = RomId.make(family, rng.integers(0, 256, size=6, dtype=np.uint8).tobytes())
        roms[rom.data] = rom
    return list(roms.values())
