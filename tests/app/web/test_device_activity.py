"""The wording of long device steps and of their ends (device.activity, device.messages)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from chainfold.app.web.device.activity import Activity, activity_text, seconds_text
from chainfold.app.web.device.messages import BROKEN_NEXT_STEP, ended
from chainfold.app.web.panels.status import status_line
from chainfold.hardware.driver.localize import (
    ChainBroken,
    LocalizeMethod,
    Thresholds,
    expected_probes,
    group_order,
)
from chainfold.hardware.errors import DeviceTimeout, EmergencyStopped, JobAborted
from chainfold.hardware.rom import random_roms
from chainfold.planner.mechanics.bridges import heated_codes


def test_a_counted_step_gives_share_elapsed_and_eta():
    percent, text = activity_text(Activity("Discovering", 100.0, 6, 24, "buses"), 112.0)
    # 6 of 24 buses took 12 s: 18 more take about 36 s.
    assert percent == 25.0
    assert text == "Discovering: 6 of 24 buses — 12.0 s, about 36.0 s left"


def test_an_uncounted_step_is_indeterminate_with_its_latest_message():
    step = Activity("Calibrating", 0.0).noted("calibrate: heating 400 ms")
    assert activity_text(step, 130.0) == (
        None,
        "Calibrating — 2 min 10 s\n\ncalibrate: heating 400 ms",
    )


@given(st.integers(0, 500), st.integers(1, 500), st.floats(0.0, 1e4))
def test_the_share_never_leaves_0_to_100(done, total, elapsed):
    percent, text = activity_text(Activity("Localizing", 0.0, done, total, "probes"), elapsed)
    assert 0.0 <= percent <= 100.0
    if done <= total:
        assert text.startswith(f"Localizing: {done} of {total} probes")
    else:  # past the estimate: no share, no time left, the estimate named
        assert text.startswith(f"Localizing: {done} probes (about {total} expected)")
        assert "left" not in text


def test_seconds_text():
    assert seconds_text(4.2) == "4.2 s"
    assert seconds_text(185) == "3 min 05 s"
    assert seconds_text(-1) == "0.0 s"


def _drive(algorithm, order, strap_ma=280.0):
    """Run a localize algorithm against the true ``order``: each probe's bus current is
    one strap per particle whose two nodes differ (the H-bridge's truth table,
    ``bridges.heated_codes``); returns (probes, the order found)."""
    position = {rom: i for i, rom in enumerate(order)}
    probes = 0
    try:
        probe = next(algorithm)
        while True:
            probes += 1
            latches = np.zeros((len(order), 2), dtype=bool)
            latches[[position[r] for r in probe.upper], 0] = True
            latches[[position[r] for r in probe.lower], 1] = True
            probe = algorithm.send(strap_ma * np.count_nonzero(heated_codes(latches)))
    except StopIteration as done:
        return probes, done.value


def test_the_expected_probe_count_of_group_testing_is_about_what_it_uses():
    # the progress bar's total is an estimate (the walk's length depends on the order):
    # within 20 % of the probes measured over five random orders
    for n in (24, 161):
        counts = []
        for seed in range(5):
            order = random_roms(np.random.default_rng(seed), n)
            found_in = list(np.random.default_rng(seed + 100).permutation(order))
            probes, found = _drive(group_order(found_in, Thresholds(140.0), 7), order)
            assert found == order
            counts.append(probes)
        expected = expected_probes(LocalizeMethod.GROUP, [n, n // 2, 1], 7)
        assert abs(expected - np.mean(counts)) <= 0.2 * np.mean(counts)


def test_a_broken_chain_asks_for_the_node_not_for_another_localize():
    message = "chain 0: the order breaks below rung 11 (3A00000000000042)"
    title, body, is_error = ended("localize", ChainBroken(message))
    assert (title, is_error) == ("Localize failed", True)
    assert body == f"{message}. {BROKEN_NEXT_STEP}"


def test_every_stop_names_the_operation_and_the_cause():
    assert ended("fold", EmergencyStopped("WAIT ended by an emergency stop")) == (
        "Fold stopped by the emergency stop",
        "Motor and SMA power are off. Push plan resumes the fold from the next run; "
        "Unfold straightens it.",
        True,
    )
    title, body, is_error = ended("localize", EmergencyStopped("POWER ended"))
    assert title == "Localize stopped by the emergency stop" and is_error
    assert ended("fold", JobAborted("fold aborted after run 3 of 9"))[:2] == (
        "Fold stopped by Abort",
        "fold aborted after run 3 of 9. Push plan resumes the fold from the next run; "
        "Unfold straightens it.",
    )
    assert ended("discover", DeviceTimeout("no reply\n in 2 s"))[:2] == (
        "Discover failed",
        "no reply in 2 s. Discover again when the chains are attached.",
    )


def test_the_status_line():
    assert status_line(True, "sim", None, None) == "**Device:** sim · idle"
    assert status_line(False, None, None, "connecting") == "**Device:** not connected · connecting"
