"""The fast virtual chain against the one it replaces, judged by the simulator's state file.

The fast path: transaction-level 1-Wire buses, the ``OW_ACCESS`` extension, the
in-process direct path, the lazy heat model. The old path: bit-level buses, a
controller without the extension (so the driver sends protocol 3's OW_RESET, OW_WRITE
and OW_READ frames), bytes through the in-process serial port. The same random display
(chains, particles, seed, faults) is discovered, localized and folded on both; the
ground truth each simulator writes (its state file: every chain's ROMs top to bottom,
the particles' states, each strap's peak heat, the device clock) and what the driver
found must be the same.
"""

from __future__ import annotations

import json

import pytest
from support.hw_helpers import make_plan

from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.errors import DeviceError

OLD = "&bus=bits&access=0&direct=0"
FAST = ""


def _run(tmp_path, name, chains, particles, seed, faults, extra, plan=None):
    state = tmp_path / f"{name}.json"
    faults_q = "".join(f"&fault={f}" for f in faults)
    url = (
        f"chainfoldsim://?chains={chains}&particles={particles}&seed={seed}&speed=max"
        f"&strap-spread=1&state={state}{faults_q}{extra}"
    )
    found: dict = {}
    with DeviceSession(url) as session:
        direct = session.rig.link._direct is not None
        found["search"] = session.discover()
        try:
            report = session.localize(force=True)
            found["report"] = (report.probes, report.switch_writes, round(report.time_ms, 3))
            found["order"] = session.chains()
            if plan is not None:
                job = session.fold(plan)
                found["runs"] = [(t.switches, round(t.time_ms, 3)) for t in job.timings]
        except DeviceError as error:
            found["error"] = f"{type(error).__name__}: {error}"
    return direct, found, json.loads(state.read_text())


CASES = [
    (2, 8, 1, ()),
    (3, 12, 5, ("dead-node:1.4",)),
    (1, 20, 9, ("reset-rung:7",)),
    (4, 6, 3, ("stuck-strap:2.1", "dead-node:3.0")),
    (9, 5, 11, ()),  # more buses than the supply heats at once: batches
]


@pytest.mark.parametrize(("chains", "particles", "seed", "faults"), CASES)
def test_the_fast_path_finds_and_leaves_what_the_bit_level_one_does(
    tmp_path, chains, particles, seed, faults
):
    old_direct, old, old_state = _run(tmp_path, "old", chains, particles, seed, faults, OLD)
    fast_direct, fast, fast_state = _run(tmp_path, "fast", chains, particles, seed, faults, FAST)
    assert (old_direct, fast_direct) == (False, True)
    assert fast == old  # ROMs found, order, probes, writes, device time, or the same error
    assert fast_state == old_state  # the ground truth: ROMs, particles, heat, device clock
    if "error" not in fast:
        assert fast["order"] == [c["roms"] for c in fast_state["chains"]]


def test_a_fold_on_the_fast_path_ends_in_the_same_state(tmp_path):
    folds = ["LRLSS", "RLRSS"]
    plan = make_plan(folds)
    _, old, old_state = _run(tmp_path, "old", 2, 5, 4, (), OLD, plan)
    _, fast, fast_state = _run(tmp_path, "fast", 2, 5, 4, (), FAST, plan)
    assert fast == old and fast_state == old_state
    assert [c["particles"] for c in fast_state["chains"]] == [list(f) for f in folds]
