"""Big and broken plan files: counted before they are checked, checked in linear time, and
never acted on when ``chainfold validate`` would refuse them (docs/limits.md). The times are
this process's CPU time: the suite runs tests side by side on every core."""

from __future__ import annotations

import copy
import json
import time

import jsonschema
import pytest
from support.limits_helpers import one_line_error, run_capped

from chainfold.assets import bundled_path
from chainfold.planner import limits
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh, plan_to_dict, read_plan_schema
from chainfold.planner.files.plumbing import parse_json
from chainfold.planner.plan_checks import (
    InvalidPlan,
    checked_plan,
    count_check,
    plan_problems,
    schema_problems,
    size_problems,
)
from chainfold.planner.plan_model import DisplaySettings


def _building(chains: int, particles: int) -> dict:
    """The JSON of a real display plan: the bundled building."""
    settings = DisplaySettings(chains=chains, particles_per_chain=particles)
    plan = plan_display(load_mesh(bundled_path("examples", "building")), settings)
    return json.loads(json.dumps(plan_to_dict(plan)))


@pytest.fixture(scope="module")
def plan_data() -> dict:
    """8 chains of 60 particles."""
    return _building(8, 60)


def _full_schema(data) -> list[str]:
    """The schema's own verdict on every element: the ground truth of schema_problems."""
    validator = jsonschema.Draft202012Validator(read_plan_schema())
    return sorted(
        ("".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in e.absolute_path), e.message)
        for e in validator.iter_errors(data)
    )


def _ours(data) -> list[str]:
    out = []
    for line in schema_problems(data):
        where, _, message = line.partition(": ")
        where = "" if where == "(top level)" else where
        out.append(("." + where if where and where[0] != "[" else where, message))
    return sorted(out)


MUTATIONS = {
    "a fold that is no side": lambda d: d["chains"][3]["particles"][17].update(fold="X"),
    "a vertex that is text": lambda d: d["chains"][5]["particles"][40]["vertices"][1].__setitem__(
        0, "1.5"
    ),
    "a vertex of three numbers": lambda d: d["chains"][2]["particles"][33]["vertices"][2].append(
        0.0
    ),
    "a true in a curve": lambda d: d["chains"][1]["curve"][-1].__setitem__(1, True),
    "a particle that is a list": lambda d: d["chains"][0]["particles"].__setitem__(9, [1, 2]),
    "a straight particle with 3 vertices": lambda d: d["chains"][4]["particles"][0].update(
        fold="S"
    ),
    "a negative schedule index": lambda d: d.update(
        schedule={"runs": [{"particles": [[0, 0]]}] * 5 + [{"particles": [[0, -1]]}]}
    ),
    "a role that is a number": lambda d: d["chains"][7]["particles"][2].update(role=3),
}


@pytest.mark.parametrize("name", list(MUTATIONS))
def test_the_quick_schema_check_finds_what_the_whole_schema_finds(plan_data, name):
    data = copy.deepcopy(plan_data)
    MUTATIONS[name](data)
    truth = _full_schema(data)
    assert truth, "the mutation breaks the schema"
    assert _ours(data) == truth


def test_a_valid_plan_has_no_schema_problem(plan_data):
    assert _full_schema(plan_data) == [] and schema_problems(plan_data) == []


def test_a_plan_of_200k_chains_is_refused_by_counting(plan_data):
    chain = {k: v for k, v in plan_data["chains"][0].items() if k != "particles"}
    data = dict(plan_data, chains=[dict(chain, particles=[])] * 200_000)
    start = time.process_time()
    with pytest.raises(limits.LimitError, match="lists 200,000 chains.*chains per display"):
        plan_problems(data)
    assert time.process_time() - start < 0.1


