"""Protocol 3 on the Python virtual controller over a real pty: HELLO takes over a
running command, a silent or gone host loses power and motor, ``! ALIVE`` keeps a long
command alive, and ``BUS POWER`` takes only P or -.

Judged by the virtual chain's state file (the ground truth) and the raw frames.
"""

from __future__ import annotations

import time

import pytest
import serial
from support.hw_helpers import RawLink, read_state, virtual_chain

from chainfold.hardware.driver.onewire import MATCH_ROM
from chainfold.hardware.ds2413 import Latch, write_bytes
from chainfold.hardware.framing import KEEPALIVE, encode_command

# real seconds of host silence over a pty: the slow tier
pytestmark = pytest.mark.slow

#: Duty (%) at which one 10 mm particle's fold takes about 1.7 s of motor time.
SLOW_DUTY = "1"


@pytest.fixture
def link(tmp_path):
    with virtual_chain(tmp_path, "--particles", "3", "--speed", "1") as (pty, state):
        port = serial.Serial(pty, timeout=0.02)
        raw = RawLink(port)
        raw.state = state
        raw.pty = pty
        try:
            yield raw
        finally:
            if port.is_open:
                port.close()


def truth(link) -> dict:
    return read_state(link.state)


def until_state(link, check, seconds: float) -> float:
    """Poll the state file until ``check(state)``; the time it took."""
    start = time.monotonic()
    while not check(truth(link)):
        assert time.monotonic() - start < seconds, f"state never changed: {truth(link)}"
        time.sleep(0.005)
    return time.monotonic() - start


def fold_particle_0_slowly(link) -> tuple[int, float]:
    """Latch particle 0 to fold L (rung 0's PIOB low), power, unlock, then a slow
    MOTOR FOLD; once the motor turns, the MOTOR frame's number and when it was sent (the
    host's last byte)."""
    top = truth(link)["chains"][0]["roms"][0]
    assert link.command("OW_RESET", "0").fields == ("1",)
    frame = bytes([MATCH_ROM]) + bytes.fromhex(top) + write_bytes(Latch(lower=True))
    assert link.command("OW_WRITE", "0", frame.hex().upper()).kind.value == "OK"
    assert link.command("OW_READ", "0", "2").fields[0].startswith("AA")
    assert link.command("BUS", "POWER", "P", "3000").kind.value == "OK"
    assert link.command("WAIT", "430").kind.value == "OK"  # the strap unlocks (421 ms)
    seq = link.send("MOTOR", "FOLD", "11", "20000", SLOW_DUTY)
    sent = time.monotonic()
    until_state(link, lambda s: s["motor"] == "fold", 2.0)
    return seq, sent


def test_hello_reports_protocol_3_and_the_host_silence_limit(link):
    reply = link.command("HELLO")
    assert reply.kind.value == "OK"
    fields = reply.field_map()
    assert fields["v"] == "3" and fields["quiet"] == "1000"


@pytest.mark.parametrize("pols", ["F", "S", "L", "R", "x", "PP"])
def test_bus_power_takes_only_p_or_dash(link, pols):
    reply = link.command("BUS", "POWER", pols, "1000")
    assert reply.kind.value == "ERR" and reply.fields[0] == "BAD_COMMAND"
    assert truth(link)["bus"] == "data"
    assert link.command("BUS", "POWER", "P", "1000").kind.value == "OK"
    assert truth(link)["bus"] == "power"
    assert link.command("BUS", "DATA").kind.value == "OK"


def test_a_keep_alive_is_not_answered(link):
    link.command("HELLO")
    link.raw(encode_command(KEEPALIVE))
    assert link.replies(0.3) == []
    assert link.command("STATUS").kind.value == "OK"


