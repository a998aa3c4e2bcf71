"""After an upload the Example list shows "(uploaded: NAME)": Open example, which then had
nothing to open and did nothing, is disabled until a bundled example is chosen, and then
opens it (the app's Model panel, headless)."""

from __future__ import annotations

from types import SimpleNamespace

import trimesh


def _choose(handle, value) -> None:
    """What viser does when a browser picks ``value`` in a dropdown: the value, then the
    field's update callbacks."""
    handle._impl.value = value
    for callback in handle._impl.update_cb:
        callback(SimpleNamespace(client=None, client_id=0, target=handle))


def test_open_example_waits_for_a_choice_after_an_upload_then_opens_it(app):
    panel = app.model_panel
    box = trimesh.creation.box(extents=(40.0, 30.0, 20.0)).export(file_type="stl")
    assert panel.load(box, "box.stl", None)
    assert app.wait_idle(60) and app.session.design.model.name == "box.stl"
    assert panel.example.value == "(uploaded: box.stl)"
    assert panel.open_example.disabled  # nothing to open: the button says so

    _choose(panel.example, "pyramid.stl")
    assert not panel.open_example.disabled
    panel._open_example(SimpleNamespace(client=None))
    assert app.wait_idle(60) and app.session.design.model.name == "pyramid.stl"
    assert panel.example.value == "pyramid.stl" and not panel.open_example.disabled

    _choose(panel.example, "(uploaded: box.stl)")  # the stale entry is gone with the upload
    assert "(uploaded: box.stl)" not in panel.example.options


def test_a_click_on_the_placeholder_says_what_to_do(app, monkeypatch):
    shown = []
    monkeypatch.setattr(
        app.ctx, "notify", lambda client, title, body, *a, **k: shown.append((title, body)) or []
    )
    panel = app.model_panel
    box = trimesh.creation.box(extents=(40.0, 30.0, 20.0)).export(file_type="stl")
    assert panel.load(box, "box.stl", None) and app.wait_idle(60)
    shown.clear()
    panel._open_example(SimpleNamespace(client=None))  # a click that raced the disabling
    assert shown and shown[0][0] == "Choose an example first"
    assert "choose one of the bundled examples" in shown[0][1]
    assert app.session.design.model.name == "box.stl"
