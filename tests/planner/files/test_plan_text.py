"""dumps_plan writes the same text as the straightforward recursive writer it replaced
(old_plan_writer.py: objects indented one space per level, arrays of numbers on one line,
everything else one item a line)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from old_plan_writer import old_dumps

from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.files import dumps_plan, plan_from_dict, plan_to_dict
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings, MotorRun, SourceInfo

H = 10 * np.sqrt(3) / 2


def _display_plan() -> DisplayPlan:
    plan, _ = single_chain_plan([[10, 0], [16, -2 * H], [10, -5 * H]], 10)
    chain = plan.chains[0]
    display = DisplaySettings(chains=2, pitch=20, edge_length=10, particles_per_chain=12)
    chains = (chain, replace(chain, index=1, x=10.0, warnings=("w",)))
    return DisplayPlan(
        edge_length=10,
        chains=chains,
        display=display,
        source=SourceInfo("m.stl", "ab" * 32, np.eye(4), {"fill": "bridge", "unit_scale": 1.0}),
        schedule=(MotorRun(((0, 1), (1, 0))), MotorRun(((0, 0),))),
        extra={"note": "kept", "warnings": ["a", "b"]},
    )


def test_a_display_plan_is_written_as_before():
    data = plan_to_dict(_display_plan())
    text = dumps_plan(data)
    assert text == old_dumps(data) + "\n"
    assert json.loads(text) == json.loads(json.dumps(data))
    assert plan_from_dict(json.loads(text)).chains[1].warnings == ("w",)


@pytest.mark.parametrize(
    "value",
    [
        {"a": [1, 2.5, True]},
        {"x": [[1, 2], [3, "a"]]},
        [{"f": "L", "v": [[1, 2]]}, {"f": "R", "v": [[3, 4], [5, 6]]}],
        [{"f": "L", "v": []}, {"f": "R", "v": [[3]]}],
        [{"f": "é\n", "v": [[1, 2]]}, {"f": "x", "v": [[1]]}],
        [{"v": [[1, [2]], [3]]}, {"v": [[1]]}],
        [{"v": [[[1]], [[2]]]}, {"v": [[3]]}],
        [{"v": [1, [2]]}, {"v": [[3], [4]]}],
        [{"v": [[1], [[2]]]}, {"v": [[[3]], [4]]}],
        [{"a": 1, "b": 2}, {"b": 1, "a": 2}],
        [{"{k}": "x", "v": [[1]]}, {"{k}": "y", "v": [[2]]}],
        {"e": {}, "l": [], "n": None, "s": 'a"b', "f": [float("nan"), float("inf")]},
        [[{"a": 1}]],
    ],
)
def test_awkward_values_are_written_as_before(value):
    assert dumps_plan(value) == old_dumps(value) + "\n"


_scalars = st.one_of(
    st.integers(-5, 5),
    st.floats(allow_nan=False, width=32),
    st.booleans(),
    st.none(),
    st.sampled_from(["L", "curve", 'q"', "é", "]], [["]),
)
_json = st.recursive(
    _scalars,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.sampled_from(["fold", "role", "vertices", "x"]), inner, max_size=3)
    ),
    max_leaves=30,
)


@settings(max_examples=300, deadline=None)
@given(_json)
def test_any_json_value_is_written_as_before(value):
    assert dumps_plan(value) == old_dumps(value) + "\n"


@settings(max_examples=100, deadline=None)
@given(
    st.lists(
        st.lists(st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=2), min_size=1, max_size=4),
        min_size=1,
        max_size=6,
    ),
    st.lists(st.sampled_from(["L", "R", "S"]), min_size=6, max_size=6),
)
def test_particle_lists_are_written_as_before(vertices, folds):
    particles = [
        {"fold": f, "role": "curve", "vertices": v} for f, v in zip(folds, vertices, strict=False)
    ]
    value = {"chains": [{"index": 0, "particles": particles}]}
    text = dumps_plan(value)
    assert text == old_dumps(value) + "\n"
    assert json.loads(text) == value
