"""Spare particles hang plumb (docs/planning.md "Forward kinematics"); plan files written
with the older rigid spares are read with a warning and their spares re-derived."""

import json

import numpy as np

from chainfold.app.cli import main
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.files import plan_from_dict, plan_to_dict, write_plan
from chainfold.planner.plan_checks import geometry_problems
from chainfold.planner.plan_model import DisplaySettings

L = 10.0
SETTINGS = DisplaySettings(chains=2, pitch=20.0, particles_per_chain=40, height=55.0)


def _plan():
    """Two chains; chain 1 steps out, so the last folded rung is tilted."""
    s0 = SETTINGS.start_point
    wall = np.array([s0, [s0[0], -55.0]])
    step = np.array([s0, [s0[0], -20], [s0[0] + 23, -20], [s0[0] + 23, -55]])
    return plan_chains([wall, step], SETTINGS)


def _rigid(data):
    """The plan's spares re-written by the old rule: each square continues its entry rung."""
    for chain in data["chains"]:
        rung = None
        for particle in chain["particles"]:
            if particle["fold"] != "S":
                continue
            a, b = (np.array(p) for p in particle["vertices"][:2]) if rung is None else rung
            down = np.array([(a - b)[1], -(a - b)[0]])
            quad = [a, b, b + down, a + down]
            particle["vertices"] = [p.tolist() for p in quad]
            rung = (a + down, b + down)
    return data


def test_every_spare_square_hangs_straight_down_from_the_last_rung():
    plan = _plan()
    chain = plan.chains[1]
    spares = [k for k, f in enumerate(chain.folds) if f == "S"]
    assert spares, "the example needs spares"
    first = np.asarray(chain.vertices[spares[0]])
    assert abs(first[0, 1] - first[1, 1]) > 1.0, "the example needs a tilted last rung"
    for k in spares:
        a, b, b2, a2 = np.asarray(chain.vertices[k])
        np.testing.assert_allclose(b2 - b, [0, -L], atol=1e-9)
        np.testing.assert_allclose(a2 - a, [0, -L], atol=1e-9)
    assert geometry_problems(plan) == []


def test_old_rigid_spares_are_read_with_a_warning_and_re_derived():
    data = plan_to_dict(_plan())
    old = _rigid(json.loads(json.dumps(data)))
    assert old["chains"][1]["particles"] != data["chains"][1]["particles"]
    notes: list[str] = []
    plan = plan_from_dict(old, notes)
    assert len(notes) == 1 and "rigid" in notes[0] and "2 chain(s) (0, 1)" in notes[0]
    assert plan_to_dict(plan)["chains"] == data["chains"]
    assert geometry_problems(plan) == []


def test_a_current_plan_reads_without_a_note():
    notes: list[str] = []
    plan_from_dict(plan_to_dict(_plan()), notes)
    assert notes == []


def test_validate_warns_about_an_old_plan_and_accepts_it(tmp_path, capsys):
    path = tmp_path / "old.json"
    write_plan(_plan(), path)
    path.write_text(json.dumps(_rigid(json.loads(path.read_text()))))
    assert main(["validate", str(path)]) == 0
    captured = capsys.readouterr()
    assert "warning" in captured.err and "plumb" in captured.err


def test_validate_refuses_spares_that_follow_neither_rule(tmp_path, capsys):
    data = plan_to_dict(_plan())
    spare = next(p for p in data["chains"][1]["particles"] if p["fold"] == "S")
    spare["vertices"][2][0] += 3.0
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    assert main(["validate", str(path)]) != 0
    assert "forward kinematics" in capsys.readouterr().err
