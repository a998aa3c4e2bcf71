"""End to end: ``chainfold device`` against ``chainfold virtual-chain`` on a real pty.

Every verdict comes from the simulator's state file (its ground truth), never
from the driver's own report.
"""

import json
import signal
import threading

import pytest
from support.hw_helpers import (
    device,
    make_plan,
    profile_from_truth,
    read_state,
    virtual_chain,
    write_fold_plan,
)

from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.errors import EmergencyStopped

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")

FAST = ("--speed", "max")


def roms_of(state):
    return [c["roms"] for c in state["chains"]]


@pytest.mark.parametrize(
    ("chains", "particles", "method"),
    [(1, 1, "pairwise"), (1, 5, "group"), (2, 3, "pairwise"), (2, 9, "group")],
)
def test_localize_gives_the_ground_truth_order(tmp_path, chains, particles, method, controller):
    with virtual_chain(
        tmp_path,
        "--chains",
        str(chains),
        "--particles",
        str(particles),
        "--seed",
        "5",
        *FAST,
        *controller,
    ) as (pty, state_file):
        result = device(pty, "--method", method, "localize")
        assert result.returncode == 0, result.stderr
        truth = read_state(state_file)
    out = json.loads(result.stdout)
    assert out["chains"] == roms_of(truth)
    assert len(out["chains"]) == chains and all(len(c) == particles + 1 for c in out["chains"])
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_discover_lists_every_rom_of_the_state_file(tmp_path, controller):
    with virtual_chain(tmp_path, "--chains", "2", "--particles", "4", *FAST, *controller) as (
        pty,
        state_file,
    ):
        result = device(pty, "discover")
        truth = read_state(state_file)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert sorted(out["roms"]) == sorted(r for chain in roms_of(truth) for r in chain)
    assert [sorted(b) for b in out["buses"]] == [sorted(c) for c in roms_of(truth)]


def test_fold_a_plan_then_unfold(tmp_path, controller):
    plan = write_fold_plan(tmp_path / "plan.json", ["RLLRS", "LLRRS"])
    profile = tmp_path / "device.json"
    with virtual_chain(tmp_path, "--chains", "2", "--particles", "5", *FAST, *controller) as (
        pty,
        state_file,
    ):
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        after_fold = read_state(state_file)
        unfolded = device(pty, "unfold")
        after_unfold = read_state(state_file)
    assert folded.returncode == 0, folded.stderr
    assert [c["particles"] for c in after_fold["chains"]] == [list("RLLRS"), list("LLRRS")]
    assert after_fold["motor"] == "off" and after_fold["bus"] == "data"
    assert "[4/4]" in folded.stderr  # progress on stderr, run by run
    out = json.loads(folded.stdout)
    assert out["runs"] == 4
    # the device profile keeps the localized order, equal to the ground truth
    assert json.loads(profile.read_text())["chains"] == roms_of(after_fold)
    assert unfolded.returncode == 0, unfolded.stderr
    assert [c["particles"] for c in after_unfold["chains"]] == [["S"] * 5] * 2
    assert after_unfold["motor"] == "off"


def test_a_plan_that_does_not_fit_is_refused_with_exit_2(tmp_path, controller):
    plan = write_fold_plan(tmp_path / "plan.json", ["RLL"])
    with virtual_chain(tmp_path, "--particles", "5", *FAST, *controller) as (pty, state_file):
        result = device(pty, "fold", str(plan))
        truth = read_state(state_file)
    assert result.returncode == 2
    assert "plan has 3 particles, the chain 5" in result.stderr
    assert "Traceback" not in result.stderr
    assert truth["chains"][0]["particles"] == ["S"] * 5


