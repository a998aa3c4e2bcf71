"""The 3D view's aids without a browser: camera framing, the drawn box, labels, the legend."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene.camera import FILL, View, drawn_box, drawn_points, frame
from chainfold.app.web.scene.labels import MAX_OVERFLOW_LABELS, plan_labels
from chainfold.app.web.scene.legend import legend_html
from chainfold.app.web.scene.palette import PALETTE
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

from .pinhole import box_corners, pinhole


@given(
    st.tuples(*[st.floats(-500, 500)] * 3),
    st.tuples(*[st.floats(1, 2000)] * 3),
    st.sampled_from(list(View)),
    st.floats(0.8, 2.5),
    st.floats(0.0, 0.4),
)
# deep and narrow, seen end on: framed from a millimetre in front of its near face
@example((0.0, 0.0, 0.0), (1.0, 464.0, 1.0), View.FRONT, 1.0, 0.0)
@example((0.0, 0.0, 0.0), (2000.0, 1.0, 1.0), View.SIDE, 1.0, 0.0)  # in closed form
def test_the_box_is_whole_large_and_left_of_the_panel(lo, size, view, aspect, share):
    lo = np.array(lo)
    hi = lo + np.array(size)
    fov = np.deg2rad(50)
    pose = frame(lo, hi, view, fov, aspect, share)
    xy = pinhole(pose, box_corners(lo, hi), fov, aspect)
    right_edge = 1 - 2 * share  # the panel covers NDC x beyond this
    assert np.all(xy[:, 0] >= -1 - 1e-6) and np.all(xy[:, 0] <= right_edge + 1e-6)
    assert np.all(np.abs(xy[:, 1]) <= 1 + 1e-6)
    # Tight: some corner touches the framing margin around the free area's centre.
    reach = max(np.max(np.abs(xy[:, 0] + share)) / (1 - share), np.max(np.abs(xy[:, 1])))
    assert FILL * 0.99 < reach <= FILL + 1e-6


def test_front_looks_straight_at_the_wall_with_x_to_the_left():
    pose = frame((-100, 0, -200), (100, 20, 0), View.FRONT, aspect=1.0)
    assert pose.position[1] > 0 and pose.position[0] == pytest.approx(pose.look_at[0])
    xy = pinhole(pose, np.array([[100.0, 0, -100], [-100.0, 0, -100]]), np.deg2rad(50), 1.0)
    assert xy[0, 0] < xy[1, 0]  # +X is on the viewer's left


def test_a_degenerate_box_still_frames():
    pose = frame((5, 5, 5), (5, 5, 5))
    assert np.all(np.isfinite(pose.position)) and pose.position != pose.look_at


@pytest.fixture(scope="module")
def building_plan():
    if not example_names():
        pytest.skip("no bundled example models")
    name = "building.stl" if "building.stl" in example_names() else example_names()[0]
    design = Design(
        model=read_example(name),
        placement=Placement(),
        settings=DisplaySettings(chains=12, particles_per_chain=160, height=400.0),
    )
    return MeshPipeline().compute(design).plan


def test_the_drawn_box_holds_every_folded_particle_and_the_wall(building_plan):
    plan = building_plan
    lo, hi = drawn_box(plan, plan.display)
    wall, _ = geo.wall_and_rail(plan.display)
    assert lo[2] <= wall.center[2] - wall.size[2] / 2
    for chain in plan.chains:
        quads, _ = geo.chain_quads(chain, include_spare=False)
        if len(quads):
            assert quads[..., 1].min() >= lo[2] - 1e-9 and quads[..., 0].max() <= hi[1] + 1e-9


def test_labels_name_the_tails_and_the_overflows(building_plan):
    labels = plan_labels(building_plan)
    over = [c.index for c in building_plan.chains if c.status == "overflow"]
    tails = [label for label in labels if label.name == "/labels/tails"]
    has_tails = any("tail" in c.roles for c in building_plan.chains)
    assert len(tails) == int(has_tails)
    if has_tails:
        v = [
            np.asarray(p)[:, 1]
            for c in building_plan.chains
            for p, r in zip(c.vertices, c.roles, strict=True)
            if r == "tail"
        ]
        low, high = min(x.min() for x in v), max(x.max() for x in v)
        assert low <= tails[0].position[2] <= high  # at the tails' height
    named = [label.text for label in labels if label.name == "/labels/overflow"]
    assert len(named) == (1 if over else 0)
    for index in over[:MAX_OVERFLOW_LABELS]:
        assert str(index) in named[0]
    assert plan_labels(None) == []


def test_the_legend_lists_every_colour_with_its_meaning():
    html = legend_html()
    for entry in PALETTE:
        for color in entry.colors:
            assert "rgb({},{},{})".format(*color) in html
        assert entry.meaning.split(":")[0] in html
    for word in ("L fold", "R fold", "Tail", "Target curve", "Selected", "Lattice", "overflow"):
        assert word in html
    assert "Device state" in html


def test_framing_the_drawn_corners_keeps_them_in_view_and_fills_more(building_plan):
    plan = building_plan
    points = drawn_points(plan, plan.display)
    lo, hi = points.min(axis=0), points.max(axis=0)
    assert np.allclose((lo, hi), drawn_box(plan, plan.display))
    fov, aspect, share = np.deg2rad(75), 1400 / 900, 400 / 1400
    tight = frame(lo, hi, View.FIT, fov, aspect, share, points)
    loose = frame(lo, hi, View.FIT, fov, aspect, share)
    xy = pinhole(tight, points, fov, aspect)
    assert np.all(xy[:, 0] >= -1 - 1e-6) and np.all(xy[:, 0] <= 1 - 2 * share + 1e-6)
    assert np.all(np.abs(xy[:, 1]) <= 1 + 1e-6)
    # Closer: the drawn corners, not the box's empty far corners, decide the distance.
    distance = lambda pose: np.linalg.norm(np.subtract(pose.position, pose.look_at))  # noqa: E731
    assert distance(tight) < distance(loose)
