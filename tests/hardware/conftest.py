"""Fixtures of the hardware tests: which controller serves the virtual chain, the firmware.

``controller`` runs a test once against the Python virtual controller and once
against the reference firmware in simavr (``virtual-chain --firmware``); the
firmware case builds it with make and is skipped, with the reason, where the
AVR toolchain or simavr is absent (``python3 dev.py test`` as root installs them).
"""

from __future__ import annotations

import pytest
from support.firmware import firmware_elf


@pytest.fixture(params=["python", "firmware"])
def controller(request) -> tuple[str, ...]:
    """Extra ``chainfold virtual-chain`` options selecting the controller."""
    if request.param == "python":
        return ()
    return ("--firmware", str(firmware_elf()))


@pytest.fixture
def elf() -> str:
    """The reference firmware's ELF path (built once), or a skip saying why it cannot be."""
    return str(firmware_elf())
