"""The device panel in-process against the virtual chain: no browser, a real viser server.

Every operation runs on the panel's worker thread; the tests wait for it and
then read the panel's texts, its state machine and the driver's known state.
"""

import re
import time

import pytest

from chainfold.app.web.device.state import Control, Phase
from chainfold.hardware.driver.job import JobState


@pytest.fixture
def notes(app, monkeypatch):
    """Every notification the app shows, as (title, body)."""
    shown = []
    original = app.ctx.notify

    def record(client, title, body, *args, **kwargs):
        shown.append((title, body))
        return original(client, title, body, *args, **kwargs)

    monkeypatch.setattr(app.ctx, "notify", record)
    return shown


@pytest.fixture
def panel(app):
    panel = app.device_panel
    yield panel
    panel.abort()
    assert panel.wait_idle(30)
    if panel.state.phase is not Phase.DISCONNECTED:
        panel.disconnect()
        assert panel.wait_idle(30)


def _connect(panel, speed="max"):
    panel.speed.value = speed
    panel._refresh_ports()
    panel.connect()
    assert panel.wait_idle(30)
    assert panel.state.phase is Phase.CONNECTED


def _wait(condition, timeout=30.0):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("condition not reached")
        time.sleep(0.02)


def test_the_virtual_chain_is_the_default_port_sized_like_the_plan(app, panel):
    assert panel.port.value == "virtual chain (2 x 8 particles)" == panel.port.options[0]
    assert panel.state.enabled(True) == {Control.PORT, Control.SPEED, Control.CONNECT}
    assert panel.connect_button.disabled is False and panel.push_button.disabled is True


def test_connect_discover_localize_push_unfold(app, panel, notes):
    _connect(panel)
    assert "Connected: chainfold-sim" in panel.info.content and "2 buses" in panel.info.content
    assert panel.push_button.disabled is False and panel.connect_button.disabled is True
    panel.discover()
    assert panel.wait_idle(30)
    assert "2 chains, search order (not localized)" in panel.chains_text.content
    assert "9 rungs" in panel.chains_text.content  # 8 particles hang from 9 rungs
    panel.localize()
    assert panel.wait_idle(60)
    assert "top to bottom" in panel.chains_text.content
    assert "Localized by group" in panel.chains_text.content
    panel.calibrate()
    assert panel.wait_idle(60)
    assert panel.window.text.content.startswith("Calibrated: "), panel.window.text.content
    assert "counts per particle, t_SMA" in panel.window.text.content
    plan = app.session.result.plan
    panel.push()
    assert panel.wait_idle(60)
    runs = len(plan.effective_schedule())
    assert panel.progress.value == pytest.approx(100.0)
    # the end names the runs, the wall time and what the real display takes
    assert panel.progress_text.content.startswith(f"Folded: {runs} runs, done in ")
    assert "(the real display: about " in panel.progress_text.content
    # Judged by the driver's known state, not the panel's own text only:
    known = panel.device.snapshot().particles
    assert [list(p) for p in known] == [list(c.folds) for c in plan.chains]
    assert "Matches the plan." in panel.state_text.content
    assert app.view._device_names == {"/device/00", "/device/01"}
    panel.unfold()
    assert panel.wait_idle(30)
    assert all(set(p) == {"S"} for p in panel.device.snapshot().particles)
    assert "0 folded per chain" in panel.state_text.content
    assert not any("failed" in title for title, _ in notes), notes


def test_pause_holds_the_fold_abort_stops_it_and_push_resumes(app, panel, notes):
    _connect(panel, speed="10")  # about 0.2 s of real time per run
    plan = app.session.result.plan
    total = len(plan.effective_schedule())
    assert total >= 3
    panel.push()
    panel.pause()
    assert panel.state.phase is Phase.PAUSED
    assert panel.resume_button.disabled is False and panel.pause_button.disabled is True
    job = lambda: panel.device.job  # noqa: E731
    _wait(lambda: job() is not None and job().progress.state is JobState.PAUSED)
    held = job().progress.completed_runs
    time.sleep(0.5)
    assert job().progress.completed_runs == held < total  # nothing folds while paused
    panel.resume()
    _wait(lambda: job().progress.completed_runs > held)
    panel.abort()
    assert panel.wait_idle(30)
    assert panel.state.phase is Phase.CONNECTED
    done = job().progress.completed_runs
    assert done < total and job().progress.state is JobState.ABORTED
    resumes = "Push plan resumes the fold from the next run; Unfold straightens it."
    assert (
        "Fold stopped by Abort",
        f"fold aborted after run {done} of {total}. {resumes}",
    ) in notes
    assert panel.window.text.content.endswith(
        f"Fold stopped by Abort. fold aborted after run {done} of {total}. {resumes}"
    )
    panel.speed.value = "max"
    panel.push()  # the same plan: resumes after the last completed run
    assert panel.wait_idle(60)
    assert job().progress.state is JobState.DONE and len(job().timings) == total
    assert "Matches the plan." in panel.state_text.content


