"""planner.files: curve CSV, plan JSON round trip and clear errors for bad files."""

import json

import numpy as np
import pytest

from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.errors import InputError
from chainfold.planner.files import (
    plan_from_dict,
    plan_to_dict,
    read_curve_csv,
    read_plan,
    read_profile,
    write_plan,
    write_profile,
)
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings, MotorRun

H = 10 * np.sqrt(3) / 2


def test_curve_csv_with_header_and_blank_lines(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("u,v\n10,0\n\n10,-20\n")
    np.testing.assert_allclose(read_curve_csv(path), [[10, 0], [10, -20]])


@pytest.mark.parametrize(
    "text, match",
    [
        ("10,0\n", "at least 2 points"),
        ("10,0\n10,abc\n", "line 2: not a number"),
        ("10,0\n10,nan\n", "line 2: value is not finite"),
        ("10,0\n10,inf\n", "line 2: value is not finite"),
        ("10,0,3\n10,-1\n", "line 1: expected 2 values"),
    ],
)
def test_bad_curve_csv(tmp_path, text, match):
    path = tmp_path / "c.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match):
        read_curve_csv(path)


def test_missing_curve_file_names_it(tmp_path):
    with pytest.raises(InputError, match="no such curve file"):
        read_curve_csv(tmp_path / "missing.csv")


def test_single_curve_plan_file_matches_the_contract(tmp_path):
    plan, curve = single_chain_plan([[10, 0], [10, -2.5 * H]], 10)
    path = tmp_path / "p.json"
    write_plan(plan, path)
    data = json.loads(path.read_text())
    assert data["format"] == "chainfold-plan" and data["version"] == 1 and data["units"] == "mm"
    assert "display" not in data
    (chain,) = data["chains"]
    assert chain["index"] == 0 and chain["x"] == 0 and chain["status"] == "ok"
    assert [p["fold"] for p in chain["particles"]] == ["R", "L", "L", "R"]
    assert {p["role"] for p in chain["particles"]} == {"curve"}
    np.testing.assert_allclose(
        [p["vertices"] for p in chain["particles"]], curve.triangles, atol=1e-6
    )
    again = read_plan(path)
    assert again.chains[0].folds == ("R", "L", "L", "R")


def test_display_plan_round_trip_keeps_schedule_and_extra_keys():
    plan, _ = single_chain_plan([[10, 0], [10, -5 * H]], 10)
    display = DisplaySettings(chains=1, pitch=20, edge_length=10, particles_per_chain=12)
    plan = DisplayPlan(
        edge_length=10,
        chains=plan.chains,
        display=display,
        schedule=(MotorRun(((0, 1),)), MotorRun(((0, 0),))),
        extra={"note": "kept"},
    )
    data = plan_to_dict(plan)
    assert data["display"]["standoff"] == 5.0  # default l/2 written explicitly
    back = plan_from_dict(json.loads(json.dumps(data)))
    assert back.schedule == plan.schedule
    assert back.extra == {"note": "kept"}
    assert back.display == display.with_(standoff=5.0)


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(edge_length=-1), "edge_length must be positive"),
        (lambda d: d["chains"][0].update(status="broken"), r"chains\[0\].status"),
        (lambda d: d["chains"][0]["particles"][1].update(fold="X"), r"particles\[1\].fold"),
        (lambda d: d["chains"][0]["particles"][0].update(vertices=[[0, 0]]), "must hold 3 points"),
        (lambda d: d.update(schedule={"runs": [{"particles": [[0]]}]}), "schedule"),
    ],
)
def test_bad_plan_objects_name_the_key(change, match):
    plan, _ = single_chain_plan([[10, 0], [10, -2.5 * H]], 10)
    data = plan_to_dict(plan)
    change(data)
    with pytest.raises(InputError, match=match):
        plan_from_dict(data)


def test_plan_file_that_is_not_json(tmp_path):
    path = tmp_path / "p.json"
    path.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        read_plan(path)


def test_profile_round_trip_and_unknown_field(tmp_path):
    path = tmp_path / "profile.json"
    write_profile(HardwareProfile(), path)
    assert read_profile(path) == HardwareProfile()
    path.write_text(json.dumps({"t_sma_ms": 450, "nonsense": 1}))
    with pytest.raises(InputError, match="unknown hardware profile field"):
        read_profile(path)
