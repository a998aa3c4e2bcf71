"""``chainfold plan-curve CURVE.csv --edge L [-o OUT.json]``: good runs and every bad input."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from support.walk_lattice import EDGE, H, triangles_uv

from chainfold.app.cli import main

# The 2.5 h drop of the hand-worked cases: R, L, L, R (test_planner_hand_worked derives it).
DROP_CSV = f"u,v\n{EDGE},0\n{EDGE},{-2.5 * H!r}\n"
DROP_TRIANGLES = [
    ((1, 0), (0, 0), (0, 1)),
    ((0, 1), (0, 0), (-1, 1)),
    ((0, 1), (-1, 1), (-1, 2)),
    ((0, 1), (-1, 2), (0, 2)),
]


def run_cli(argv) -> int:
    """main(argv)'s exit status, also when argparse exits on its own."""
    try:
        return main(argv)
    except SystemExit as stop:
        return int(stop.code)


def write(tmp_path, text: str, name: str = "curve.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def assert_one_line_error(capsys, status: int, pattern: str) -> str:
    out, err = capsys.readouterr()
    assert status == 2
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert out == ""
    assert re.search(pattern, lines[0], flags=re.IGNORECASE), lines[0]
    return lines[0]


def test_plan_file_of_a_good_curve(tmp_path, capsys):
    path = write(tmp_path, DROP_CSV)
    out = tmp_path / "plan.json"
    assert run_cli(["plan-curve", str(path), "--edge", str(EDGE), "-o", str(out)]) == 0
    capsys.readouterr()
    plan = json.loads(out.read_text())
    assert plan["format"] == "chainfold-plan"
    assert plan["version"] == 1
    assert plan["units"] == "mm"
    assert plan["edge_length"] == pytest.approx(EDGE)
    assert "display" not in plan
    (chain,) = plan["chains"]
    assert chain["index"] == 0
    assert chain["x"] == 0
    assert chain["status"] == "ok"
    np.testing.assert_allclose(chain["curve"], [[EDGE, 0.0], [EDGE, -2.5 * H]], atol=1e-6)
    assert [p["fold"] for p in chain["particles"]] == ["R", "L", "L", "R"]
    assert {p["role"] for p in chain["particles"]} == {"curve"}
    vertices = np.array([p["vertices"] for p in chain["particles"]], dtype=float)
    np.testing.assert_allclose(vertices, triangles_uv(DROP_TRIANGLES), atol=1e-6)
    # The drop's farthest point from the chain is its end, inside the unplanned end triangle
    # (-1,1,2) at 0.5 h below the chain's lowest edge y = 2.
    assert chain["error_mm"] == pytest.approx(0.5 * H, abs=0.01 * EDGE)
    assert isinstance(chain["warnings"], list)


def test_plan_goes_to_stdout_without_output_option(tmp_path, capsys):
    path = write(tmp_path, DROP_CSV.replace("u,v\n", ""))  # the header row is optional
    assert run_cli(["plan-curve", str(path), "--edge", str(EDGE)]) == 0
    out, err = capsys.readouterr()
    plan = json.loads(out)
    assert [p["fold"] for p in plan["chains"][0]["particles"]] == ["R", "L", "L", "R"]
    assert "Traceback" not in err


def test_edge_length_scales_the_plan(tmp_path, capsys):
    # With l twice as long the same drop is only 1.25 rows deep: it passes vertex (0,1) at y = 1
    # (T0, (-1,0,0), (-1,0,1), (-1,1,1)) and ends in (-1,1,1): R, L, L.
    path = write(tmp_path, DROP_CSV)
    out = tmp_path / "plan.json"
    assert run_cli(["plan-curve", str(path), "--edge", str(2 * EDGE), "-o", str(out)]) == 0
    capsys.readouterr()
    folds = [p["fold"] for p in json.loads(out.read_text())["chains"][0]["particles"]]
    assert folds == ["R", "L", "L"]


BAD_CURVES = {
    "fewer than 2 points": ("u,v\n30,0\n", r"2 points|fewer|at least"),
    "header only": ("u,v\n", r"2 points|fewer|at least|empty|no points"),
    "empty file": ("", r"2 points|fewer|at least|empty|no points"),
    "non-numeric row": ("u,v\n30,0\n30,-10\n31,abc\n", r"(line|row) 4\b"),
    "NaN": ("30,0\n30,nan\n", r"nan|finite"),
    "infinity": ("30,0\n30,-inf\n", r"inf|finite"),
    "a point higher than the first": ("30,0\n30,-10\n35,5\n", r"higher|above"),
    "reversal at a lattice vertex": (
        f"30,0\n{30 + 15!r},{-2 * H!r}\n{30 + 7.5!r},{-H!r}\n",
        r"revers",
    ),
}


@pytest.mark.parametrize("name", list(BAD_CURVES))
def test_bad_curve_file(tmp_path, capsys, name):
    text, pattern = BAD_CURVES[name]
    path = write(tmp_path, text)
    status = run_cli(["plan-curve", str(path), "--edge", str(EDGE)])
    assert_one_line_error(capsys, status, pattern)


def test_non_numeric_row_names_its_row_after_blank_and_header_lines(tmp_path, capsys):
    path = write(tmp_path, "u,v\n30,0\n30,-5\n30,-10\n30,x\n")
    status = run_cli(["plan-curve", str(path), "--edge", str(EDGE)])
    line = assert_one_line_error(capsys, status, r"(line|row) 5\b")
    assert "curve.csv" in line


def test_missing_file(tmp_path, capsys):
    status = run_cli(["plan-curve", str(tmp_path / "nowhere.csv"), "--edge", str(EDGE)])
    assert "nowhere.csv" in assert_one_line_error(capsys, status, r"no such|not found|missing")


def test_unreadable_file_a_directory(tmp_path, capsys):
    folder = tmp_path / "folder.csv"
    folder.mkdir()
    status = run_cli(["plan-curve", str(folder), "--edge", str(EDGE)])
    assert_one_line_error(capsys, status, r"director|cannot read|unreadable")


def test_unreadable_file_not_text(tmp_path, capsys):
    path = tmp_path / "binary.csv"
    path.write_bytes(bytes(range(256)) * 4)
    status = run_cli(["plan-curve", str(path), "--edge", str(EDGE)])
    assert_one_line_error(capsys, status, r"text|cannot read|unreadable|decode|not a number")


@pytest.mark.parametrize("edge", ["0", "-5", "abc", "nan", "inf", ""])
def test_edge_length_not_a_positive_number(tmp_path, capsys, edge):
    path = write(tmp_path, DROP_CSV)
    status = run_cli(["plan-curve", str(path), f"--edge={edge}"])
    assert_one_line_error(capsys, status, r"edge")


def test_negative_edge_as_separate_argument(tmp_path, capsys):
    path = write(tmp_path, DROP_CSV)
    status = run_cli(["plan-curve", str(path), "--edge", "-5"])
    assert_one_line_error(capsys, status, r"edge")


def test_missing_edge_option(tmp_path, capsys):
    path = write(tmp_path, DROP_CSV)
    status = run_cli(["plan-curve", str(path)])
    assert_one_line_error(capsys, status, r"edge")


def test_error_leaves_no_output_file(tmp_path, capsys):
    path = write(tmp_path, "30,0\n30,-10\n35,5\n")
    out = tmp_path / "plan.json"
    status = run_cli(["plan-curve", str(path), "--edge", str(EDGE), "-o", str(out)])
    assert_one_line_error(capsys, status, r"higher|above")
    assert not out.exists()
