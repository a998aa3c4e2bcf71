"""The reference firmware in simavr, frame by frame: the link rules and the device's own safety.

Frames are written and read raw on the co-simulation's pty (no host driver), and
every safety verdict comes from the state file (the pins the firmware drives),
never from the firmware's own replies. docs/protocol.md is the specification.
"""

from __future__ import annotations

import time

import pytest
import serial
from support.firmware import firmware_elf
from support.hw_helpers import RawLink, read_state, virtual_chain

from chainfold.hardware.ds2413 import Latch, write_bytes
from chainfold.hardware.framing import (
    KEEPALIVE,
    CommandFrame,
    encode_command,
)

SKIP_ROM = 0xCC


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """One co-simulated controller with 2 chains of 3 particles: (Link, state file)."""
    elf = str(firmware_elf())
    tmp = tmp_path_factory.mktemp("firmware")
    with (
        virtual_chain(
            tmp, "--firmware", elf, "--chains", "2", "--particles", "3", "--speed", "max"
        ) as (pty, state),
        serial.Serial(pty, 115200, timeout=0.02) as port,
    ):
        link = RawLink(port)
        link.wait_ready()
        yield link, state


def test_hello_names_the_firmware_and_its_buses(board):
    link, _ = board
    reply = link.command("HELLO")
    fields = reply.field_map()
    assert "id" in fields, reply
    assert fields["id"] == "chainfold-mega2560"
    assert fields["v"] == "3" and fields["buses"] == "2" and fields["pmax"] == "5000"
    assert fields["quiet"] == "1000"
    assert fields["fw"].count(".") == 2


def test_a_repeated_number_is_answered_from_memory_not_run_again(board):
    link, _ = board
    seq = link.send("STATUS")
    first, _ = link.until(seq)
    time.sleep(0.1)  # the device clock moves on (idle time is real time)
    link.send("STATUS", seq=seq)
    again, _ = link.until(seq)
    assert again == first  # the same t=: the remembered reply
    later = link.command("STATUS").field_map()
    assert float(later["t"]) > float(first.field_map()["t"])


def test_a_bad_checksum_asks_for_a_resend_and_empty_lines_are_ignored(board):
    link, _ = board
    link.raw(b"\n\n")
    link.raw(b"5 STATUS*0000\n")
    assert [r.kind.value for r in link.replies(0.3) if r] == ["RESEND"]


def test_any_error_turns_the_power_off(board):
    link, state = board
    assert link.command("BUS", "POWER", "PP", "3000").kind.value == "OK"
    assert read_state(state)["bus"] == "power"
    reply = link.command("FROBNICATE")
    assert reply.kind.value == "ERR" and reply.fields[0] == "BAD_COMMAND"
    assert read_state(state)["bus"] == "data"


@pytest.mark.parametrize(
    ("args", "code"),
    [
        (("OW_RESET", "2"), "NO_BUS"),
        (("OW_READ", "0", "33"), "BAD_COMMAND"),
        (("BUS", "POWER", "P", "100"), "BAD_COMMAND"),  # one per bus
        (("BUS", "POWER", "LR", "100"), "BAD_COMMAND"),  # protocol 1's sides
        (("BUS", "POWER", "FS", "100"), "BAD_COMMAND"),  # protocol 2's polarities
        (("BUS", "POWER", "PP", "5001"), "POWER_LIMIT"),
        (("MOTOR", "SPIN"), "BAD_COMMAND"),
    ],
)
def test_refusals_carry_the_protocol_codes(board, args, code):
    link, _ = board
    link.command("OW_RESET", "0")  # no stale power phase: each refusal on its own
    reply = link.command(*args)
    assert reply.kind.value == "ERR" and reply.fields[0] == code


def test_one_wire_needs_data_mode_and_a_reset_after_power(board):
    link, _ = board
    assert link.command("OW_RESET", "0").fields == ("1",)
    assert link.command("BUS", "POWER", "P-", "1000").kind.value == "OK"
    assert link.command("OW_READ", "0", "1").fields[0] == "BUS_MODE"  # ...and power off
    assert link.command("OW_READ", "0", "1").fields[0] == "NEED_RESET"
    start = float(link.command("STATUS").field_map()["t"])
    assert link.command("OW_RESET", "0").fields == ("1",)
    took = float(link.command("STATUS").field_map()["t"]) - start
    assert took >= 78  # t_setup: the re-synchronising reset
    assert link.command("OW_RESET", "1").fields == ("1",)  # bus 1 re-synchronised too


def test_the_power_on_limit_is_kept_by_the_device(board):
    link, state = board
    link.safe()
    assert link.command("BUS", "POWER", "PP", "300").kind.value == "OK"
    assert read_state(state)["bus"] == "power"
    time.sleep(0.8)  # idle: the device clock runs at real time
    assert read_state(state)["bus"] == "data"


def test_a_quiet_host_loses_the_power_after_a_second_and_keepalives_hold_it(board):
    link, state = board
    link.safe()
    assert link.command("BUS", "POWER", "PP", "5000").kind.value == "OK"
    for _ in range(4):  # 2 s of keep-alives, one every 0.5 s: no reply, power held
        time.sleep(0.5)
        link.raw(encode_command(KEEPALIVE))
    assert read_state(state)["bus"] == "power"
    assert [r for r in link.replies(0.3) if r is not None and r.kind.value != "BUSY"] == []
    time.sleep(1.5)  # 1.8 s of silence: the 1 s rule struck, not the 5 s limit
    assert read_state(state)["bus"] == "data"  # cut by the device: nothing was sent since
    assert link.command("STATUS").field_map()["bus"] == "data"