def test_emergency_stop_ends_the_fold_with_motor_and_power_off(app, panel, notes):
    _connect(panel, speed="10")  # one run takes about 170 ms of real time
    plan = app.session.result.plan
    panel.push()
    job = lambda: panel.device.job  # noqa: E731
    _wait(lambda: job() is not None and job().progress.state is JobState.RUNNING)
    panel.emergency_stop()  # during the first run (or, on a slow machine, just after it)
    assert panel.wait_idle(30)
    assert panel.state.phase is Phase.CONNECTED
    assert ("Emergency stop sent", "Motor and SMA power are off.") in notes
    progress = job().progress
    total = len(plan.effective_schedule())
    if progress.state is JobState.FAILED:  # the stop ended the running run
        stopped = [body for title, body in notes if title == "Fold stopped by the emergency stop"]
        assert stopped and stopped[-1].startswith("Motor and SMA power are off."), notes
    else:  # it came between runs: the job stops before the next one
        assert progress.state is JobState.ABORTED, progress
    assert progress.completed_runs <= 1 < total
    status = panel.device.status()
    assert status["motor"] == "off" and status["bus"] == "data"


def test_a_plan_the_virtual_chain_cannot_simulate_is_a_notification(app, panel, notes):
    app.session.change(lambda d: d.with_settings(d.settings.with_(chains=70)))
    assert app.wait_idle(60)
    try:
        assert panel.port.value == "virtual chain (70 x 8 particles)"
        panel.connect()
        assert panel.wait_idle(30)
        assert panel.state.phase is Phase.DISCONNECTED
        title, body = notes[-1]
        assert title == "Connect failed"
        assert "chains must be a whole number 1..64, got 70" in body
        assert app.server.get_port() > 0  # the server is still there
    finally:
        app.session.undo()
        assert app.wait_idle(60)


def test_a_plan_that_does_not_match_the_chains_is_refused_by_name(app, panel, notes):
    _connect(panel)  # a virtual chain of 2 x 8 particles
    app.session.change(lambda d: d.with_settings(d.settings.with_(particles_per_chain=9)))
    assert app.wait_idle(60)
    try:
        panel.push()
        assert panel.wait_idle(30)
        title, body = notes[-1]
        assert title == "Fold failed"
        assert body.startswith("chain 0: the device found 9 rungs, the plan needs 10")
        assert panel.state.phase is Phase.CONNECTED
        assert "different number of chains or particles" in panel.state_text.content
    finally:
        app.session.undo()
        assert app.wait_idle(60)


def test_push_without_a_connection_is_refused(app, panel, notes):
    panel.push()
    assert panel.wait_idle(5)
    assert notes[-1] == ("Device busy", "cannot fold while disconnected")
    assert panel.state.phase is Phase.DISCONNECTED


def test_localize_shows_its_probes_moving_with_an_eta_and_the_status_line(app, panel):
    _connect(panel, speed="10")  # about 35 probes (2 x 9 rungs), ten times real time
    panel.discover()
    assert panel.wait_idle(60)
    assert panel.window.text.content.startswith("Discovered: 18 switches on 2 buses")
    seen, status = [], []
    panel.localize()
    deadline = time.monotonic() + 60
    while not panel.wait_idle(0.05) and time.monotonic() < deadline:
        seen.append(panel.window.text.content)
        status.append(panel.window.status.content)
    assert panel.state.phase is Phase.CONNECTED
    moving = [t for t in dict.fromkeys(seen) if t.startswith("Localizing: ")]
    assert len(moving) >= 3, seen[-5:]  # the count moves while it runs
    # the total is the driver's estimate, fixed before the first probe
    # (past the estimate the line says so: "... probes (about N expected) — ...")
    totals = {re.search(r" (?:of |\(about )(\d+)", t).group(1) for t in moving}
    assert len(totals) == 1 and 20 <= int(totals.pop()) <= 60, moving
    assert any("left" in t for t in moving), moving  # an ETA once some are done
    assert any(s.endswith("· localizing") for s in status), status[-3:]
    assert panel.window.text.content.startswith("Localized: ")
    assert panel.window.status.content.endswith("· idle")
