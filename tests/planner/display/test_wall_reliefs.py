"""Wall reliefs with a flat back plan with the defaults: hung from their back, at full size,
within a particle of their front (docs/frames.md "Up and front")."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from support.built_models import relief_file

from chainfold.planner.display.placement import transform_vertices
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.plan_model import DisplaySettings


@pytest.mark.parametrize(("suffix", "written_up"), [("stl", "+z"), ("obj", "+y")])
def test_a_relief_plans_with_the_defaults(tmp_path, suffix, written_up):
    loaded = load_mesh(relief_file(tmp_path / f"relief.{suffix}", up=written_up), weld=False)
    settings = DisplaySettings()
    plan = plan_display(loaded, settings)
    l = settings.edge_length
    assert all(c.status == "ok" for c in plan.chains)
    assert plan.fit.scale >= 0.5
    assert max(c.fidelity.front_miss_mm for c in plan.chains) <= 1.0 * l
    assert max(c.fidelity.outside_mm for c in plan.chains) <= 1.5 * l
    # its flat back is on the wall: the placed vertices at y = 0 span the relief's face
    placed = transform_vertices(np.asarray(loaded.mesh.vertices), plan.source.transform)
    back = placed[np.abs(placed[:, 1]) < 1e-6][:, [0, 2]]
    hull = shapely.MultiPoint(back).convex_hull.area
    box = np.prod(np.ptp(placed[:, [0, 2]], axis=0))
    assert hull >= 0.95 * box
    assert placed[:, 1].min() == pytest.approx(0.0, abs=1e-6)


def test_both_conventions_give_the_same_plan(tmp_path):
    z_up = load_mesh(relief_file(tmp_path / "z.stl", up="+z"), weld=False)
    y_up = load_mesh(relief_file(tmp_path / "y.obj", up="+y"), weld=False)
    a, b = (plan_display(m, DisplaySettings()) for m in (z_up, y_up))
    assert [c.folds for c in a.chains] == [c.folds for c in b.chains]
