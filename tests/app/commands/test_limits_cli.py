"""Every unbounded case of docs/limits.md through the real command line, memory- and time-capped.

Each ran out of memory, crashed with a traceback or ran for minutes before; each now ends
in exit status 2 and one line naming the limit, well inside the cap.
"""

from __future__ import annotations

import json
import time
import zipfile

import pytest
from support.limits_helpers import one_line_error, run_capped

from chainfold.planner import limits
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.files.project import project_from_bytes, project_to_bytes


@pytest.mark.parametrize(
    ("args", "limit"),
    [
        # reached 22.9 GB and was killed at 55 s
        (
            ["plan", "building", "--chains", "2", "--edge", "1e-6"],
            "edge length 1e-06 mm is outside",
        ),
        # tried to allocate 1.7 TiB / 7.9 TiB and crashed
        (["plan", "building", "--height", "1e12"], "height 1000000000000.0 mm is outside"),
        (["plan", "building", "--height", "1e8"], "height 100000000.0 mm is outside"),
        (["plan", "building", "--pitch", "1e-7", "--chains", "4096"], "pitch 1e-07 mm is outside"),
        (["plan", "building", "--mass", "1e30"], "particle mass 1e+30 g is outside"),
        (["plan-curve", "--edge", "1e-9", "head"], "lattice cells per curve"),
    ],
)
def test_options_that_allocated_terabytes_end_in_one_line(tmp_path, args, limit):
    result = run_capped([*args, "-o", tmp_path / "out.json"], memory_gb=1.5, seconds=30)
    one_line_error(result, limit)
    assert not (tmp_path / "out.json").exists()


@pytest.mark.parametrize(
    ("args", "limit"),
    [
        (["plan", "building", "--chains", "100000"], "chains per display"),
        (["plan", "building", "--particles", "10000000"], "particles per chain"),
    ],
)
def test_options_that_ran_for_minutes_end_at_once(tmp_path, args, limit):
    start = time.monotonic()
    result = run_capped([*args, "-o", tmp_path / "out.json"], seconds=20)
    one_line_error(result, limit)
    assert time.monotonic() - start < 10


@pytest.mark.parametrize(
    ("row", "limit"),
    [("5,-1e7", "lattice cells per curve"), ("5,-1e308", "largest coordinate or length")],
)
def test_a_two_point_curve_far_down_ends_at_once(tmp_path, row, limit):
    curve = tmp_path / "far.csv"
    curve.write_text(f"5,0\n{row}\n")
    start = time.monotonic()
    result = run_capped(["plan-curve", "--edge", "10", curve], memory_gb=1.5, seconds=20)
    line = one_line_error(result, limit)
    assert "repeats" not in line and time.monotonic() - start < 10


def test_an_override_raises_a_limit_for_one_run(tmp_path):
    args = ["plan", "pyramid", "--chains", "4", "--particles", "30", "-o", tmp_path / "p.json"]
    refused = run_capped(args, env={"CHAINFOLD_MAX_PARTICLES": "20"}, seconds=60)
    one_line_error(refused, "CHAINFOLD_MAX_PARTICLES")
    allowed = run_capped(args, env={"CHAINFOLD_MAX_PARTICLES": "40"}, seconds=60)
    assert allowed.returncode == 0, allowed.stderr
    assert len(json.loads((tmp_path / "p.json").read_text())["chains"]) == 4


def _zip_bomb(path, unpacked: int) -> None:
    """A 3MF-named zip whose one member is ``unpacked`` zero bytes (about 1000:1 deflated)."""
    chunk = bytes(2**24)
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
        z.writestr("[Content_Types].xml", "<Types/>")
        with z.open("3D/3dmodel.model", "w", force_zip64=True) as member:
            for _ in range(unpacked // len(chunk)):
                member.write(chunk)


def test_a_3mf_zip_bomb_is_refused_before_unpacking(tmp_path):
    bomb = tmp_path / "bomb.3mf"
    _zip_bomb(bomb, 1 << 30)  # 1 GiB unpacked
    assert bomb.stat().st_size < 2e6
    start = time.monotonic()
    result = run_capped(["plan", bomb], memory_gb=1.5, seconds=30)
    one_line_error(result, "bomb.3mf unpacks to", "decompressed bytes per model")
    assert time.monotonic() - start < 15


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_max_mb_nan_or_inf_does_not_switch_the_size_limit_off(tmp_path, value):
    result = run_capped(["plan", "pyramid", "--max-mb", value], seconds=30)
    one_line_error(result, "--max-mb must be a positive, finite number")


def test_a_model_past_the_triangle_limit_is_refused(tmp_path):
    result = run_capped(
        ["plan", "building", "-o", tmp_path / "p.json"],
        env={"CHAINFOLD_MAX_TRIANGLES": "10"},
        seconds=30,
    )
    one_line_error(result, "building.stl holds", "triangles per model")


def test_a_plan_file_past_the_particle_limit_is_refused(tmp_path):
    plan = {
        "format": "chainfold-plan",
        "version": 1,
        "units": "mm",
        "edge_length": 10,
        "chains": [
            {"particles": [{"fold": "S", "role": "spare", "vertices": []}] * 60_000}
            for _ in range(2)
        ],
    }
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(plan))
    result = run_capped(["analyze", path], seconds=30)
    one_line_error(result, "chains x particles per display")


def test_a_project_with_100000_chains_is_refused_at_once():
    data = json.loads(project_to_bytes(Design(model=None, placement=Placement())))
    data["display"]["chains"] = 100_000
    start = time.monotonic()
    with pytest.raises(limits.LimitError, match="chains per display"):
        project_from_bytes(json.dumps(data).encode())
    assert time.monotonic() - start < 1


def test_an_upload_past_the_model_limit_is_refused(monkeypatch):
    from chainfold.planner.errors import InputError
    from chainfold.planner.files.models import read_model

    monkeypatch.setenv("CHAINFOLD_MAX_MODEL_BYTES", "1000")
    with pytest.raises(InputError, match="over the 0.001 MB limit"):
        read_model(b"solid x\n" + b" " * 2000, "big.stl")


def test_the_environment_s_model_size_limit_holds_for_chainfold_plan(tmp_path):
    """--max-mb used to default to 200 MB itself, so the environment's limit was ignored."""
    result = run_capped(
        ["plan", "pyramid", "-o", tmp_path / "p.json"],
        env={"CHAINFOLD_MAX_MODEL_BYTES": "1000"},
        seconds=30,
    )
    one_line_error(result, "over the 0.001 MB limit")
    assert not (tmp_path / "p.json").exists()
