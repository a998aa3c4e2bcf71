"""Errors that were a traceback, a misleading line or a stray warning now end in one line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from support.limits_helpers import one_line_error, run_capped

from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.files import write_plan
from chainfold.planner.plan_model import DisplaySettings

# A 4x4 matrix, row by row, scaling by 1e300.
HUGE_SCALE = ["1e300", "0", "0", "0", "0", "1e300", "0", "0", "0", "0", "1e300", "0"] + [
    "0",
    "0",
    "0",
    "1",
]


@pytest.fixture(scope="module")
def unfolded_plans(tmp_path_factory):
    """Plans with nothing to fold: every particle spare, every chain overflowing, no chains."""
    folder = tmp_path_factory.mktemp("plans")
    s = DisplaySettings(chains=2, particles_per_chain=10, height=30)
    spare = folder / "spare.json"
    write_plan(plan_chains([np.array([s.start_point])] * 2, s, planner="paper"), spare)
    data = json.loads(spare.read_text())
    overflow = folder / "overflow.json"
    drop = np.array([s.start_point, s.start_point + (0.0, -25 * s.edge_length)])
    overflowing = plan_chains([drop] * 2, s, planner="paper")  # 25 l down, N = 10
    assert all(not chain.fits for chain in overflowing.chains)
    write_plan(overflowing, overflow)
    empty = folder / "empty.json"
    data.pop("display")
    data["chains"] = []
    empty.write_text(json.dumps(data))
    return [spare, overflow, empty]


@pytest.mark.parametrize("which", [0, 1, 2], ids=["all-spare", "all-overflow", "no-chains"])
def test_analyze_compare_on_a_plan_without_folds_reports_zero_runs(unfolded_plans, which):
    result = run_capped(["analyze", unfolded_plans[which], "--compare", "--json"], seconds=60)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert "reshape" not in result.stderr
    text = json.dumps(report)
    assert "optimised" in text and "top-to-bottom" in text


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["plan", "{huge_stl}"], "a coordinate is 1e+300"),
        (["plan-curve", "--edge", "10", "{far_csv}"], "a curve coordinate is 1e+308"),
        (
            [
                "plan",
                "pyramid",
                "--transform",
                *[
                    "1e300",
                    "0",
                    "0",
                    "0",
                    "0",
                    "1e300",
                    "0",
                    "0",
                    "0",
                    "0",
                    "1e300",
                    "0",
                    "0",
                    "0",
                    "0",
                    "1",
                ],
            ],
            "the placed model reaches",
        ),
    ],
    ids=["huge-model", "1e308-curve", "huge-transform"],
)
def test_huge_numbers_give_one_line_and_no_numpy_warning(tmp_path, args, needle):
    huge_stl = tmp_path / "huge.stl"
    huge_stl.write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e300 0 0\n"
        "vertex 0 1e300 1e300\nendloop\nendfacet\nendsolid t\n"
    )
    far_csv = tmp_path / "far.csv"
    far_csv.write_text("5,0\n5,-1e308\n")
    argv = [a.format(huge_stl=huge_stl, far_csv=far_csv) for a in args]
    result = run_capped([*argv, "-o", tmp_path / "out.json"], memory_gb=1.5, seconds=60)
    line = one_line_error(result, needle, "largest coordinate or length")
    assert "Warning" not in result.stderr and "repeats" not in line


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--edge", "1e300", "--height", "1e300"], "edge length 1e+300 mm is outside 2 to 1000 mm"),
        (["--standoff", "1e300"], "standoff 1e+300 mm is outside 0 to 10000 mm"),
        (["--depth-scale", "1e-300"], "depth scale 1e-300 is outside 0.01 to 1"),
        (["--mass", "1e30"], "particle mass 1e+30 g is outside"),
    ],
    ids=["huge-edge", "huge-standoff", "tiny-depth-scale", "huge-mass"],
)
def test_numbers_no_display_can_have_give_one_line(tmp_path, args, needle):
    out = tmp_path / "out.json"
    result = run_capped(["plan", "pyramid", *args, "-o", out], seconds=60)
    one_line_error(result, needle)
    assert "Warning" not in result.stderr and not out.exists()


def test_a_projective_transform_is_refused(tmp_path):
    values = ["1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1", "0", "0", "0", "0.5", "1"]
    result = run_capped(["plan", "pyramid", "--transform", *values], seconds=60)
    one_line_error(result, "projective")


def test_plan_curve_writes_nothing_when_the_svg_cannot_be_written(tmp_path):
    out = tmp_path / "plan.json"
    result = run_capped(
        ["plan-curve", "--edge", "10", "head", "-o", out, "--svg", tmp_path / "no" / "x.svg"],
        seconds=30,
    )
    one_line_error(result, "x.svg: cannot write")
    assert list(tmp_path.iterdir()) == []


def test_plan_curve_writes_both_outputs_when_it_can(tmp_path):
    out, svg = tmp_path / "plan.json", tmp_path / "chain.svg"
    result = run_capped(["plan-curve", "--edge", "10", "head", "-o", out, "--svg", svg])
    assert result.returncode == 0, result.stderr
    assert json.loads(out.read_text())["chains"] and svg.read_text().startswith("<")


def test_a_curve_of_s0_alone_plans_with_every_planner():
    """A chain whose curve is its start point only (nothing to show) plans, never a GEOS error."""
    s = DisplaySettings(chains=2, particles_per_chain=10, height=30)
    for planner in ("strip", "paper"):
        plan = plan_chains([np.array([s.start_point])] * 2, s, planner=planner)
        assert [c.status for c in plan.chains] == ["ok", "ok"]
        assert all(len(c.folds) == 10 for c in plan.chains)


def test_a_curve_file_with_one_very_long_line_is_one_line(tmp_path):
    """csv's own field limit used to end in a _csv.Error traceback."""
    path = tmp_path / "long.csv"
    path.write_text("1," + "2" * 300_000 + "\n")
    result = run_capped(["plan-curve", "--edge", "10", path], seconds=30)
    one_line_error(result, "long.csv: line 1: not a curve row", "field limit")
