"""A noisy line degrades the link gracefully: smaller batches and patient resends, no failure.

Judged by the simulator's state file: every particle of the plan folded, the motor off and
the bus in data mode, and the localized order equal to the ground truth.
"""

from __future__ import annotations

import json

import pytest
from support.hw_helpers import device, read_state, virtual_chain, write_fold_plan

FAST = ("--speed", "max")


# 30 particles at 2 %; 5 % on a shorter chain keeps the suite quick (both rates on chains of
# 30 and 84: benchmarks/bench_noisy_link.py).
@pytest.mark.parametrize(("rate", "particles"), [("0.02", 30), ("0.05", 12)])
def test_a_chain_localizes_and_folds_through_corrupt_bytes(tmp_path, rate, particles):
    folds = ("RLLR" * 40)[: particles - 1] + "S"
    plan = write_fold_plan(tmp_path / "plan.json", [folds])
    profile = tmp_path / "device.json"
    options = ("--particles", str(particles), "--seed", "3", "--fault", f"corrupt:{rate}")
    with virtual_chain(tmp_path, *options, *FAST) as (pty, state_file):
        result = device(pty, "--device-profile", str(profile), "fold", str(plan), timeout=600)
        truth = read_state(state_file)
    assert result.returncode == 0, result.stderr
    assert truth["chains"][0]["particles"] == list(folds)
    assert truth["motor"] == "off" and truth["bus"] == "data"
    assert json.loads(profile.read_text())["chains"] == [truth["chains"][0]["roms"]]
