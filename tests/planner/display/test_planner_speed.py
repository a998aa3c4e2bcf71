"""What the planner does not do again (docs/planning.md "Speed and limits"), and the fast
forms of its small steps against their plain definitions."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from chainfold.planner.display import chain_plans
from chainfold.planner.display.chain_memo import MEMO
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.display.fidelity import _CellSet
from chainfold.planner.display.regions import chain_curve
from chainfold.planner.display.stages import wall_curves
from chainfold.planner.lattice.grid import Lattice
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.lattice.metrics import sample_polyline
from chainfold.planner.plan_model import DisplaySettings

SETTINGS = DisplaySettings(chains=8, pitch=20.0, particles_per_chain=60, height=200.0)


@pytest.fixture
def counted(monkeypatch):
    """Counts of the walks and fidelity figures plan_chains makes (memo emptied first)."""
    MEMO.clear()
    counts = {"walks": 0, "figures": 0}

    def counting(name, function):
        def wrapped(*args, **kwargs):
            counts[name] += 1
            return function(*args, **kwargs)

        return wrapped

    monkeypatch.setattr(chain_plans, "plan_curve", counting("walks", chain_plans.plan_curve))
    monkeypatch.setattr(
        chain_plans, "chain_fidelity", counting("figures", chain_plans.chain_fidelity)
    )
    return counts


def test_chains_of_one_shape_are_planned_once_and_not_again_after_a_pitch_change(counted):
    # every chain of a display without a model hangs straight: one shape
    plan = plan_chains(wall_curves(SETTINGS), SETTINGS)
    assert counted == {"walks": 1, "figures": 1}
    assert [c.index for c in plan.chains] == list(range(8))
    moved = SETTINGS.with_(pitch=25.0)
    again = plan_chains(wall_curves(moved), moved)
    assert counted == {"walks": 1, "figures": 1}
    np.testing.assert_allclose([c.x for c in again.chains], moved.chain_x())
    assert [c.fidelity for c in again.chains] == [c.fidelity for c in plan.chains]
    assert [c.folds for c in again.chains] == [c.folds for c in plan.chains]


def test_a_brush_stroke_walks_only_the_chains_it_changed(counted):
    curves = wall_curves(SETTINGS)
    bent = curves[0].curve.copy()
    bent = np.vstack([bent[:1], [[40.0, -60.0]], bent[1:]])
    plan_chains([ChainCurve(0, curves[0].x, bent), *curves[1:]], SETTINGS)
    before = dict(counted)
    other = np.vstack([bent[:1], [[55.0, -90.0]], bent[1:]])
    plan_chains([curves[0], ChainCurve(1, curves[1].x, other), *curves[2:]], SETTINGS)
    assert counted["walks"] - before["walks"] == 1  # chain 1's new curve alone


def test_chains_that_share_their_work_keep_their_own_index_in_warnings(monkeypatch):
    MEMO.clear()

    def broken(*args, **kwargs):
        raise shapely.errors.GEOSException("TopologyException: side location conflict")

    monkeypatch.setattr(chain_plans, "strip_curve", broken)
    plan = plan_chains(wall_curves(SETTINGS), SETTINGS)
    for chain in plan.chains:
        (note,) = [w for w in chain.warnings if getattr(w, "code", None) == "strip_fallback"]
        assert note.fields["chain"] == chain.index


def test_an_empty_section_gives_one_region_and_a_fresh_curve_each_time():
    a_curve, a_warnings, a_region = chain_curve(np.zeros((0, 2, 2)), SETTINGS, gap=1e-6)
    b_curve, _, b_region = chain_curve(np.zeros((0, 2, 2)), SETTINGS, gap=1e-6)
    assert a_region is b_region and a_warnings == ()
    assert a_curve is not b_curve and a_curve.flags.writeable
    np.testing.assert_array_equal(a_curve, [SETTINGS.start_point, [10.0, -200.0]])
    assert a_region.equals(wall_curves(SETTINGS)[0].region)


def _sample_polyline_by_segments(curve, spacing):
    """The rule of sample_polyline, one segment at a time."""
    points = []
    for a, b in zip(curve[:-1], curve[1:], strict=True):
        d = b - a
        pieces = max(int(np.ceil(np.linalg.norm(d) / spacing)), 1)
        points += [a + d * (m / pieces) for m in range(pieces)]
    return np.array([*points, curve[-1]])


@settings(max_examples=60, deadline=None)
@given(
    points=st.lists(st.tuples(st.floats(-500, 500), st.floats(-500, 500)), min_size=2, max_size=20),
    spacing=st.sampled_from([0.01, 0.1, 0.7, 5.0]),
)
def test_sample_polyline_is_its_rule_bit_for_bit(points, spacing):
    curve = np.array(points)
    np.testing.assert_array_equal(
        sample_polyline(curve, spacing), _sample_polyline_by_segments(curve, spacing)
    )


def test_contract_vertices_take_the_rows_of_each_fold():
    folds = "LRSSLRRLS"
    pose = forward(folds, 10.0, (15.0, 0.0))
    rows = {"L": [0, 1, 2], "R": [0, 1, 3], "S": [0, 1, 2, 3]}
    for fold, quad, got in zip(folds, pose.quads, pose.contract_vertices(), strict=True):
        np.testing.assert_array_equal(got, quad[rows[fold]])


@pytest.mark.parametrize("length", [40, 3000])
def test_the_cell_test_is_membership_of_the_floor_cell(length):
    """Short chains use a table of their box of cells, a long diagonal chain its sorted
    keys: both say whether a point's floor cell (Lattice.cell_of) is one of the cells."""
    lattice = Lattice.from_start([10.0, 0.0], 10.0)
    k = np.arange(length)
    cells = np.stack([k // 2, k // 2, k // 2 * 2 + k % 2], axis=1)  # a diagonal strip
    members = _CellSet(cells, lattice)
    assert (members.table is None) == (length == 3000)
    rng = np.random.default_rng(4)
    points = lattice.to_uv(rng.uniform(-3, length / 2 + 3, size=(4000, 2)))
    ids = {tuple(c) for c in cells.tolist()}
    expected = [tuple(c) in ids for c in lattice.cell_of(points).tolist()]
    np.testing.assert_array_equal(members.contains(points), expected)