@pytest.mark.parametrize(
    ("where", "build", "limit"),
    [
        ("particles", lambda c: dict(c, particles=c["particles"] * 20_000), "particles per chain"),
        (
            "curve",
            lambda c: dict(c, curve=c["curve"] * (2_000_000 // len(c["curve"]) + 1)),
            "curve",
        ),
    ],
)
def test_huge_arrays_are_refused_before_the_schema_sees_them(plan_data, where, build, limit):
    data = dict(plan_data, chains=[build(plan_data["chains"][0]), *plan_data["chains"][1:]])
    start = time.process_time()
    with pytest.raises(limits.LimitError, match=limit):
        size_problems(data)
    assert time.process_time() - start < 0.5


def test_a_million_schedule_runs_are_refused(plan_data):
    runs = [{"particles": [[0, 0]]}] * 1_000_000
    with pytest.raises(limits.LimitError, match="schedule names 1,000,000"):
        size_problems(dict(plan_data, schedule={"runs": runs}))


def test_checking_a_64_x_160_plan_takes_well_under_half_a_second():
    settings = DisplaySettings(chains=64, particles_per_chain=160)
    data = json.loads(
        json.dumps(
            plan_to_dict(plan_display(load_mesh(bundled_path("examples", "building")), settings))
        )
    )
    schema_problems(data)  # the schema compiled once, as in any run
    start = time.process_time()
    assert plan_problems(data) == []
    assert time.process_time() - start < 0.4


@pytest.mark.parametrize(
    "breakage",
    ["a particle missing", "vertices that do not follow", "a key twice"],
)
def test_analyze_refuses_a_plan_that_validate_refuses(plan_data, tmp_path, breakage):
    data = copy.deepcopy(plan_data)
    if breakage == "a particle missing":
        data["chains"][2]["particles"].pop()
    elif breakage == "vertices that do not follow":
        data["chains"][1]["particles"][5]["vertices"][0][0] += 3.0
    text = json.dumps(data)
    if breakage == "a key twice":
        text = text.replace('"units": "mm"', '"units": "mm", "units": "mm"', 1)
    path = tmp_path / "plan.json"
    path.write_text(text)
    out = tmp_path / "scheduled.json"
    validate = run_capped(["validate", path], seconds=60)
    assert validate.returncode in (1, 2)
    result = run_capped(["analyze", path, "--write-schedule", out], seconds=60)
    one_line_error(result, str(path))
    assert not out.exists()


def test_checked_plan_names_the_first_problem_and_the_count(plan_data):
    data = copy.deepcopy(plan_data)
    data["chains"][0]["particles"][0]["fold"] = "X"
    data["chains"][1]["particles"][0]["fold"] = "Y"
    with pytest.raises(InvalidPlan, match=r"upload: invalid plan: chains\[0\].*and 1 more"):
        checked_plan(data, "upload")


def test_a_duplicate_key_is_not_valid_json():
    with pytest.raises(Exception, match="appears twice"):
        parse_json('{"format": "chainfold-plan", "format": "x"}', "plan.json")


def test_too_many_chains_are_refused_before_the_text_is_parsed(plan_data, monkeypatch):
    chain = {k: v for k, v in plan_data["chains"][0].items() if k != "particles"}
    text = json.dumps(dict(plan_data, chains=[dict(chain, particles=[])] * 5000))

    def no_parsing(*args, **kwargs):
        raise AssertionError("the text was parsed")

    monkeypatch.setattr(json, "loads", no_parsing)
    with pytest.raises(limits.LimitError, match="upload: the plan lists 5,000 chains"):
        parse_json(text, "upload", count_check)
    particles = [{"fold": "S", "role": "spare", "vertices": []}] * 100_001
    text = json.dumps(dict(plan_data, chains=[dict(chain, particles=particles)]))
    with pytest.raises(limits.LimitError, match="chains list 100,001 particles"):
        parse_json(text, "upload", count_check)


def test_only_the_chains_count_as_chains_before_parsing(plan_data):
    """A plan's other objects at depth 3 (relief.model_mm, source.ifc) are no chains: a
    plan at exactly the chain limit is not refused by its count before parsing."""
    from chainfold.planner.files.plumbing import json_objects

    data = dict(plan_data, source={"ifc": {"choice": {}}})
    assert "relief" in data
    counts = json_objects(json.dumps(data))
    assert counts[3] == len(data["chains"]) == 8
    assert counts[5] == sum(len(c["particles"]) for c in data["chains"])
