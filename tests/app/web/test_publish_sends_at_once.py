"""A published plan is sent to the browsers at once: the app flushes viser's outgoing
messages when the publish has queued them all (else they wait for viser's next window, up
to 1/60 s), before the fold-time analysis starts."""

from __future__ import annotations

from dataclasses import replace


def test_the_publish_flushes_its_messages_before_the_analysis(app, monkeypatch):
    steps = []
    flush, published, analyse = app.server.flush, app.ctx.result_published, app._analyse

    def flushed():
        steps.append("flush")
        flush()

    def panels(result):
        published(result)
        steps.append("panels")

    def analysed(result):
        steps.append("analysis")
        analyse(result)

    monkeypatch.setattr(app.server, "flush", flushed)
    monkeypatch.setattr(app.ctx, "result_published", panels)
    monkeypatch.setattr(app, "_analyse", analysed)
    settings = app.session.design.settings
    app.session.change(lambda d: d.with_settings(replace(settings, pitch=settings.pitch + 1.0)))
    assert app.wait_idle(60)
    assert steps[:3] == ["panels", "flush", "analysis"]
