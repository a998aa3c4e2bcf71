"""What the device panel shows: the known chains' geometry, the comparison, texts and ports."""

import numpy as np
import pytest

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.device.ports import port_choices, url_for
from chainfold.app.web.scene.device_view import (
    DEVICE_COLORS,
    chains_markdown,
    device_chains,
    known_state_markdown,
    plan_differences,
    progress_text,
)
from chainfold.hardware.driver.job import JobProgress, JobState
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import InputError
from chainfold.planner.plan_model import DisplaySettings

SETTINGS = DisplaySettings(chains=2, pitch=20.0, edge_length=10.0, particles_per_chain=8, height=30)


@pytest.fixture(scope="module")
def plan():
    """A wall plan (no model): every chain drops straight from S0 for 30 mm."""
    return MeshPipeline().compute(Design(model=None, placement=Placement(), settings=SETTINGS)).plan


def test_known_chains_hang_beside_the_planned_ones():
    # Two buses: planned chains at x = -10 and +10 (pitch 20); the known copies sit
    # 0.3 pitch = 6 mm further along +X: -4 and 16.
    chains = device_chains([("S", "L"), ("R",)], SETTINGS)
    assert [c.x for c in chains] == pytest.approx([-4.0, 16.0])
    # Standoff l/2 = 5, so S0 = (10, 0) and the bracket rung runs A = (15, 0), B = (5, 0).
    # 'S' drops the rung by l along w = (0, -1): quad [A, B, B', A'].
    first = chains[0].quads
    np.testing.assert_allclose(first[0], [[15, 0], [5, 0], [5, -10], [15, -10]], atol=1e-9)
    # 'L' on the rung (15, -10)-(5, -10): corner A, B' = A + rot(60)(B - A) = (10, -10 - 8.660);
    # the quad repeats the corner: [A, B, B', A].
    h = 10 * np.sqrt(3) / 2
    np.testing.assert_allclose(first[1], [[15, -10], [5, -10], [10, -10 - h], [15, -10]], atol=1e-9)
    assert first.shape == (2, 4, 2) and chains[1].quads.shape == (1, 4, 2)
    assert chains[0].colors.tolist() == [list(DEVICE_COLORS["S"]), list(DEVICE_COLORS["L"])]
    assert chains[1].colors.tolist() == [list(DEVICE_COLORS["R"])]


def test_a_chain_without_particles_draws_nothing():
    (chain,) = device_chains([()], SETTINGS)
    assert chain.quads.shape == (0, 4, 2) and chain.colors.shape == (0, 3)
    assert chain.x == pytest.approx(6.0)  # one chain: x = 0, plus 0.3 pitch


def test_the_known_state_is_compared_with_the_plan(plan):
    folds = [list(c.folds) for c in plan.chains]
    assert plan_differences(folds, plan) == 0
    folds[1][0] = "S"
    assert plan_differences(folds, plan) == 1
    assert plan_differences(folds[:1], plan) is None  # one chain short
    assert plan_differences([f[:-1] for f in folds], plan) is None  # a particle short


def test_the_state_paragraph_names_chains_folds_and_the_comparison(plan):
    folds = [list(c.folds) for c in plan.chains]
    folded = sum(1 for f in folds[0] if f != "S")
    text = known_state_markdown(folds, True, plan)
    assert f"2 chains × 8 particles, {folded} folded per chain" in text
    assert "Matches the plan." in text
    straight = [["S"] * 8, ["S"] * 8]
    text = known_state_markdown(straight, False, plan)
    assert "0 folded per chain (not localized)" in text
    assert f"{2 * folded} particles differ from the plan." in text
    assert known_state_markdown([], False, plan) == "Device state: no chains discovered yet."
    assert "different number" in known_state_markdown([["S"] * 3], True, plan)


def test_discovered_chains_are_listed_with_their_end_roms():
    roms = ["3A5F82C2D9CFEB11", "3A21D7D982F8BD8E", "3A00000000000099"]
    text = chains_markdown([roms, []], localized=True)
    assert text.startswith("2 chains, top to bottom:")
    assert "- chain 0: 3 rungs, 3A5F…11 … 3A00…99" in text
    assert "- chain 1: no switches" in text
    assert "search order" in chains_markdown([roms], localized=False)
    assert chains_markdown([], localized=False) == "No switches found."


def test_progress_shows_the_run_the_device_time_and_the_state():
    progress = JobProgress(JobState.RUNNING, 3, 12, 4200.0, None, "run 3/12 done in 1400 ms")
    percent, text = progress_text(progress)
    assert percent == pytest.approx(25.0)
    assert text == "Run 3 of 12 — 4.2 s device time — running\n\nrun 3/12 done in 1400 ms"
    assert progress_text(JobProgress(JobState.DONE, 0, 0, 0.0))[0] == 100.0


def test_the_virtual_chain_comes_first_sized_like_the_plan():
    choices = port_choices(3, 40, "max")
    first = choices[0]
    assert first.virtual and first.label == "virtual chain (3 x 40 particles)"
    assert first.url == "chainfoldsim://?chains=3&particles=40&seed=0&speed=max"
    assert not any(c.virtual for c in choices[1:])
    assert url_for(choices, first.label) == first.url
    with pytest.raises(InputError, match="port 'COM9' is not available any more"):
        url_for(choices, "COM9")
    with pytest.raises(InputError, match="virtual speed must be one of 1, 10, 100, max"):
        port_choices(3, 40, "fast")
