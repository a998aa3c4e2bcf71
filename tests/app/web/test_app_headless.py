"""The web app in-process without a browser: loading, bad files, settings, undo, export."""

import json
import time

import pytest

from chainfold.app.web.app import WebApp
from chainfold.app.web.panels.files import design_from_plan
from chainfold.planner.files import plan_from_dict, plan_to_dict
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

pytestmark = pytest.mark.skipif(not example_names(), reason="no bundled example models")


@pytest.fixture(scope="module")
def app():
    app = WebApp(
        port=0,
        model=read_example(example_names()[0]),
        settings=DisplaySettings(chains=6, particles_per_chain=80, height=150.0),
    )
    assert app.wait_idle(60)
    yield app
    app.stop()


def test_first_plan_is_published(app):
    result = app.session.result
    assert result is not None and len(result.plan.chains) == 6
    assert "6 chains" in app.summary.text.content
    assert result.design.model.name in app.summary.text.content


def test_a_bad_file_keeps_the_model_and_the_plan(app):
    before = app.session.result
    assert app.model_panel.load(b"\x00garbage" * 10, "broken.stl", None) is False
    assert app.wait_idle(30)
    assert app.session.result is before and app.session.design.model is before.design.model


def test_settings_change_then_undo(app):
    app.session.change(lambda d: d.with_settings(d.settings.with_(chains=4)))
    assert app.wait_idle(60)
    assert len(app.session.result.plan.chains) == 4 and "4 chains" in app.summary.text.content
    app.session.undo()
    app.ctx.design_replaced()
    assert app.wait_idle(60)
    assert len(app.session.result.plan.chains) == 6 and app.display_panel.chains.value == 6


def test_an_exported_plan_imports_to_the_same_plan(app):
    exported = json.loads(json.dumps(plan_to_dict(app.session.result.plan)))
    plan = plan_from_dict(exported)
    app.session.change(lambda d: design_from_plan(plan, d))
    assert app.wait_idle(60)
    again = app.session.result.plan
    assert [c.folds for c in again.chains] == [c.folds for c in plan.chains]
    app.session.undo()
    assert app.wait_idle(60)


def test_the_exported_display_loads_back_with_the_plan_s_particles(app):
    import io

    import trimesh

    from chainfold.app.web.panels.files import display_download

    name, data = display_download(app.session.result)
    assert name.endswith(".display.glb")
    scene = trimesh.load(io.BytesIO(data), file_type="glb")
    plates = scene.geometry["particles"].split(only_watertight=False)
    assert len(plates) == sum(len(c.folds) for c in app.session.result.plan.chains)
    assert len(scene.geometry["surface"].faces)


def test_the_fold_time_follows_the_plan(app):
    app.session.replan()
    assert app.wait_idle(60)
    deadline = time.monotonic() + 30
    while app.session.result.analysis is None and time.monotonic() < deadline:
        time.sleep(0.1)
    analysis = app.session.result.analysis
    assert analysis is not None and analysis.total_time_ms > 0
    assert "Estimated fold time" in app.summary.text.content
