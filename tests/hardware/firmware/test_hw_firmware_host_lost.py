"""The firmware's own safety when its host dies mid-fold (no goodbye), and a new host's takeover.

``chainfold device fold`` is killed with SIGKILL in a run's power phase. Protocol 3:
the firmware in simavr cuts power within its power phase's limit and never later
than about 1 s after the host's last byte (its ``quiet`` rule, tested on its own in
test_hw_firmware_link.py; the driver's keep-alives ``! ALIVE`` every 0.5 s keep a
live host's long commands going), and a new host's HELLO is always answered, also
while a command still runs (it ends that command), so a new host takes over at once
and unfolds. The verdicts come from the state file.
"""

from __future__ import annotations

import json
import signal
import time

import pytest
import serial
from support.hw_helpers import (
    RawLink,
    device,
    profile_from_truth,
    read_state,
    virtual_chain,
    write_fold_plan,
)
from test_hw_firmware_e2e import FOLDS, _start_fold, _wait_for, particles, safe

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")

#: Real time: the keep-alives (every 0.5 s real) must carry every long command.
OPTIONS = ("--chains", "2", "--particles", "5", "--speed", "1")


def _holds_for(state, condition, seconds: float) -> bool:
    """Whether ``condition(state)`` holds in every look at the state file for ``seconds``."""
    end = time.monotonic() + seconds
    while condition(read_state(state)):
        if time.monotonic() >= end:
            return True
        time.sleep(0.005)
    return False


def _kill_mid_fold(pty: str, state, tmp_path, condition, delay: float = 0.0) -> float:
    """Start a fold with the chains' true order (the state file's: no localization, which
    at real speed costs seconds), SIGKILL its host once ``condition(state)`` has held for
    ``delay`` s (in a run's power phase: the order check's short probes do not last); the
    real time of the kill."""
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS)
    profile = profile_from_truth(state, tmp_path / "device.json")
    host = _start_fold(pty, plan, profile)
    try:
        while not _holds_for(state, condition, delay):
            _wait_for(state, condition, host)
        host.send_signal(signal.SIGKILL)
        return time.monotonic()
    finally:
        host.wait(timeout=10)


def test_a_host_killed_mid_fold_leaves_power_and_motor_off_within_a_second(tmp_path, elf):
    """Killed while the motor turns the hinges past dead centre with the bus powered:
    the firmware's own limits (the power phase's limit, the 1 s quiet rule) cut it."""
    with virtual_chain(tmp_path, "--firmware", elf, *OPTIONS) as (pty, state):
        killed = _kill_mid_fold(
            pty, state, tmp_path, lambda t: t["motor"] == "fold" and t["bus"] == "power"
        )
        while not safe(read_state(state)) and time.monotonic() - killed < 5:
            time.sleep(0.005)
        cut_after = time.monotonic() - killed
        truth = read_state(state)
        status = device(pty, "status")
        unfolded = device(pty, "unfold")
        after = read_state(state)
    assert safe(truth), truth
    assert cut_after < 1.3  # within the 1 s rule (with the state file's and the kill's latency)
    assert status.returncode == 0, status.stderr
    said = json.loads(status.stdout)
    assert said["motor"] == "off" and said["bus"] == "data"
    assert unfolded.returncode == 0, unfolded.stderr
    assert particles(after) == ["SSSSS"] * 2 and safe(after)


def test_a_new_host_takes_over_a_running_command_at_once_and_unfolds(tmp_path, elf):
    """Killed in a run's power phase while it waits for the straps to unlock (0.15 s
    into the WAIT of about t_SMA, the bus powered, the motor still off): at once, with
    no wait for the quiet rule, a new host's HELLO ends that WAIT (its reply: ERR
    STOPPED taken over, power off), is answered, and that host unfolds."""
    with virtual_chain(tmp_path, "--firmware", elf, *OPTIONS) as (pty, state):
        powered = lambda t: t["motor"] == "off" and t["bus"] == "power"  # noqa: E731
        _kill_mid_fold(pty, state, tmp_path, powered, delay=0.15)
        with serial.Serial(pty, 115200, timeout=0.02) as port:
            link = RawLink(port)
            seq = link.send("HELLO")
            seen = [r for r in link.replies(0.5) if r is not None]  # a dead host's rest: None
            truth = read_state(state)
        unfolded = device(pty, "unfold")
        after = read_state(state)
    hello = [r for r in seen if r.seq == seq and r.kind.value == "OK"][0]
    assert hello.field_map()["v"] == "3"
    taken = [r for r in seen if r.kind.value == "ERR" and r.fields[1:] == ("taken", "over")]
    assert len(taken) == 1 and seen.index(taken[0]) < seen.index(hello)
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert unfolded.returncode == 0, unfolded.stderr
    assert particles(after) == ["SSSSS"] * 2 and safe(after)
