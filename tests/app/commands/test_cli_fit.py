"""``chainfold plan --fit`` and what the summary says about the placement."""

from __future__ import annotations

import json

from chainfold.app.cli import main
from chainfold.planner.display.summary import placement_lines
from chainfold.planner.files import read_plan

SMALL = ["--chains", "8", "--pitch", "20", "--height", "200", "--particles", "60"]


def test_default_fit_is_the_budget_and_the_summary_says_what_binds(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "head", *SMALL, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "Up +z:" in err and "Front" in err
    assert "Fit budget" in err and "particles bind" in err
    # the lines the app's Summary shows too (one implementation), from the plan file
    lines = err.splitlines()
    for line in placement_lines(read_plan(out)):
        assert f"  {line}" in lines
    data = json.loads(out.read_text())
    assert data["source"]["fit"] == "budget" and data["source"]["fit_binding"] == "particles"
    assert all(c["status"] == "ok" for c in data["chains"])
    assert data["source"]["up"] == "+z" and "flat base" in data["source"]["up_from"]
    assert main(["validate", str(out)]) == 0


def test_fit_size_is_the_fit_to_width_and_height(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "head", *SMALL, "--fit", "size", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "Fit size (100% of the size fit)" in err
    data = json.loads(out.read_text())
    assert data["source"]["fit"] == "size" and data["source"]["fit_scale"] == 1.0
    assert any(c["status"] == "overflow" for c in data["chains"])
    assert data["source"]["fit_binding"] == "particles"


def test_no_fit_still_means_no_scaling_and_contradictions_are_refused(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "pyramid", *SMALL, "--no-fit", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["source"]["fit"] == "none"
    capsys.readouterr()
    assert main(["plan", "pyramid", *SMALL, "--no-fit", "--fit", "budget"]) == 2
    err = capsys.readouterr().err
    assert "contradict" in err and "Traceback" not in err


def test_up_override_is_kept_and_reported(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "head", *SMALL, "--up", "+y", "--front", "+z", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "Up +y: chosen" in err and "Front +z: chosen" in err
