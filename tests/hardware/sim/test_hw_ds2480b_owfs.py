"""The emulated DS2480B adapter: hand-worked bytes, and Debian's OWFS reading the bus.

OWFS (owserver, owdir, owread, owwrite) is 1-Wire software written by others:
it must find exactly the simulated DS2413 ROMs of the state file, and its
PIO.A/PIO.B writes must set the simulated latches the way the DS2413 datasheet
says (OWFS's PIO = 1 means the transistor conducts: latch bit 0).
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import time

import numpy as np
import pytest
from support.hw_helpers import read_state, virtual_chain

from chainfold.hardware.driver.onewire import SEARCH_ROM
from chainfold.hardware.rom import random_roms
from chainfold.hardware.sim.bus import Ds2413Node, SimBus
from chainfold.hardware.sim.ds2480b import MODE_COMMAND, MODE_DATA, Ds2480b

OWFS = all(shutil.which(t) for t in ("owserver", "owdir", "owread", "owwrite"))
needs_owfs = pytest.mark.skipif(
    not OWFS, reason="OWFS absent (apt-get install owserver ow-shell; python3 dev.py test as root)"
)


def chip_with(count: int, seed: int = 3):
    roms = random_roms(np.random.default_rng(seed), count)
    nodes = [Ds2413Node(r) for r in roms]
    chip = Ds2480b(SimBus(nodes))
    assert chip.feed(bytes([0xC1])) == b""  # the timing byte is not answered
    return chip, nodes, roms


def test_reset_answers_presence_and_chip_revision():
    chip, _, _ = chip_with(2)
    assert chip.feed(bytes([0xC1])) == bytes([0xCD])  # 110 011 01: revision 3, presence
    empty = Ds2480b(SimBus([]))
    empty.feed(bytes([0xC1]))
    assert empty.feed(bytes([0xC5])) == bytes([0xCF])  # no presence


def test_configuration_write_and_read_back():
    chip, _, _ = chip_with(1)
    assert chip.feed(bytes([0x45])) == bytes([0x44])  # W1LT = 10 us, bit 0 cleared
    assert chip.feed(bytes([0x0F])) == bytes([0x00])  # baud rate read: 9600
    assert chip.feed(bytes([0x71 | 0x06])) == bytes([0x76])  # 115200
    assert chip.feed(bytes([0x0F])) == bytes([0x06])


def test_single_bit_reads_the_wired_and():
    chip, _, _ = chip_with(1)
    chip.feed(bytes([0xC1]))
    # Read ROM, then 8 read slots: the family code 0x3A, LSB first
    chip.feed(bytes([MODE_DATA, 0x33, MODE_COMMAND]))
    answers = chip.feed(bytes([0x91] * 8))
    bits = [a & 1 for a in answers]
    assert sum(b << i for i, b in enumerate(bits)) == 0x3A
    assert all(a & 0xFC == 0x90 for a in answers)
    assert all(a & 0x03 in (0, 3) for a in answers)


def test_data_mode_escapes_e3_and_reads_back():
    chip, _, _ = chip_with(1)
    chip.feed(bytes([0xC1, MODE_DATA]))
    assert chip.feed(bytes([0xCC, MODE_COMMAND, MODE_COMMAND])) == bytes([0xCC, 0xE3])
    assert not chip.command_mode
    chip.feed(bytes([MODE_COMMAND]))
    assert chip.feed(bytes([0xC1])) == bytes([0xCD])  # back in command mode


def test_search_accelerator_finds_every_rom():
    chip, _, roms = chip_with(5)
    found, last, previous = [], -1, None
    for _ in range(10):
        assert chip.feed(bytes([0xC1])) == bytes([0xCD])
        directions = (
            [previous.bit(i) if i < last else int(i == last) for i in range(64)]
            if previous
            else [0] * 64
        )
        packed = bytearray(16)
        for i, d in enumerate(directions):
            packed[i // 4] |= d << (2 * (i % 4) + 1)
        chip.feed(bytes([MODE_DATA, SEARCH_ROM, MODE_COMMAND, 0xB1, MODE_DATA]))
        answer = chip.feed(bytes(packed))
        chip.feed(bytes([MODE_COMMAND, 0xA1]))
        pairs = [answer[i // 4] >> (2 * (i % 4)) & 3 for i in range(64)]
        bits = [p >> 1 for p in pairs]
        rom = sum(b << i for i, b in enumerate(bits)).to_bytes(8, "little")
        found.append(rom)
        zeros = [i for i, p in enumerate(pairs) if p == 1]  # discrepancy, 0 taken
        last = zeros[-1] if zeros else -1
        previous = next(r for r in roms if r.data == rom)
        if last < 0:
            break
    assert sorted(found) == sorted(r.data for r in roms)


# -- OWFS -------------------------------------------------------------------------------
def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _ow(tool: str, port: int, *args: str) -> str:
    result = subprocess.run(
        [tool, "-s", f"127.0.0.1:{port}", *args], capture_output=True, text=True, timeout=30
    )
    assert result.returncode == 0, f"{tool} {args}: {result.stderr}"
    return result.stdout.strip()


def _owfs_name(rom_hex: str) -> str:
    """OWFS's directory name of a ROM: family '.' the six serial bytes (wire order)."""
    return f"{rom_hex[:2]}.{rom_hex[2:14]}"


