"""Desktop habits without a browser: hints on every input, Undo / Redo labels and hotkeys,
the brush's ring and defaults, Help, and the change descriptions behind the labels."""

import time

import numpy as np

from chainfold.app.web.design.describe import describe
from chainfold.app.web.panels.edit import BRUSH_STRENGTH_MM, edits_text
from chainfold.app.web.panels.help import help_markdown
from chainfold.app.web.scene.brush import ring_segments
from chainfold.planner.display.design import Design
from chainfold.planner.display.edits import BrushStroke, CurveOverride
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

#: The display of this module's app (the ``app`` fixture, conftest.py).
APP_SETTINGS = DisplaySettings(chains=3, particles_per_chain=20, height=50.0)


def _settle(app):
    assert app.wait_idle(60)
    time.sleep(0.2)


def test_every_input_has_a_hint(app):
    # Inputs are the handles with a label and a hint property (not progress bars or charts).
    handles = [
        h
        for h in app.server.gui._gui_input_handle_from_uuid.values()
        if "label" in h._prop_hints and "hint" in h._prop_hints
    ]
    assert len(handles) > 40
    missing = [h.label for h in handles if not h.hint]
    assert not missing, missing


def test_undo_and_redo_say_what_they_do_and_are_off_when_there_is_nothing(app):
    edit = app.edit_panel
    while app.session.can_undo:
        app.session.undo()
    app.ctx.design_replaced()
    _settle(app)
    app.session.change(lambda d: d.with_settings(d.settings.with_(chains=4)))
    _settle(app)
    app.session.change(lambda d: d.with_fill("solid"))
    _settle(app)
    assert edit.undo.label == "Undo: Fill bridge → solid" and not edit.undo.disabled
    assert edit.redo.label == "Redo" and edit.redo.disabled
    hotkeys = {(c.hotkey, c.modifier): c.disabled for c, _ in edit.commands}
    assert hotkeys == {
        ("Z", "cmd/ctrl"): False,
        ("Z", "cmd/ctrl+shift"): True,
        ("Y", "cmd/ctrl"): True,
    }
    edit._step(None, undo=True)
    _settle(app)
    assert edit.undo.label == "Undo: Chains 3 → 4"
    assert edit.redo.label == "Redo: Fill bridge → solid" and not edit.redo.disabled
    edit._step(None, undo=True)
    _settle(app)
    assert edit.undo.label == "Undo" and edit.undo.disabled
    assert app.display_panel.chains.value == 3


def test_describe_names_edits_models_and_several_changes():
    a = Design(model=None, settings=DisplaySettings(chains=24))
    stroke = BrushStroke(0.0, 10.0, -50.0, 40.0, 80.0)
    assert describe(a, a.with_edit(stroke)) == "brush stroke"
    assert describe(a.with_edit(stroke), a.with_edit(stroke).without_edits()) == "Clear edits"
    many = a.with_settings(a.settings.with_(chains=30, pitch=25.0, height=400.0))
    assert describe(a, many) == "Chains 24 → 30, Pitch 20 → 25 and 1 more"
    assert describe(a, a) == ""
    if example_names():
        model = read_example(example_names()[0])
        assert describe(a, a.with_model(model, a.placement)) == f"open {model.name}"


def test_imported_curves_are_not_counted_as_edits():
    curve = np.array([[5.0, 0.0], [5.0, -50.0]])
    edits = (CurveOverride(0.0, curve), CurveOverride(20.0, curve))
    assert edits_text(edits) == "Edits: 0 (on the 2 curves of the imported plan)"
    assert edits_text(edits + (BrushStroke(0.0, 5.0, -20.0, 40.0, 80.0),)).startswith("Edits: 1")


def test_the_brush_ring_is_its_reach_in_the_wall_parallel_plane():
    segments = ring_segments(10.0, 30.0, -100.0, 40.0, count=32)
    points = segments.reshape(-1, 3)
    assert segments.shape == (32, 2, 3)
    assert np.allclose(points[:, 1], 30.0)
    assert np.allclose(np.hypot(points[:, 0] - 10.0, points[:, 2] + 100.0), 40.0)
    assert np.allclose(segments[1:, 0], segments[:-1, 1])  # a closed chain of segments
    assert BRUSH_STRENGTH_MM == 80.0


def test_the_brush_defaults_and_ring_in_the_app(app):
    edit = app.edit_panel
    assert edit.strength.value == BRUSH_STRENGTH_MM
    edit.brush.value = True
    assert app.server.scene.get_handle_by_name("/brush/ring") is not None
    edit.brush.value = False
    assert app.server.scene.get_handle_by_name("/brush/ring") is None


def test_help_names_the_workflow_keys_and_docs():
    text = help_markdown()
    for words in ("Workflow", "Ctrl+Z", "Ctrl+Y", "docs/app.md", "Emergency stop", "Legend"):
        assert words in text
