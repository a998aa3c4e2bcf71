"""End to end: a host lost mid-fold, a new host taking over, a controller stuck in BUSY.

``chainfold device`` against ``chainfold virtual-chain`` (the Python controller) on a
real pty, judged by the simulator's state file. The firmware's side of the same
scenarios lives with the firmware's tests (they reuse the helpers of hw_helpers).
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
    kill_while_powered,
    profile_from_truth,
    read_state,
    safe,
    signal_while_powered,
    stuck_controller,
    virtual_chain,
    wait_for_state,
    write_fold_plan,
)

from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.protocol import HOST_QUIET_MS
from chainfold.hardware.settings import DriverSettings
from chainfold.planner.mechanics.profile import HardwareProfile

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")

FOLDS = "RLLRRLS"


# Each fold gets the device profile of the chain's true order (profile_from_truth, from its
# state file): it needs no localization, which at real speed would take longer than the
# fold up to the loss.


def test_a_killed_host_loses_power_and_motor_at_once_its_port_closes(tmp_path):
    """The kernel closes a killed host's port: the controller sees it hang up and cuts the
    power and stops the motor by itself, well within the quiet limit."""
    plan = write_fold_plan(tmp_path / "plan.json", [FOLDS])
    profile = tmp_path / "device.json"
    with virtual_chain(tmp_path, "--particles", str(len(FOLDS)), "--speed", "1") as (
        pty,
        state_file,
    ):
        profile_from_truth(state_file, profile)
        killed = kill_while_powered(pty, plan, state_file, "--device-profile", str(profile))
        state, _ = wait_for_state(state_file, safe, timeout=5, poll_s=0.002)
        cut_after = time.monotonic() - killed
        unfolded = device(pty, "--device-profile", str(profile), "unfold")
        after = read_state(state_file)
    assert state["bus"] == "data" and state["motor"] == "off"
    assert cut_after <= HOST_QUIET_MS / 1000 + 0.5, cut_after
    assert unfolded.returncode == 0, unfolded.stderr
    assert after["chains"][0]["particles"] == ["S"] * len(FOLDS)
    assert safe(after) and after["encoder"] == 0


def test_a_frozen_host_loses_power_and_motor_after_the_quiet_limit(tmp_path):
    """A host that hangs (SIGSTOP: its port stays open, it sends nothing): after 1 s
    without a host byte the controller cuts power and motor (before protocol 3 it waited
    2 s, and only for the power); once the host is gone a new one unfolds."""
    plan = write_fold_plan(tmp_path / "plan.json", [FOLDS])
    profile = tmp_path / "device.json"
    with virtual_chain(tmp_path, "--particles", str(len(FOLDS)), "--speed", "1") as (
        pty,
        state_file,
    ):
        profile_from_truth(state_file, profile)
        with signal_while_powered(
            pty, plan, state_file, signal.SIGSTOP, "--device-profile", str(profile)
        ) as stopped:
            state, _ = wait_for_state(state_file, safe, timeout=5, poll_s=0.002)
            cut_after = time.monotonic() - stopped
        unfolded = device(pty, "--device-profile", str(profile), "unfold")
        after = read_state(state_file)
    assert HOST_QUIET_MS / 1000 - 0.1 <= cut_after <= HOST_QUIET_MS / 1000 + 0.6, cut_after
    assert unfolded.returncode == 0, unfolded.stderr
    assert after["chains"][0]["particles"] == ["S"] * len(FOLDS) and safe(after)


def test_a_new_host_unfolds_at_once_after_the_old_one_was_killed_mid_fold(tmp_path):
    """The port lock died with the old host; the new host's HELLO ends whatever command
    the dead host left running, and its unfold releases every particle."""
    plan = write_fold_plan(tmp_path / "plan.json", [FOLDS])
    profile = tmp_path / "device.json"
    with virtual_chain(tmp_path, "--particles", str(len(FOLDS)), "--speed", "1") as (
        pty,
        state_file,
    ):
        profile_from_truth(state_file, profile)
        kill_while_powered(pty, plan, state_file, "--device-profile", str(profile))
        partly = read_state(state_file)["chains"][0]["particles"]
        unfolded = device(pty, "--device-profile", str(profile), "unfold")
        after = read_state(state_file)
    assert sum(p != "S" for p in partly) >= 1  # run 1 was folded when the host died
    assert unfolded.returncode == 0, unfolded.stderr
    assert json.loads(unfolded.stdout)["chains"][0]["particles"] == ["S"] * len(FOLDS)
    assert after["chains"][0]["particles"] == ["S"] * len(FOLDS)
    assert safe(after)


def test_hello_from_a_new_host_ends_the_running_command_and_that_host_unfolds(tmp_path):
    """A host that sent a long WAIT on a powered bus and then went quiet (it hangs, its
    port still open): a second host's HELLO ends the WAIT (motor off, bus to data) at once,
    long before the quiet limit, and the session unfolds."""
    with (
        virtual_chain(tmp_path, "--particles", "3", "--speed", "1") as (pty, state_file),
        serial.Serial(pty, timeout=0.05) as port,
    ):
        old = RawLink(port)
        old.wait_ready()
        old.command("BUS", "POWER", "P", "5000")
        waiting = old.send("WAIT", "4000")
        old.until(waiting, kinds=("BUSY",))  # the WAIT runs; this host goes quiet now
        assert read_state(state_file)["bus"] == "power"
        started = time.monotonic()
        with DeviceSession(pty) as session:
            took_over = time.monotonic() - started
            status = session.status()
            session.discover()
            session.unfold()
        after = read_state(state_file)
    assert took_over < HOST_QUIET_MS / 1000  # HELLO did it, not the quiet limit
    assert status["bus"] == "data" and status["motor"] == "off"
    assert safe(after) and after["chains"][0]["particles"] == ["S"] * 3


def test_status_of_a_controller_that_answers_busy_forever_ends_within_the_bound(tmp_path):
    bound = DriverSettings().busy_margin_s
    with stuck_controller() as (pty, seen):
        started = time.monotonic()
        result = device(pty, "status", timeout=bound + 30)
        took = time.monotonic() - started
    assert result.returncode == 3, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert "kept answering BUSY to HELLO" in lines[0] and "stuck" in lines[0]
    assert bound <= took < bound + 10  # the bound, plus the command line's own start
    assert [f.name for f in seen if f.seq is not None] == ["HELLO"]  # status sends no STOP


def test_a_run_longer_than_the_quiet_limit_folds_because_the_host_keeps_alive(tmp_path):
    """In real time, a run folding two 33 mm particles winds about 2 s after the power is
    off: the host's keep-alives every 0.5 s keep the controller from cutting the motor
    (a host that sent none would lose it after 1 s: ERR STOPPED host silent)."""
    edge = HardwareProfile().measured_edge_mm
    plan = write_fold_plan(tmp_path / "plan.json", ["LL"], [[(0, 0), (0, 1)]], edge=edge)
    options = ("--particles", "2", "--speed", "1", "--edge", str(edge))
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        started = time.monotonic()
        folded = device(pty, "fold", str(plan), timeout=120)
        took = time.monotonic() - started
        state = read_state(state_file)
    assert folded.returncode == 0, folded.stderr
    assert state["chains"][0]["particles"] == ["L", "L"] and safe(state)
    assert took > 2 * HOST_QUIET_MS / 1000  # the run really outlasted the quiet limit
