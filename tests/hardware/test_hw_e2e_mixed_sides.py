"""End to end: one motor run folds 'L' and 'R' particles of the same chain.

``chainfold device`` against ``chainfold virtual-chain`` (the Python controller and the
firmware in simavr) on a real pty. The virtual chain decides which strap heats from
its own model of the strap circuit (each DS2413's latches, wire by wire), so a fold that
comes out right in the state file means the host set every latch as docs/hardware.md
"The strap circuit" says: a node HIGH only as the feeding node of a folder.
"""

import json
import signal

import pytest
from support.hw_helpers import (
    device,
    make_plan,
    profile_from_truth,
    read_state,
    session_in_true_order,
    virtual_chain,
    write_fold_plan,
)

from chainfold.hardware.errors import DeviceFault
from chainfold.planner.mechanics.schedule import mixed_side_chains, schedule_problems

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")

FOLDS = ["LRLRS", "RRLLS"]
# every run folds two particles per chain, one 'L' and one 'R' in each chain
SCHEDULE = [
    [(0, 3), (0, 2), (1, 3), (1, 1)],
    [(0, 1), (0, 0), (1, 2), (1, 0)],
]


def test_the_plan_mixes_sides_in_every_run_of_every_chain():
    plan = make_plan(FOLDS, SCHEDULE)
    assert schedule_problems(plan) == []
    assert [mixed_side_chains(plan, run) for run in plan.effective_schedule()] == [[0, 1]] * 2


@pytest.mark.parametrize("method", ["pairwise", "group"])
def test_mixed_side_runs_fold_on_the_virtual_chain(tmp_path, controller, method):
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS, SCHEDULE)
    profile = tmp_path / "device.json"
    options = ("--chains", "2", "--particles", "5", "--seed", "11", "--speed", "max")
    with virtual_chain(tmp_path, *options, *controller) as (pty, state_file):
        located = device(pty, "--device-profile", str(profile), "--method", method, "localize")
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=180)
        after_fold = read_state(state_file)
        unfolded = device(pty, "unfold")
        after_unfold = read_state(state_file)
    assert located.returncode == 0, located.stderr
    assert folded.returncode == 0, folded.stderr
    # localization finds the ground-truth order
    truth = [c["roms"] for c in after_fold["chains"]]
    assert json.loads(located.stdout)["chains"] == truth
    assert json.loads(profile.read_text())["chains"] == truth
    # two runs, each heating an 'L' and an 'R' strap of each chain: the state file's
    # particles are the plan's folds
    assert json.loads(folded.stdout)["runs"] == 2
    assert [c["particles"] for c in after_fold["chains"]] == [list(f) for f in FOLDS]
    assert after_fold["motor"] == "off" and after_fold["bus"] == "data"
    assert unfolded.returncode == 0, unfolded.stderr
    assert [c["particles"] for c in after_unfold["chains"]] == [["S"] * 5] * 2


def test_a_rung_that_loses_its_latches_folds_nothing_and_ends_in_one_line(tmp_path, controller):
    # Rung 2 resets (both latches back to 1, both nodes LOW) at the start of every power
    # phase. Whatever notices first (the check of the device profile's order, the
    # localization, or the fold's current check), nothing folds and the CLI says so in
    # one line, exit 3, power and motor off.
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLS"])
    options = ("--particles", "4", "--seed", "4", "--speed", "max", "--fault", "reset-rung:2")
    with virtual_chain(tmp_path, *options, *controller) as (pty, state_file):
        profile = profile_from_truth(state_file, tmp_path / "device.json")
        folded = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=120)
        truth = read_state(state_file)
    assert folded.returncode == 3, folded.stderr
    errors = [line for line in folded.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "Traceback" not in folded.stderr
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert truth["chains"][0]["particles"] == ["S"] * 4 and truth["encoder"] == 0


def test_the_folds_current_check_stops_a_run_whose_feeding_rung_reset(tmp_path):
    # The first run folds particle 2 'L', fed by rung 2's lower node: the reset cancels
    # it, the bus draws nothing, and the host stops before the motor turns.
    options = ("--particles", "4", "--seed", "4", "--speed", "max", "--fault", "reset-rung:2")
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        session = session_in_true_order(pty, state_file)
        try:
            with pytest.raises(DeviceFault) as caught:
                session.fold(make_plan(["LRLS"]))
        finally:
            session.close()
        truth = read_state(state_file)
    assert "fewer straps heat than planned" in str(caught.value)
    assert "the motor did not run" in str(caught.value)
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert truth["chains"][0]["particles"] == ["S"] * 4 and truth["encoder"] == 0


def test_a_reset_of_a_rung_that_feeds_no_fold_changes_nothing(tmp_path):
    # Rung 3 feeds none of the plan's folders (particle 2 'L' needs its upper node LOW,
    # which a reset keeps LOW): every run draws what it planned and the plan folds.
    options = ("--particles", "4", "--seed", "4", "--speed", "max", "--fault", "reset-rung:3")
    with virtual_chain(tmp_path, *options) as (pty, state_file):
        session = session_in_true_order(pty, state_file)
        try:
            session.fold(make_plan(["LRLS"]))
        finally:
            session.close()
        truth = read_state(state_file)
    assert truth["chains"][0]["particles"] == list("LRLS")
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_a_mixed_plan_folds_through_two_percent_corrupt_bytes(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", FOLDS, SCHEDULE)
    options = ("--chains", "2", "--particles", "5", "--seed", "7", "--speed", "max")
    with virtual_chain(tmp_path, *options, "--fault", "corrupt:0.02") as (pty, state_file):
        folded = device(pty, "fold", str(plan), timeout=300)
        truth = read_state(state_file)
    assert folded.returncode == 0, folded.stderr
    assert [c["particles"] for c in truth["chains"]] == [list(f) for f in FOLDS]
    assert truth["motor"] == "off" and truth["bus"] == "data"