@needs_owfs
def test_owserver_finds_exactly_the_simulated_roms_and_drives_the_latches(tmp_path):
    port = _free_port()
    options = ("--onewire-adapter", "ds2480b", "--particles", "4", "--seed", "11")
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        server = subprocess.Popen(
            ["owserver", "-d", pty, "-p", f"127.0.0.1:{port}", "--foreground"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            listing = ""
            for _ in range(100):
                probe = subprocess.run(
                    ["owdir", "-s", f"127.0.0.1:{port}", "/uncached"],
                    capture_output=True,
                    text=True,
                    timeout=30,
                )
                listing = probe.stdout
                if probe.returncode == 0 and "3A." in listing:
                    break
                time.sleep(0.1)
            truth = read_state(state_file)
            roms = truth["chains"][0]["roms"]
            seen = sorted(line.rsplit("/", 1)[-1] for line in listing.split() if "/3A." in line)
            assert seen == sorted(_owfs_name(r) for r in roms)
            assert all(latch == [1, 1] for latch in truth["chains"][0]["latches"])

            rung = 2
            name = _owfs_name(roms[rung])
            _ow("owwrite", port, f"/{name}/PIO.A", "1")  # transistor A conducts
            assert read_state(state_file)["chains"][0]["latches"][rung] == [0, 1]
            assert _ow("owread", port, f"/uncached/{name}/PIO.A") == "1"
            # the pin reads low while its transistor conducts
            assert _ow("owread", port, f"/uncached/{name}/sensed.A") == "0"
            _ow("owwrite", port, f"/{name}/PIO.B", "1")
            assert read_state(state_file)["chains"][0]["latches"][rung] == [0, 0]
            _ow("owwrite", port, f"/{name}/PIO.A", "0")
            latches = read_state(state_file)["chains"][0]["latches"]
            assert latches[rung] == [1, 0]
            assert _ow("owread", port, f"/uncached/{name}/PIO.B") == "1"
            # every other rung untouched
            assert all(latch == [1, 1] for i, latch in enumerate(latches) if i != rung)
        finally:
            server.terminate()
            server.wait(timeout=10)


def test_a_host_flush_after_a_search_block_leaves_the_chip_in_command_mode():
    chip, _, _ = chip_with(2)
    chip.feed(bytes([0xC1, MODE_DATA, SEARCH_ROM, MODE_COMMAND, 0xB1, MODE_DATA]))
    chip.host_flushed()  # mid-block would be wrong: nothing happens before 16 bytes
    assert chip.accelerator and not chip.command_mode
    chip.feed(bytes(16))
    chip.host_flushed()  # the E3 A1 a pty flush discarded
    assert chip.command_mode and not chip.accelerator
    assert chip.feed(bytes([0xC5])) == bytes([0xCD])
    chip.host_flushed()  # in command mode a flush changes nothing
    assert chip.command_mode
