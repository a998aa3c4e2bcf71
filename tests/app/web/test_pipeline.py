"""Design -> plan through the real mesh pipeline, on a bundled example."""

import numpy as np
import pytest

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.planner.display import stages
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import BrushStroke
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import InputError
from chainfold.planner.files import plan_to_dict
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

pytestmark = pytest.mark.skipif(not example_names(), reason="no bundled example models")

SETTINGS = DisplaySettings(chains=6, pitch=20.0, particles_per_chain=80, height=150.0)


@pytest.fixture(scope="module")
def model():
    return read_example(example_names()[0])


def test_a_design_plans_every_chain_with_its_source(model):
    result = MeshPipeline().compute(Design(model, Placement(), settings=SETTINGS))
    plan = result.plan
    assert len(plan.chains) == 6 and plan.display == SETTINGS
    assert np.allclose([c.x for c in plan.chains], SETTINGS.chain_x())
    assert plan.source.name == model.name and plan.source.sha256 == model.sha256
    assert result.placed.vertices.shape == np.asarray(model.loaded.mesh.vertices).shape
    assert set(result.timings_ms) == {"place", "curves", "plan"}


def test_sections_are_reused_when_only_n_changes(model):
    # With the fit to width and height the placement does not depend on N.
    pipeline = MeshPipeline()
    design = Design(model, Placement(fit="size"), settings=SETTINGS)
    first = pipeline.curves(design)
    again = pipeline.curves(design.with_settings(SETTINGS.with_(particles_per_chain=90)))
    assert again is first
    assert pipeline.curves(design.with_settings(SETTINGS.with_(chains=5))) is not first


def test_the_budget_fit_places_again_when_n_changes_and_reports_the_fit(model):
    pipeline = MeshPipeline()
    design = Design(model, Placement(), settings=SETTINGS.with_(particles_per_chain=40))
    tight = pipeline.compute(design)
    roomy = pipeline.compute(design.with_settings(SETTINGS.with_(particles_per_chain=400)))
    assert tight.placed is not roomy.placed
    assert tight.plan.fit.mode == "budget"
    assert tight.plan.fit.scale <= roomy.plan.fit.scale
    assert all(c.status == "ok" for c in roomy.plan.chains)


@pytest.mark.parametrize("fit", ["size", "budget"])
def test_the_cached_stages_give_the_plans_plan_design_makes_afresh(model, monkeypatch, fit):
    """The app plans by plan_design on its cached stages: a design met again (or changed in
    N under the fit to size, or by a brush stroke) is neither placed nor sectioned again,
    and each of its plans is the one plan_design makes afresh."""
    made = {"place": 0, "section": 0}

    def counted(name, function):
        def count(*args, **kwargs):
            made[name] += 1
            return function(*args, **kwargs)

        return count

    monkeypatch.setattr(stages, "place_model", counted("place", stages.place_model))
    monkeypatch.setattr(stages, "chain_curves", counted("section", stages.chain_curves))
    pipeline = MeshPipeline()
    design = Design(model, Placement(fit=fit), settings=SETTINGS)
    start = pipeline.compute(design).curves[2]
    x = float(SETTINGS.chain_x()[2])
    stroke = BrushStroke(x, float(start[0, 0]) + 5, -75.0, radius=30.0, strength=20.0)
    designs = [design.with_edit(stroke), design]
    if fit == "size":  # the size fit's placement and sections do not depend on N
        designs.append(design.with_settings(SETTINGS.with_(particles_per_chain=90)))
    results = [pipeline.compute(d) for d in designs]
    sectioned = 1 if fit == "size" else 0  # the budget search sections as it fits
    assert made == {"place": 1, "section": sectioned}
    for d, result in zip(designs, results, strict=True):
        assert plan_to_dict(result.plan) == plan_to_dict(stages.plan_design(d))
    assert made["place"] == 1 + len(designs)


def test_a_brush_stroke_survives_a_change_of_particles(model):
    pipeline = MeshPipeline()
    design = Design(model, Placement(), settings=SETTINGS)
    x = float(SETTINGS.chain_x()[2])
    base = pipeline.compute(design)
    start = base.curves[2]
    stroke = BrushStroke(x, float(start[0, 0]) + 5, -75.0, radius=30.0, strength=20.0)
    edited = pipeline.compute(design.with_edit(stroke))
    assert edited.curves[2][:, 0].max() > start[:, 0].max() - 1e-9
    assert not np.array_equal(edited.curves[2], start)
    more = pipeline.compute(
        design.with_edit(stroke).with_settings(SETTINGS.with_(particles_per_chain=100))
    )
    assert np.array_equal(more.curves[2], edited.curves[2])


def test_a_cached_placement_does_not_let_a_silhouette_deeper_than_the_chains_reach(model):
    """Fewer particles shorten a chain's reach (planner.ranges.silhouette_depth): the
    pipeline's cached placed model is no way around the check the CLI and the project
    reader make, so the app refuses the design as they do."""
    design = Design(model, Placement(fit="size"), settings=SETTINGS, silhouette=300.0)
    pipeline = MeshPipeline()
    pipeline.compute(design)  # 80 particles of 10 mm reach 400 mm
    fewer = design.with_settings(SETTINGS.with_(particles_per_chain=40))  # 200 mm
    with pytest.raises(InputError, match="silhouette depth 300"):
        stages.plan_design(fewer)
    with pytest.raises(InputError, match="silhouette depth 300"):
        pipeline.compute(fewer)


def test_without_a_model_chains_hang_straight():
    result = MeshPipeline().compute(Design(None, Placement(), settings=SETTINGS))
    u0 = SETTINGS.start_point[0]
    assert all(np.allclose(c.curve, [[u0, 0.0], [u0, -150.0]]) for c in result.plan.chains)


def test_the_caches_keep_the_last_two_models_only():
    """An old upload's placed mesh is not held by the caches once two newer models planned."""
    import weakref

    models = [read_example(example_names()[0]) for _ in range(3)]
    pipeline = MeshPipeline()
    for m in models:
        pipeline.compute(Design(m, Placement(), settings=SETTINGS))
    first, mesh = weakref.ref(models[0]), weakref.ref(models[0].loaded)
    held = {key[0] for cache in (pipeline._placed, pipeline._curves) for key in cache}
    assert held == set(models[1:])
    models.pop(0)
    assert first() is None and mesh() is None  # nor by the planner's memos
