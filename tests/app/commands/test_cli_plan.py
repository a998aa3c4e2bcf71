"""``chainfold plan`` and ``chainfold validate`` end to end, and the schema file in docs/."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from support.meshes import box

from chainfold.app.cli import main
from chainfold.app.commands.plan import parse_transform
from chainfold.planner.errors import InputError
from chainfold.planner.files import read_plan, read_plan_schema
from chainfold.planner.files.profiles import bundled_profiles_by_name
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.mechanics.paper_model import thread_force_limit_n

ROOT = Path(__file__).resolve().parents[3]


def test_plan_a_bundled_example_by_name_then_validate_it(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "pyramid", "--chains", "8", "--pitch", "25", "-o", str(out)]) == 0
    summary = capsys.readouterr().err
    assert "folded per chain (K*)" in summary and "overflows" in summary
    data = json.loads(out.read_text())
    assert data["display"]["chains"] == 8 and data["source"]["name"] == "pyramid.stl"
    assert main(["validate", str(out)]) == 0
    assert "valid display plan (8 chain(s))" in capsys.readouterr().out


def test_plan_to_stdout_keeps_stdout_pure_json(capsys):
    assert main(["plan", "wave", "--chains", "4", "--particles", "120"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["format"] == "chainfold-plan"
    assert "worst whole-outline miss" in captured.err


def test_identity_transform_keeps_the_file_in_the_display_frame(tmp_path):
    model = tmp_path / "b.stl"
    model.write_bytes(box([-40, 0, -60], [40, 30, -20]).export(file_type="stl"))
    out = tmp_path / "p.json"
    args = ["plan", str(model), "--chains", "3", "--height", "100", "--transform", "identity"]
    assert main([*args, "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["source"]["transform"] == np.eye(4).tolist()
    curve = np.array(data["chains"][1]["curve"])
    np.testing.assert_allclose(curve.max(axis=0), [30, 0], atol=0.1)


def test_transform_forms():
    np.testing.assert_allclose(parse_transform(["identity"]), np.eye(4))
    values = [str(v) for v in np.eye(4).ravel() * 2]
    values[-1] = "1"
    np.testing.assert_allclose(parse_transform(values)[0, 0], 2.0)
    assert parse_transform(None) is None
    with pytest.raises(InputError, match="got 3 values"):
        parse_transform(["1", "2", "3"])
    with pytest.raises(InputError, match="must be numbers"):
        parse_transform(["x"] * 16)


def test_transform_from_a_json_file(tmp_path):
    path = tmp_path / "t.json"
    path.write_text(json.dumps(np.eye(4).tolist()))
    np.testing.assert_allclose(parse_transform([str(path)]), np.eye(4))
    path.write_text("[1, 2")
    with pytest.raises(InputError, match="not valid JSON"):
        parse_transform([str(path)])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["plan", "no_such_model"], "no such file or bundled example"),
        (["plan", "wave", "--depth-scale", "0"], "depth scale 0.0 is outside 0.01 to 1"),
        (["plan", "wave", "--chains", "0"], "chains must be a whole number >= 1"),
        (["plan", "wave", "--transform", "1", "2"], "--transform takes 'identity'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert __import__("re").search(message, err)


def test_bad_model_file_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"\x00" * 10)
    assert main(["plan", str(bad)]) == 2
    assert "bad.stl: not an STL file" in capsys.readouterr().err


def test_help_documents_every_option_with_unit_and_default(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for option in [
        "--chains",
        "--pitch",
        "--edge",
        "--particles",
        "--height",
        "--standoff",
        "--up",
        "--front",
        "--depth-scale",
        "--units",
        "--fill",
        "--transform",
        "--output",
    ]:
        assert option in text
    assert "distance between chains, mm (default: 20.0)" in text
    assert "(default: bridge)" in text


def test_validate_reports_each_problem_and_exits_1(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "wave", "--chains", "3", "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    data["chains"][1]["particles"][0]["vertices"][0][0] += 1.0
    data["chains"][2]["particles"][-1]["fold"] = "L"
    data["chains"][2]["particles"][-1]["vertices"].pop()
    out.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["validate", str(out)]) == 1
    err = capsys.readouterr().err
    assert "chains[1].particles[0].vertices do not follow from the folds" in err
    assert "chains[2].particles[159]: role 'spare' with fold 'L'" in err
    assert "chains[2] folds 70 particles; every ok chain folds K* = 69" in err
    assert "INVALID (4 problem(s))" in err


def test_validate_schema_errors_name_their_place(tmp_path, capsys):
    path = tmp_path / "p.json"
    path.write_text(
        json.dumps(
            {
                "format": "chainfold-plan",
                "version": 1,
                "units": "mm",
                "edge_length": -1,
                "chains": [{}],
            }
        )
    )
    assert main(["validate", str(path)]) == 1
    err = capsys.readouterr().err
    assert "edge_length: -1 is less than or equal to the minimum of 0" in err
    assert "chains[0]: 'index' is a required property" in err


def test_validate_unreadable_file_exit_2(tmp_path, capsys):
    path = tmp_path / "p.json"
    path.write_text("{nope")
    assert main(["validate", str(path)]) == 2
    assert "not valid JSON" in capsys.readouterr().err


def test_docs_schema_is_the_shipped_schema():
    assert json.loads((ROOT / "docs" / "plan.schema.json").read_text()) == read_plan_schema()


class _Terminal:
    def __init__(self, tty: bool) -> None:
        self.tty, self.text = tty, ""

    def isatty(self) -> bool:
        return self.tty

    def write(self, text: str) -> None:
        self.text += text

    def flush(self) -> None:
        pass


def test_progress_bar_draws_only_on_a_terminal_after_a_moment():
    from chainfold.app.progress import ProgressBar

    terminal = _Terminal(tty=True)
    bar = ProgressBar(terminal, show_after_s=0.0)
    bar(0.5, "planning")
    bar.close()
    assert "[###############               ]  50% planning" in terminal.text
    assert terminal.text.endswith("\n")
    pipe = _Terminal(tty=False)
    quiet = ProgressBar(pipe, show_after_s=0.0)
    quiet(0.5, "planning")
    quiet.close()
    assert pipe.text == ""
    slow_start = ProgressBar(_Terminal(tty=True), show_after_s=60.0)
    slow_start(0.5, "planning")
    assert slow_start.stream.text == ""


def test_planner_option_and_the_plan_s_planner_key(tmp_path, capsys):
    # a roof sheet 2 mm thick reaching 40 mm out past a house, placed as it is (mm)
    model = tmp_path / "roof.stl"
    house = box([-40, 0, -260], [40, 80, -119])
    roof = box([-40, 0, -119], [40, 120, -117])
    model.write_bytes(trimesh.util.concatenate([house, roof]).export(file_type="stl"))
    common = ["plan", str(model), "--transform", "identity", "--chains", "3", "--particles", "300"]
    figures = {}
    for planner in ("strip", "paper"):
        out = tmp_path / f"{planner}.json"
        assert main([*common, "--planner", planner, "-o", str(out)]) == 0
        summary = capsys.readouterr().err
        assert any(line.split() == ["planner", planner] for line in summary.splitlines())
        assert "worst front profile miss" in summary
        assert "particle centroid outside the section" in summary
        data = json.loads(out.read_text())
        assert data["planner"] == planner
        assert set(data["chains"][0]["fidelity"]) == {
            "front_miss_mm",
            "curve_miss_mm",
            "thick_miss_mm",
            "outside_mm",
        }
        figures[planner] = max(c["fidelity"]["front_miss_mm"] for c in data["chains"])
        assert main(["validate", str(out)]) == 0
        capsys.readouterr()
    assert figures["strip"] <= 10 < 2 * 10 < figures["paper"]


def test_unknown_planner_is_refused(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["plan", "pyramid", "--planner", "best"])
    assert exit_info.value.code == 2
    assert "--planner" in capsys.readouterr().err


def test_the_summary_gives_the_statics_verdict_of_every_bundled_profile(tmp_path, capsys):
    out = tmp_path / "building.json"
    assert main(["plan", "building", "-o", str(out)]) == 0
    rows = {
        line.split("  ")[1].strip(): line.split("  ")[-1].strip()
        for line in capsys.readouterr().err.splitlines()
        if line.startswith("  statics (")
    }
    # the default profile first, named as the one the plan is checked against
    assert list(rows) == ["statics (rated-wire, the default profile)", "statics (prototype)"]
    rows = {key.replace(", the default profile", ""): value for key, value in rows.items()}
    # The same loads as `chainfold analyze` finds on the written plan, each judged by its
    # limit (docs/mechanics.md "The verdict at unlock").
    plan = read_plan(out)
    profiles = bundled_profiles_by_name()
    for name, profile in profiles.items():
        analysis = analyze_plan(plan, profile, "plan")
        row = rows[f"statics ({name})"]
        assert f"at unlock {analysis.unlock_force_n:.1f} N" in row
        assert f"peak {analysis.peak_force_n:.1f} N" in row
        limit = thread_force_limit_n(profile)
        assert f"limit {limit:.1f} N" in row
        folds = (
            analysis.strap_within_limit
            and analysis.thread_within_limit
            and analysis.motor_within_limit is not False
        )
        assert row.startswith("folds" if folds else "does NOT fold")


def test_the_statics_rows_say_when_nothing_folds(tmp_path, capsys):
    # one particle per chain: every chain overflows, no run lifts anything
    assert main(["plan", "building", "--particles", "1", "-o", str(tmp_path / "p.json")]) == 0
    rows = [line for line in capsys.readouterr().err.splitlines() if "statics (" in line]
    assert len(rows) == 2 and all("nothing to fold" in row for row in rows), rows
