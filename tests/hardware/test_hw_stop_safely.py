"""Stopping safely: a fold interrupted by SIGINT or SIGTERM, or a device that dies mid-fold.

Judged by the simulator's state file: wherever the device survives, the motor ends off and
the bus in data mode, and the next ``chainfold device status`` says what state it is in.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

import pytest
from support.hw_helpers import (
    CLI,
    device,
    profile_from_truth,
    read_state,
    start_fold,
    virtual_chain,
    wait_for_run,
    wait_for_state,
    write_fold_plan,
)

FOLDS = "RLLRRLLRS"


def _start_fold(pty: str, plan, profile) -> subprocess.Popen:
    return start_fold(pty, plan, "--device-profile", str(profile))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_mid_fold_leaves_the_motor_off_and_the_bus_in_data_mode(tmp_path, sig):
    plan = write_fold_plan(tmp_path / "plan.json", [FOLDS])
    profile = tmp_path / "device.json"
    # 4x real time: runs take long enough to be interrupted while the motor winds
    with virtual_chain(tmp_path, "--particles", str(len(FOLDS)), "--speed", "4") as (
        pty,
        state_file,
    ):
        profile_from_truth(state_file, profile)  # the true order: no localization first
        fold = _start_fold(pty, plan, profile)
        wait_for_run(fold)
        time.sleep(0.2)
        fold.send_signal(sig)
        _, err = fold.communicate(timeout=30)
        truth = read_state(state_file)
        status = device(pty, "status")
    assert fold.returncode == (130 if sig == signal.SIGINT else 143)
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("chainfold")
    assert truth["motor"] == "off" and truth["bus"] == "data"
    folded = truth["chains"][0]["particles"]
    assert 0 < sum(p != "S" for p in folded) < len(FOLDS) - 1  # stopped part-way
    assert status.returncode == 0, status.stderr
    said = json.loads(status.stdout)
    assert said["motor"] == "off" and said["bus"] == "data"


def test_a_device_that_dies_mid_fold_ends_the_fold_with_one_line(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", [FOLDS])
    profile = tmp_path / "device.json"
    state = tmp_path / "state.json"
    sim = subprocess.Popen(
        [*CLI, "virtual-chain", "--particles", str(len(FOLDS)), "--speed", "4"]
        + ["--state-file", str(state)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        pty = sim.stdout.readline().strip()
        wait_for_state(state, lambda truth: True)  # written as the simulator starts
        profile_from_truth(state, profile)  # the true order: no localization first
        fold = _start_fold(pty, plan, profile)
        wait_for_run(fold)
        sim.kill()
        _, err = fold.communicate(timeout=60)
    finally:
        sim.kill()
        sim.wait()
    assert fold.returncode == 3, err
    lines = err.strip().splitlines()
    assert "Traceback" not in err and lines[-1].startswith("chainfold device: error:")
