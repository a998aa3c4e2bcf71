"""End to end: ``chainfold device`` trusts nothing it is handed.

A plan ``chainfold validate`` refuses is not folded, and a device profile with values
outside physics or a ROM twice is refused, each with one line and exit status 2, before
anything is powered: the virtual chain's state file shows nothing happened.
"""

from __future__ import annotations

import json
import signal

import pytest
from support.hw_helpers import (
    device,
    profile_from_truth,
    read_state,
    virtual_chain,
    write_fold_plan,
)

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")

FAST = ("--speed", "max")


def _untouched(state: dict) -> bool:
    return (
        state["sim_time_ms"] == 0
        and state["bus"] == "data"
        and state["motor"] == "off"
        and all(p == "S" for c in state["chains"] for p in c["particles"])
    )


def _flip_first_fold(data: dict) -> None:
    particle = data["chains"][0]["particles"][0]
    particle["fold"] = "R" if particle["fold"] == "L" else "L"  # its vertices stay 'L'


def _swap_two_particles(data: dict) -> None:
    particles = data["chains"][0]["particles"]
    particles[0], particles[1] = particles[1], particles[0]


@pytest.mark.parametrize("spoil", [_flip_first_fold, _swap_two_particles])
def test_a_plan_that_validate_refuses_is_not_folded(tmp_path, spoil):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    data = json.loads(plan.read_text())
    spoil(data)
    plan.write_text(json.dumps(data))
    with virtual_chain(tmp_path, "--particles", "4", *FAST) as (pty, state_file):
        folded = device(pty, "fold", str(plan))
        state = read_state(state_file)
    assert folded.returncode == 2, folded.stderr
    lines = folded.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in folded.stderr
    assert "not folded, the plan is invalid" in lines[0]
    assert _untouched(state)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("counts_per_particle", "38", "must be a number"),
        ("counts_per_particle", 1e300, "within 1..10000"),
        ("counts_per_particle", float("inf"), "within"),
        ("counts_per_particle", True, "must be a number"),
        ("t_sma_ms", -5, "within"),
        ("t_sma_min_ms", 900.0, "exceeds t_sma_ms"),
    ],
)
def test_a_device_profile_out_of_range_is_refused_before_anything_is_powered(
    tmp_path, key, value, message
):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    with virtual_chain(tmp_path, "--particles", "4", *FAST) as (pty, state_file):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        data = json.loads(profile.read_text())
        data[key] = value
        profile.write_text(json.dumps(data))  # inf is written as Infinity, as JSON allows
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        state = read_state(state_file)
    assert folded.returncode == 2, folded.stderr
    lines = folded.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in folded.stderr
    assert _untouched(state)


def test_a_device_profile_naming_a_rom_twice_is_refused(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    with virtual_chain(tmp_path, "--particles", "4", *FAST) as (pty, state_file):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        data = json.loads(profile.read_text())
        data["chains"][0][1] = data["chains"][0][0]
        profile.write_text(json.dumps(data))
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        state = read_state(state_file)
    assert folded.returncode == 2, folded.stderr
    assert "twice" in folded.stderr.strip().splitlines()[-1]
    assert _untouched(state)


def test_a_device_profile_with_a_reordered_chain_is_caught_and_the_plan_still_folds(tmp_path):
    """Its ROMs are the bus's, its order is not: a few probes (drawing nothing for a true
    order) catch it, the chain is localized instead, and the plan folds where it should."""
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS", "RLRS"])
    options = ("--chains", "2", "--particles", "4", "--seed", "3", *FAST)
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        data = json.loads(profile.read_text())
        chain = data["chains"][1]
        chain[1], chain[2] = chain[2], chain[1]  # two rungs of chain 1 swapped
        profile.write_text(json.dumps(data))
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        state = read_state(state_file)
    assert folded.returncode == 0, folded.stderr
    assert "order of chain 1 does not match the display" in folded.stderr
    assert "chain 0" not in folded.stderr  # chain 0's order was true: it was kept
    assert [c["particles"] for c in state["chains"]] == [list("LRLS"), list("RLRS")]
    # the device profile is rewritten with the display's true order
    assert json.loads(profile.read_text())["chains"] == [c["roms"] for c in state["chains"]]


def test_a_true_device_profile_order_is_kept_and_its_check_heats_nothing(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    with virtual_chain(tmp_path, "--particles", "4", *FAST) as (pty, state_file):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        state = read_state(state_file)
    assert folded.returncode == 0, folded.stderr
    assert "warning" not in folded.stderr and "Localizing" not in folded.stderr
    assert state["chains"][0]["particles"] == list("LRLS")
    # no localization ran and the check drew nothing: the straight particle never heated
    assert state["chains"][0]["heat_peak"][3] == 0
