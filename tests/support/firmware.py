"""The reference firmware of the tests: built once with make, run in simavr
(``chainfold virtual-chain --firmware ELF``); the tests that need it skip with the reason
where the AVR toolchain or simavr is absent (``python3 dev.py test`` as root installs them).
"""

from __future__ import annotations

import fcntl
import functools
import shutil
import subprocess
from pathlib import Path

import pytest

FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "hardware" / "firmware"
ELF = FIRMWARE_DIR / "build" / "chainfold.elf"
SIMAVR_HEADER = Path("/usr/include/simavr/sim_avr.h")


@functools.cache
def firmware_build() -> str | None:
    """Build firmware and harness once; None when ready, else why it cannot be."""
    missing = [tool for tool in ("avr-gcc", "make", "cc") if shutil.which(tool) is None]
    if missing or not SIMAVR_HEADER.exists():
        what = ", ".join(missing + ([] if SIMAVR_HEADER.exists() else ["libsimavr-dev"]))
        return f"firmware toolchain absent ({what}): apt-get install gcc-avr avr-libc libsimavr-dev"
    # One make at a time: parallel test workers (pytest-xdist) each call this once; the
    # first builds, the others wait on the lock and find everything up to date.
    with open(FIRMWARE_DIR / "Makefile", "rb") as makefile:
        fcntl.flock(makefile, fcntl.LOCK_EX)
        result = subprocess.run(
            ["make", "-C", str(FIRMWARE_DIR)], capture_output=True, text=True, timeout=300
        )
    if result.returncode != 0:
        pytest.fail(f"make -C hardware/firmware failed:\n{result.stdout}\n{result.stderr}")
    return None


def firmware_elf() -> Path:
    """The reference firmware's ELF, built if need be; a skip saying why where it cannot be."""
    reason = firmware_build()
    if reason:
        pytest.skip(reason)
    return ELF