def test_a_hello_takes_over_a_long_wait(link):
    link.command("HELLO")
    wait = link.send("WAIT", "20000")
    link.replies(0.3)
    hello = link.send("HELLO")
    reply, seen = link.until(hello, seconds=2.0)
    assert reply.kind.value == "OK" and reply.field_map()["v"] == "3"
    ended = [r for r in seen if r.seq == wait and r.kind.value == "ERR"]
    assert [r.fields for r in ended] == [("STOPPED", "taken", "over")]
    assert seen.index(ended[0]) < seen.index(reply)  # the old command's end comes first
    assert link.command("STATUS").kind.value == "OK"  # the new host is served


def test_a_hello_takes_over_a_running_motor_and_cuts_power(link):
    link.command("HELLO")
    motor, _ = fold_particle_0_slowly(link)
    assert truth(link)["bus"] == "power"
    hello = link.send("HELLO")
    reply, seen = link.until(hello, seconds=2.0)
    assert reply.kind.value == "OK"
    assert any(r.seq == motor and r.fields == ("STOPPED", "taken", "over") for r in seen)
    state = truth(link)
    assert state["motor"] == "off" and state["bus"] == "data"
    assert state["chains"][0]["particles"] == ["S", "S", "S"]  # stopped part-way
    # the new host unfolds what the old one wound
    assert link.command("MOTOR", "RELEASE", "5000").fields == ("enc=0",)


def test_a_silent_host_loses_power_after_one_second(link):
    link.command("HELLO")
    seq = link.send("BUS", "POWER", "P", "5000")
    last_byte = time.monotonic()
    link.until(seq)
    until_state(link, lambda s: s["bus"] == "data", 3.0)
    cut = time.monotonic() - last_byte
    assert 1.0 <= cut <= 1.5, cut
    assert link.command("STATUS").field_map()["bus"] == "data"


def test_a_silent_host_loses_the_motor_and_its_command_ends(link):
    link.command("HELLO")
    motor, last_byte = fold_particle_0_slowly(link)
    until_state(link, lambda s: s["motor"] == "off", 3.0)
    cut = time.monotonic() - last_byte
    assert 1.0 <= cut <= 1.5, cut
    state = truth(link)
    assert state["bus"] == "data" and state["chains"][0]["particles"] == ["S", "S", "S"]
    reply, _ = link.until(motor, seconds=1.0)
    assert reply.fields == ("STOPPED", "host", "silent")


def test_keep_alives_keep_a_long_powered_wait_going(link):
    link.command("HELLO")
    assert link.command("BUS", "POWER", "P", "3000").kind.value == "OK"
    wait = link.send("WAIT", "2000")
    start = time.monotonic()
    seen = []
    while time.monotonic() - start < 4.0:
        link.raw(encode_command(KEEPALIVE))
        batch = link.replies(0.4)
        seen += batch
        if any(r is not None and r.seq == wait and r.kind.value != "BUSY" for r in batch):
            break
        assert truth(link)["bus"] == "power"
    final = [r for r in seen if r is not None and r.seq == wait and r.kind.value != "BUSY"]
    assert [r.kind.value for r in final] == ["OK"]
    assert time.monotonic() - start >= 1.9  # past the 1 s silence limit, twice
    assert all(r is None or r.seq == wait for r in seen)  # ALIVE itself is not answered
    assert truth(link)["bus"] == "power"  # the WAIT left the power on, as asked
    assert link.command("BUS", "DATA").kind.value == "OK"


def test_closing_the_port_cuts_power_at_once_and_a_new_host_is_served(link):
    link.command("HELLO")
    assert link.command("BUS", "POWER", "P", "5000").kind.value == "OK"
    link.port.close()
    closed = time.monotonic()
    until_state(link, lambda s: s["bus"] == "data", 1.0)
    assert time.monotonic() - closed < 0.5  # at once, not after the silence limit
    again = RawLink(serial.Serial(link.pty, timeout=0.02))
    try:
        assert again.command("HELLO").field_map()["v"] == "3"
        assert again.command("STATUS").field_map()["bus"] == "data"
    finally:
        again.port.close()
