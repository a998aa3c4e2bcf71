"""``chainfold plan PROJECT``: the CLI plans a saved project exactly as the app shows it."""

from __future__ import annotations

import json

import numpy as np

from chainfold.app.cli import main
from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import BrushStroke, CurveDrag
from chainfold.planner.display.placement import Placement
from chainfold.planner.files import read_plan
from chainfold.planner.files.models import read_example
from chainfold.planner.files.project import project_to_bytes
from chainfold.planner.plan_model import DisplaySettings


def _design():
    return Design(
        model=read_example("pyramid.stl"),
        placement=Placement(),
        adjust=Adjust(offset=(0, 5, 0), rotation_deg=(0, 0, 10), scale=0.9),
        settings=DisplaySettings(chains=6, pitch=25.0, particles_per_chain=90),
        fill="bridge",
        edits=(BrushStroke(0.0, 40.0, -100.0, 30.0, 8.0), CurveDrag(12.5, 0.4, 6.0, 0.0, 0.2)),
    )


def _same_plan(a, b):
    assert len(a.chains) == len(b.chains)
    for ca, cb in zip(a.chains, b.chains, strict=True):
        assert ca.folds == cb.folds and ca.roles == cb.roles
        np.testing.assert_allclose(ca.curve, cb.curve, atol=1e-5)
        assert abs(ca.error_mm - cb.error_mm) < 1e-5


def test_a_saved_project_plans_as_the_app_shows_it(tmp_path, capsys):
    design = _design()
    project = tmp_path / "pyramid-project.json"
    project.write_bytes(project_to_bytes(design))
    out = tmp_path / "plan.json"
    assert main(["plan", str(project), "-o", str(out)]) == 0
    app_plan = MeshPipeline().compute(design).plan
    cli_plan = read_plan(out)
    _same_plan(cli_plan, app_plan)
    assert cli_plan.source.extra["units_from"] == app_plan.source.extra["units_from"]
    np.testing.assert_allclose(cli_plan.source.transform, app_plan.source.transform, atol=1e-6)
    assert "plan of pyramid.stl" in capsys.readouterr().err


def test_display_options_override_the_projects(tmp_path):
    design = _design()
    project = tmp_path / "p.json"
    project.write_bytes(project_to_bytes(design))
    out = tmp_path / "plan.json"
    assert main(["plan", str(project), "--chains", "4", "-o", str(out)]) == 0
    plan = read_plan(out)
    assert plan.display.chains == 4 and plan.display.particles_per_chain == 90


def test_a_json_file_that_is_no_project_is_refused_in_one_line(tmp_path, capsys):
    bad = tmp_path / "plan.json"
    bad.write_text(json.dumps({"format": "chainfold-plan"}))
    assert main(["plan", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "must be a project saved by the app" in err[0]
