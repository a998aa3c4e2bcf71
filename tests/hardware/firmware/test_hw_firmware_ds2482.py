"""Many chains through the firmware's DS2482-800 masters (simavr, the I²C model).

The firmware used to drive one DS2480B per chain on UART1..3, three chains at most,
then four (a commutator on PORTA). With the DS2482-800s on the TWI, the 74HC595
commutator and the multiplexed current sense, four chains and nine (crossing from
the first DS2482-800 to the second, and from the first shift register to the
third) are found, ordered and folded; every verdict comes from the state file,
never from the driver.
"""

import json
import subprocess

import serial
from support.hw_helpers import CLI, RawLink, device, read_state, virtual_chain, write_fold_plan

from chainfold.hardware.ds2413 import Latch, write_bytes

SKIP_ROM = 0xCC


def test_four_chains_are_found_localized_and_folded(tmp_path, elf):
    plan = write_fold_plan(tmp_path / "plan.json", ["LS", "RS", "LS", "RS"])
    profile = tmp_path / "display.json"
    options = ("--firmware", elf, "--chains", "4", "--particles", "2", "--seed", "8")
    with virtual_chain(tmp_path, *options, "--speed", "max") as (pty, state_file):
        status = device(pty, "status")
        localized = device(pty, "--device-profile", str(profile), "localize", timeout=120)
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=120)
        truth = read_state(state_file)
    assert status.returncode == 0, status.stderr
    assert json.loads(status.stdout)["buses"] == 4
    assert localized.returncode == 0, localized.stderr
    assert json.loads(localized.stdout)["chains"] == [c["roms"] for c in truth["chains"]]
    assert folded.returncode == 0, folded.stderr
    assert [c["particles"] for c in truth["chains"]] == [["L", "S"], ["R", "S"]] * 2
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_nine_chains_cross_from_the_first_master_to_the_second(tmp_path, elf):
    folds = ["LRS", "RLS", "LLS"] * 3
    plan = write_fold_plan(tmp_path / "plan.json", folds)
    profile = tmp_path / "display.json"
    options = ("--firmware", elf, "--chains", "9", "--particles", "3", "--seed", "5")
    with virtual_chain(tmp_path, *options, "--speed", "max") as (pty, state_file):
        hello = device(pty, "status")
        localized = device(pty, "--device-profile", str(profile), "localize", timeout=240)
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=240)
        truth = read_state(state_file)
    assert hello.returncode == 0, hello.stderr
    assert json.loads(hello.stdout)["buses"] == 9
    assert localized.returncode == 0, localized.stderr
    assert json.loads(localized.stdout)["chains"] == [c["roms"] for c in truth["chains"]]
    assert folded.returncode == 0, folded.stderr
    assert ["".join(c["particles"]) for c in truth["chains"]] == folds
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_all_24_channels_of_the_three_masters_are_buses(tmp_path, elf):
    options = ("--firmware", elf, "--chains", "24", "--particles", "1", "--seed", "2")
    with virtual_chain(tmp_path, *options, "--speed", "max") as (pty, state_file):
        status = device(pty, "status")
        truth = read_state(state_file)
    assert status.returncode == 0, status.stderr
    assert json.loads(status.stdout)["buses"] == 24
    assert len(truth["chains"]) == 24 and truth["bus"] == "data"


def test_current_is_read_through_the_right_mux_channel(tmp_path, elf):
    """One bus powered at a time, on the first mux (2, 8) and the second (17), with every
    rung's lower node of that bus set HIGH (a Skip-ROM PIO write: each particle's left
    strap conducts): CURRENT shows the straps' draw on that bus alone (the others read
    the simulated noise)."""
    chains = 18
    options = ("--firmware", elf, "--chains", str(chains), "--particles", "2", "--seed", "3")
    readings = {}
    with (
        virtual_chain(tmp_path, *options, "--speed", "max") as (pty, state_file),
        serial.Serial(pty, 115200, timeout=0.02) as port,
    ):
        link = RawLink(port)
        link.wait_ready()
        for bus in (2, 8, 17):
            for j in range(chains):
                assert link.command("OW_RESET", str(j)).kind.value == "OK"
            every_left = (bytes([SKIP_ROM]) + write_bytes(Latch(lower=True))).hex()
            assert link.command("OW_WRITE", str(bus), every_left).kind.value == "OK"
            polarity = "".join("P" if j == bus else "-" for j in range(chains))
            assert link.command("BUS", "POWER", polarity, "300").kind.value == "OK"
            readings[bus] = [int(f) for f in link.command("CURRENT").fields]
            assert link.command("BUS", "DATA").kind.value == "OK"
        truth = read_state(state_file)
    for bus, currents in readings.items():
        assert len(currents) == chains
        others = currents[:bus] + currents[bus + 1 :]
        assert currents[bus] > 400 and max(others) < 20, (bus, currents)  # two straps
    assert truth["bus"] == "data"


def test_more_chains_than_the_commutator_serves_are_refused_with_one_line(elf):
    result = subprocess.run(
        [*CLI, "virtual-chain", "--firmware", elf, "--chains", "25"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2
    assert "at most 24 buses" in result.stderr and "Traceback" not in result.stderr
