"""run_forces in blocks of runs gives the very forces of all runs at once."""

from __future__ import annotations

import numpy as np
import pytest

from chainfold.assets import bundled_path
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.mechanics import statics
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplaySettings


@pytest.mark.parametrize("block", [1, 7, 1 << 40])
def test_forces_in_blocks_of_runs_are_the_forces_of_all_runs(monkeypatch, block):
    plan = plan_display(
        load_mesh(bundled_path("examples", "building")),
        DisplaySettings(chains=6, pitch=40.0, particles_per_chain=90, height=200.0),
    )
    mech = statics.display_mechanics(plan, HardwareProfile())
    count = mech.sign.shape[1]
    # top-down: particle k of every chain folds in run k (never when straight)
    fold_run = np.where(mech.sign != 0, np.arange(count)[None, :], -1)
    runs = count
    whole_force, whole_folders = statics.run_forces(mech, fold_run, runs)
    monkeypatch.setattr(statics, "_BLOCK_STATES", block * fold_run.size)
    force, folders = statics.run_forces(mech, fold_run, runs)
    assert np.array_equal(folders, whole_folders)
    assert np.array_equal(force, whole_force)
    assert force.shape[0] == runs and np.any(force > 0)
