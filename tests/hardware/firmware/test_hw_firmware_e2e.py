"""End to end through the reference firmware in simavr: ``chainfold device`` on a real pty.

Two chains of five particles (small, so the co-simulation stays quick): discover,
localize, fold a plan that mixes left and right folds, unfold; an emergency stop
mid-fold; the ``reset-rung`` and ``stuck-strap`` faults; 2 % corrupt bytes both
ways. Every verdict comes from the simulator's state file (the pins the firmware
drove, the chains' own latches and heat), never from the driver's report; every
case also checks that the commutator never switched a bus to power while its
1-Wire master was connected (the harness's break-before-make count).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import pytest
from support.hw_helpers import (
    CLI,
    device,
    profile_from_truth,
    read_state,
    virtual_chain,
    write_fold_plan,
)

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")

#: Two chains of five, left and right folds on both, the last particle spare.
FOLDS = ["RLLRS", "LRRLS"]
FAST = ("--chains", "2", "--particles", "5", "--speed", "max")


def particles(truth: dict) -> list[str]:
    return ["".join(c["particles"]) for c in truth["chains"]]


def safe(truth: dict) -> bool:
    """Motor off, bus in data mode, and the commutator never overlapped power and data."""
    return truth["motor"] == "off" and truth["bus"] == "data" and truth["commutator_overlaps"] == 0


def test_discover_localize_fold_a_mixed_plan_and_unfold(tmp_path, elf):
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS)
    profile = tmp_path / "device.json"
    with virtual_chain(tmp_path, "--firmware", elf, *FAST, "--seed", "4") as (pty, state):
        found = device(pty, "discover")
        localized = device(pty, "--device-profile", str(profile), "localize", timeout=120)
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=120)
        after_fold = read_state(state)
        unfolded = device(pty, "--device-profile", str(profile), "unfold")
        after_unfold = read_state(state)
    assert found.returncode == 0, found.stderr
    roms = [c["roms"] for c in after_fold["chains"]]
    assert [sorted(b) for b in json.loads(found.stdout)["buses"]] == [sorted(c) for c in roms]
    assert localized.returncode == 0, localized.stderr
    assert json.loads(localized.stdout)["chains"] == roms
    assert folded.returncode == 0, folded.stderr
    assert particles(after_fold) == FOLDS and safe(after_fold)
    # a particle the plan keeps straight never had its strap unlocked
    for folds, chain in zip(FOLDS, after_fold["chains"], strict=True):
        assert all(h < 1.0 for h, f in zip(chain["heat_peak"], folds, strict=True) if f == "S")
    assert unfolded.returncode == 0, unfolded.stderr
    assert particles(after_unfold) == ["SSSSS"] * 2 and safe(after_unfold)


def test_an_emergency_stop_mid_fold_leaves_motor_and_power_off(tmp_path, elf):
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS)
    # 4x real time: the runs last long enough to be interrupted while the motor winds
    options = ("--chains", "2", "--particles", "5", "--speed", "4")
    with virtual_chain(tmp_path, "--firmware", elf, *options) as (pty, state):
        profile = profile_from_truth(state, tmp_path / "device.json")  # no localization first
        fold = _start_fold(pty, plan, profile)
        try:
            _wait_for(state, lambda t: t["motor"] == "fold", fold)
            fold.send_signal(signal.SIGINT)  # the driver's emergency stop (! STOP)
            _, err = fold.communicate(timeout=30)
        finally:
            fold.kill()
        truth = read_state(state)
        status = device(pty, "status")
    assert fold.returncode == 130, err
    assert "Traceback" not in err
    assert safe(truth)
    assert particles(truth) != FOLDS  # stopped part-way
    assert status.returncode == 0, status.stderr
    said = json.loads(status.stdout)
    assert said["motor"] == "off" and said["bus"] == "data"


def test_a_rung_that_resets_cancels_its_fold_and_stops_the_run_before_the_motor(tmp_path, elf):
    """Rung 1 of chain 0 loses its latches as each power phase starts: particle 0's right
    fold (fed by rung 1's upper node) draws no current, the host's check sees one strap
    less than planned and stops the run with the motor never started (so chain 1's
    fold, on the same spool, does not happen either)."""
    plan = write_fold_plan(tmp_path / "plan.json", ["RSSSS", "LSSSS"])
    fault = ("--fault", "reset-rung:0.1")
    with virtual_chain(tmp_path, "--firmware", elf, *FAST, *fault) as (pty, state):
        result = device(pty, "fold", str(plan), timeout=120)
        truth = read_state(state)
    assert result.returncode == 3, result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()[-1]) < 300  # one line
    assert particles(truth) == ["SSSSS"] * 2 and safe(truth)
    assert truth["encoder"] == 0  # the motor never turned
    assert max(max(c["heat_peak"]) for c in truth["chains"]) < 1.0  # nothing unlocked


def test_a_stuck_strap_ends_the_fold_with_exit_3_and_everything_off(tmp_path, elf):
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS)
    fault = ("--fault", "stuck-strap:1.2")
    with virtual_chain(tmp_path, "--firmware", elf, *FAST, *fault) as (pty, state):
        result = device(pty, "fold", str(plan), timeout=120)
        truth = read_state(state)
    assert result.returncode == 3, result.stderr
    assert "Traceback" not in result.stderr
    assert truth["chains"][1]["particles"][2] == "S" and safe(truth)
    # what did fold is what the plan asked for, nothing else
    for folds, now in zip(FOLDS, particles(truth), strict=True):
        assert all(n in ("S", f) for n, f in zip(now, folds, strict=True))


def test_a_fold_through_two_percent_corrupt_bytes_completes(tmp_path, elf):
    """The fold (discovery, the order check, the runs) through the noise, from the chains'
    true order: a localization first would triple the time (the firmware localizes through
    noise in test_hw_e2e_pty.py's line-noise test)."""
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS)
    fault = ("--fault", "corrupt:0.02")
    with virtual_chain(tmp_path, "--firmware", elf, *FAST, *fault, "--seed", "2") as (
        pty,
        state,
    ):
        profile = profile_from_truth(state, tmp_path / "device.json")
        result = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=180)
        truth = read_state(state)
    assert result.returncode == 0, result.stderr
    assert particles(truth) == FOLDS and safe(truth)


def _start_fold(pty: str, plan, profile=None) -> subprocess.Popen:
    extra = ["--device-profile", str(profile)] if profile else []
    return subprocess.Popen(
        [*CLI, "device", "--port", pty, *extra, "fold", str(plan)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )


def _wait_for(state, condition, host: subprocess.Popen, seconds: float = 90) -> dict:
    """The state file once ``condition(state)`` holds, while ``host`` still runs."""
    deadline = time.monotonic() + seconds
    while True:
        truth = read_state(state)
        if condition(truth):
            return truth
        assert host.poll() is None, f"the host ended first: {host.communicate()}"
        assert time.monotonic() < deadline, "the condition never held"
        time.sleep(0.005)
