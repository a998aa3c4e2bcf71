"""A default fit that never leaves a chain overflowing: a chain whose full outline does not
fit even at half size is planned on its seen region, and says so (docs/frames.md "Fit")."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

pytest.importorskip("ifcopenshell")

from chainfold.planner.display.placement import (
    Placement,  # noqa: E402
    transform_vertices,  # noqa: E402
)
from chainfold.planner.display.stages import chain_curves, plan_display  # noqa: E402
from chainfold.planner.display.summary import summarize, summary_table  # noqa: E402
from chainfold.planner.files import load_mesh, plan_from_dict, plan_to_dict  # noqa: E402
from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions  # noqa: E402
from chainfold.planner.plan_model import DisplaySettings  # noqa: E402

#: The house as the old loader read it: plot, rooms, opening solids and trees included.
EVERYTHING = IfcOptions(include=tuple(c for c in DEFAULT_EXCLUDED if c != "IfcAnnotation"))


@pytest.fixture(scope="module")
def everything(house_ifc_path):
    loaded = load_mesh(house_ifc_path, weld=False, ifc=EVERYTHING)
    return loaded, plan_display(loaded, DisplaySettings())


def test_the_whole_export_overflows_on_its_full_outlines(everything):
    """The case the fallback is for: at half size and at the fit to size, chains overflow."""
    loaded, _ = everything
    forced = plan_display(loaded, DisplaySettings(), placement=Placement(fit="size"))
    assert sum(c.status == "overflow" for c in forced.chains) >= 4


def test_no_chain_overflows_and_the_seen_ones_say_so(everything):
    _, plan = everything
    seen = [c.index for c in plan.chains if c.follows == "seen_region"]
    assert all(c.status == "ok" for c in plan.chains)
    assert seen and plan.fit.seen_chains == tuple(seen)
    assert str(seen[0]) in plan.fit.note
    for c in plan.chains:
        said = any("planned on its seen region" in w for w in c.warnings)
        assert said == (c.index in seen)
    assert summarize(plan).seen_region == tuple(seen)
    assert "seen region only" in summary_table(plan)
    l = plan.edge_length
    assert max(c.fidelity.front_miss_mm for c in plan.chains) <= 1.0 * l
    assert max(c.fidelity.outside_mm for c in plan.chains) <= 1.5 * l


def test_the_plan_file_keeps_the_mark(everything):
    _, plan = everything
    data = plan_to_dict(plan)
    marks = [c.get("follows", "section") for c in data["chains"]]
    assert marks.count("seen_region") == len(plan.fit.seen_chains)
    again = plan_from_dict(data)
    assert [c.follows for c in again.chains] == [c.follows for c in plan.chains]


def test_the_curve_miss_is_still_the_true_sections(everything):
    """Measured here from the section at the plan's placement and the particles' own
    polygons, not by the planner's figures."""
    loaded, plan = everything
    settings = plan.display
    vertices = transform_vertices(np.asarray(loaded.mesh.vertices), plan.source.transform)
    true = chain_curves(vertices, np.asarray(loaded.mesh.faces), settings)
    l = settings.edge_length
    checked = 0
    for chain in plan.chains:
        if chain.follows != "seen_region":
            continue
        cells = [
            shapely.Polygon(v)
            for v, r in zip(chain.vertices, chain.roles, strict=True)
            if r == "curve"
        ]
        body = shapely.union_all(cells)
        line = shapely.LineString(true[chain.index].curve)
        points = shapely.points(
            [line.interpolate(t).coords[0] for t in np.arange(0, line.length, 0.05 * l)]
        )
        miss = float(shapely.distance(points, body).max())
        assert chain.fidelity.curve_miss_mm == pytest.approx(miss, abs=0.1 * l)
        assert miss > 1.5 * l  # its full outline is not what it shows
        checked += 1
    assert checked


def test_a_forced_fill_relief_or_size_fit_is_left_alone(house_ifc_path):
    loaded = load_mesh(house_ifc_path, weld=False, ifc=EVERYTHING)
    plan = plan_display(loaded, DisplaySettings(), fill="relief")
    assert all(c.follows == "section" for c in plan.chains)
    assert plan.fit.seen_chains == ()
