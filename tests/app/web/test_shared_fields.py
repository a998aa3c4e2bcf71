"""Shared fields without a browser (docs/app.md "Several browsers"): changes of two Display
fields at once both count, a stale design snapshot is never shown, and a recorded drag
updates Undo's label even when the plan does not change."""

from __future__ import annotations

import threading

from chainfold.planner.plan_model import DisplaySettings


class _Client:
    client_id = 1

    def add_notification(self, *args, **kwargs):
        return None


#: The display of this module's app (the ``app`` fixture, conftest.py).
APP_SETTINGS = DisplaySettings(chains=3, particles_per_chain=20, height=50.0)


def test_two_fields_changed_at_once_both_count(app):
    panel = app.display_panel
    start = threading.Barrier(2)

    def change(name, value):
        start.wait()
        panel._changed(_Client(), name, value)

    threads = [
        threading.Thread(target=change, args=("chains", 5)),
        threading.Thread(target=change, args=("height", 80.0)),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    settings = app.session.design.settings
    assert (settings.chains, settings.height) == (5, 80.0)
    assert (panel.chains.value, panel.height.value) == (5, 80.0)
    assert app.wait_idle(60) and len(app.session.result.plan.chains) == 5


def test_a_stale_snapshot_is_not_shown(app):
    panel = app.display_panel
    old = app.session.design
    app.session.change(lambda d: d.with_settings(d.settings.with_(chains=4)))
    panel.show_design(old)  # a listener handed a design older than the current one
    assert panel.chains.value == 4 and panel.chains.handle.value == "4"
    assert app.wait_idle(60)


def test_a_refused_value_leaves_the_design_and_shows_it_again(app):
    panel = app.display_panel
    before = app.session.design
    panel._changed(_Client(), "pitch", 0.5)  # below planner/ranges.py's 1 mm
    assert app.session.design is before
    assert panel.pitch.value == before.settings.pitch


def test_a_recorded_drag_updates_undo_and_redo_though_the_plan_stays(app):
    session, edit = app.session, app.edit_panel
    session.undo()  # something to redo
    app.ctx.design_replaced()
    assert app.wait_idle(60) and not edit.redo.disabled
    before = session.design
    session.change(lambda d: d.with_settings(d.settings.with_(height=90.0)), record=False)
    assert app.wait_idle(60)  # the drag's last pose is planned and shown
    session.commit(before)  # released where it stood: no new plan; the redo branch goes
    assert edit.redo.disabled and edit.redo.label == "Redo"
    assert edit.undo.label.startswith("Undo: Height") and edit.undo.label.endswith("→ 90")