def test_a_quiet_host_ends_a_running_powered_command(board):
    link, state = board
    link.safe()
    assert link.command("BUS", "POWER", "PP", "5000").kind.value == "OK"
    seq = link.send("WAIT", "4000")
    reply, _ = link.until(seq, seconds=3.0)
    assert reply.fields == ("STOPPED", "host", "silent")
    assert read_state(state)["bus"] == "data"


def test_a_hello_takes_over_a_running_command(board):
    link, state = board
    link.safe()
    assert link.command("BUS", "POWER", "PP", "3000").kind.value == "OK"
    wait = link.send("WAIT", "2000")
    link.until(wait, kinds=("BUSY",))
    hello = link.send("HELLO")
    reply, seen = link.until(hello)
    assert reply.kind.value == "OK" and reply.field_map()["v"] == "3"
    ended = [r for r in seen if r.seq == wait and r.kind.value == "ERR"]
    assert [r.fields for r in ended] == [("STOPPED", "taken", "over")]
    assert seen.index(ended[0]) < seen.index(reply)  # the old command's reply first
    assert not any(r.seq is None for r in seen)  # no "! OK": it was no emergency stop
    assert read_state(state)["bus"] == "data"
    assert link.command("STATUS").field_map()["bus"] == "data"


def test_an_emergency_stop_ends_a_running_wait_with_keepalives_before(board):
    link, _ = board
    seq = link.send("WAIT", "60000")
    busy = [r for r in link.replies(0.4) if r and r.seq == seq and r.kind.value == "BUSY"]
    assert len(busy) >= 2  # keep-alives every 50 ms
    link.send("WAIT", "1", seq=seq)  # a repeat of the running number: BUSY
    other = link.send("STATUS")  # another number while one runs: ERR BUSY
    link.raw(encode_command(CommandFrame(None, "STOP")))
    reply, seen = link.until(seq)
    assert reply.kind.value == "ERR" and reply.fields[0] == "STOPPED"
    assert any(r.seq is None and r.kind.value == "OK" for r in seen)  # "! OK"
    assert any(r.seq == other and r.fields[:1] == ("BUSY",) for r in seen)


def test_a_stop_mid_fold_leaves_motor_off_and_bus_in_data_mode(board):
    link, state = board
    link.safe()
    assert link.command("BUS", "POWER", "PP", "4000").kind.value == "OK"
    # nothing is unlocked: the motor can only stall, so unlock nothing and stop at once
    seq = link.send("MOTOR", "FOLD", "1000", "3000", "100")
    time.sleep(0.03)
    link.raw(encode_command(CommandFrame(None, "STOP")))
    reply, _ = link.until(seq)
    assert reply.fields[0] in ("STOPPED", "STALL")
    truth = read_state(state)
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_a_locked_chain_stalls_the_motor_within_the_stall_time(board):
    link, state = board
    link.safe()
    start = float(link.command("STATUS").field_map()["t"])
    reply = link.command("MOTOR", "FOLD", "38", "2000", "50")
    assert reply.kind.value == "ERR" and reply.fields[0] == "STALL"
    assert reply.field_map()["enc"] == "0"
    took = float(link.command("STATUS").field_map()["t"]) - start
    assert 100 <= took < 300  # the 100 ms stall rule, not the 2 s timeout
    assert read_state(state)["motor"] == "off"


def test_a_quiet_host_stops_a_running_motor_within_a_second(tmp_path):
    """Every left strap unlocked (a Skip-ROM PIO write, a power phase past t_SMA), then a
    slow fold that would take about 2 s: the host says nothing more, the firmware stops
    the motor about 1 s after the host's last byte and ends the fold "host silent"."""
    options = ("--firmware", str(firmware_elf()), "--particles", "3", "--speed", "max")
    with (
        virtual_chain(tmp_path, *options) as (pty, state),
        serial.Serial(pty, 115200, timeout=0.02) as port,
    ):
        link = RawLink(port)
        link.wait_ready()
        assert link.command("OW_RESET", "0").fields == ("1",)
        every_left = (bytes([SKIP_ROM]) + write_bytes(Latch(lower=True))).hex()
        assert link.command("OW_WRITE", "0", every_left).kind.value == "OK"
        assert link.command("BUS", "POWER", "P", "1000").kind.value == "OK"
        assert link.command("WAIT", "450").kind.value == "OK"  # t_SMA: the straps unlock
        assert link.command("BUS", "DATA").kind.value == "OK"
        seq = link.send("MOTOR", "FOLD", "30", "5000", "2")  # 30 counts at 2 %: about 2 s
        sent = time.monotonic()
        reply, _ = link.until(seq, seconds=5.0)
        took = time.monotonic() - sent
        truth = read_state(state)
    assert reply.fields == ("STOPPED", "host", "silent"), reply
    assert 0.6 < took < 1.3  # the 1 s rule (the simulation may run 0.25 s ahead)
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert 0 < truth["encoder"] < 30