def test_recoverable_line_noise_still_folds_the_plan(tmp_path, controller):
    plan = write_fold_plan(tmp_path / "plan.json", ["RLRS"])
    with virtual_chain(
        tmp_path,
        "--particles",
        "4",
        "--fault",
        "corrupt:0.01",
        "--fault",
        "drop:0.01",
        *FAST,
        *controller,
    ) as (pty, state_file):
        result = device(pty, "fold", str(plan))
        truth = read_state(state_file)
    assert result.returncode == 0, result.stderr
    assert truth["chains"][0]["particles"] == list("RLRS")
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_small_encoder_slip_is_recovered(tmp_path, controller):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRS"])
    with virtual_chain(
        tmp_path, "--particles", "3", "--fault", "encoder-slip:1", *FAST, *controller
    ) as (
        pty,
        state_file,
    ):
        result = device(pty, "fold", str(plan))
        truth = read_state(state_file)
    assert result.returncode == 0, result.stderr
    assert truth["chains"][0]["particles"] == list("LRS")
    assert "stalled" in result.stdout  # reported as a warning, accepted


@pytest.mark.parametrize(
    ("fault", "action", "message"),
    [
        ("dead-node:2", "localize", "the order breaks below"),
        ("stuck-strap:1", "fold", "motor stopped at"),
        ("encoder-slip:12", "fold", "motor stopped at"),
        ("silent-after:3000", "fold", "no answer"),
    ],
)
def test_unrecoverable_faults_end_in_exit_3_with_motor_and_power_off(
    tmp_path, fault, action, message, controller
):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    args = ("fold", str(plan)) if action == "fold" else (action,)
    with virtual_chain(tmp_path, "--particles", "4", "--fault", fault, *FAST, *controller) as (
        pty,
        state_file,
    ):
        result = device(pty, *args)
        truth = read_state(state_file)
    assert result.returncode == 3, result.stderr
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_missing_port_is_a_usage_error(tmp_path):
    result = device(str(tmp_path / "no-such-tty"), "status")
    assert result.returncode == 2
    assert "cannot open port" in result.stderr


def test_virtual_chain_refuses_a_bad_fault_with_exit_2():
    import subprocess

    from support.hw_helpers import CLI

    result = subprocess.run(
        [*CLI, "virtual-chain", "--fault", "gremlins:3"], capture_output=True, text=True, timeout=30
    )
    assert result.returncode == 2
    assert "unknown fault 'gremlins'" in result.stderr


def test_unfold_in_a_new_process_releases_every_folded_particle(tmp_path, controller):
    """The new process knows nothing of the fold: the device's encoder sizes the release.
    The fold starts from the chains' true order (the state file's): localizing is not
    this test's business (test_localize_gives_the_ground_truth_order's)."""
    folds = "RLLRRLLRRLLRRLLS"
    plan = write_fold_plan(tmp_path / "plan.json", [folds])
    with virtual_chain(tmp_path, "--particles", str(len(folds)), *FAST, *controller) as (
        pty,
        state_file,
    ):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan))
        assert folded.returncode == 0, folded.stderr
        assert read_state(state_file)["chains"][0]["particles"] == list(folds)
        unfolded = device(pty, "--device-profile", str(profile), "unfold")
        truth = read_state(state_file)
    assert unfolded.returncode == 0, unfolded.stderr
    assert truth["chains"][0]["particles"] == ["S"] * len(folds)
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_an_emergency_stop_over_the_pty_ends_the_fold_with_everything_off(tmp_path):
    """``! STOP`` from another thread while a run winds: the fold ends in EmergencyStopped,
    the state file shows motor off and bus in data mode, and a new process unfolds."""
    with virtual_chain(tmp_path, "--particles", "4", "--speed", "4") as (pty, state_file):
        with DeviceSession(pty) as session:
            session.localize()
            timer = threading.Timer(0.4, session.emergency_stop)
            timer.start()
            with pytest.raises(EmergencyStopped):
                session.fold(make_plan(["LRLS"]))
            timer.join()
            stopped = read_state(state_file)
        unfolded = device(pty, "unfold")
        after = read_state(state_file)
    assert stopped["motor"] == "off" and stopped["bus"] == "data"
    assert sum(p != "S" for p in stopped["chains"][0]["particles"]) < 4  # stopped part-way
    assert unfolded.returncode == 0, unfolded.stderr
    assert after["chains"][0]["particles"] == ["S"] * 4
