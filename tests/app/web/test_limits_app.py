"""The app's Import plan and Open project with hostile files: one notification, no re-plan.

A project with display.chains = 100000 re-planned for 2 minutes at 5.3 GB; deeply nested
JSON gave the user no message at all. Both now give one notification naming the limit,
the design and its plan stay as they were, and the server keeps running.
"""

from __future__ import annotations

import contextlib
import json
import time
from types import SimpleNamespace

import pytest
from viser import UploadedFile

from chainfold.planner.files.project import project_to_bytes


@pytest.fixture
def notes(app, monkeypatch):
    shown = []
    monkeypatch.setattr(
        app.ctx, "notify", lambda client, title, body, *a, **k: shown.append((title, body))
    )
    return shown


def _upload(app, monkeypatch, button: str, name: str, content: bytes) -> None:
    """What viser does when a browser uploads ``content`` through ``button``."""
    panel = app.files_panel
    handle = getattr(panel, button)
    handle._impl.value = UploadedFile(name=name, content=content)
    handler = panel._import if button == "import_plan" else panel._open
    handler(SimpleNamespace(client=None))
    assert handle.value.content == b""  # the button lets go of the file (a refused 200 MB too)


DEEP = ("[" * 100_000 + "]" * 100_000).encode()


@pytest.mark.parametrize("button", ["import_plan", "open"])
def test_deeply_nested_json_gives_one_notification(app, notes, monkeypatch, button):
    before = app.session.result
    _upload(app, monkeypatch, button, "d.json", DEEP)
    assert len(notes) == 1
    title, body = notes[0]
    assert title == "Could not open d.json"
    assert "nests 100,000 levels" in body and "JSON nesting depth" in body
    assert app.wait_idle(10) and app.session.result is before


def test_a_project_with_100000_chains_is_refused_without_planning(app, notes, monkeypatch):
    before = app.session.result
    data = json.loads(project_to_bytes(app.session.design))
    data["display"]["chains"] = 100_000
    start = time.monotonic()
    _upload(app, monkeypatch, "open", "huge.chainfold.json", json.dumps(data).encode())
    assert time.monotonic() - start < 2
    assert len(notes) == 1 and "chains per display" in notes[0][1]
    assert app.wait_idle(10) and app.session.result is before
    assert app.session.design.settings.chains == 2


def test_a_valid_project_still_opens(app, notes, monkeypatch):
    data = json.loads(project_to_bytes(app.session.design))
    data["display"]["chains"] = 3
    _upload(app, monkeypatch, "open", "three.chainfold.json", json.dumps(data).encode())
    assert notes and notes[-1][0] == "Opened three.chainfold.json"
    assert app.wait_idle(60) and app.session.design.settings.chains == 3
    assert len(app.session.result.plan.chains) == 3


def test_a_valid_plan_still_imports(app, notes, monkeypatch):
    from chainfold.planner.files import dumps_plan, plan_to_dict

    assert app.wait_idle(60)
    text = dumps_plan(plan_to_dict(app.session.result.plan))
    _upload(app, monkeypatch, "import_plan", "same.plan.json", text.encode())
    assert notes and notes[-1][0] == "Imported same.plan.json"


@pytest.mark.parametrize(
    ("panel", "button", "variable", "title"),
    [
        ("model_panel", "upload", "CHAINFOLD_MAX_MODEL_BYTES", "Could not load"),
        ("files_panel", "import_plan", "CHAINFOLD_MAX_TEXT_BYTES", "Could not open"),
        ("files_panel", "open", "CHAINFOLD_MAX_TEXT_BYTES", "Could not open"),
    ],
)
def test_an_upload_over_its_limit_is_refused_at_its_first_message(
    app, notes, monkeypatch, panel, button, variable, title
):
    """Each upload button's limit, checked on the size the browser announces (docs/app.md
    "Uploads"); tests/app/web/test_upload_limits.py feeds viser the parts too."""
    import asyncio
    import uuid
    from concurrent.futures import ThreadPoolExecutor

    from viser import _messages

    monkeypatch.setenv(variable, "1000")
    connection = SimpleNamespace(queue_message=lambda m: None, atomic=contextlib.nullcontext)
    monkeypatch.setitem(
        app.server._connected_clients, 99, SimpleNamespace(_websock_connection=connection)
    )
    assert app.wait_idle(60)
    before = app.session.result
    handle = getattr(getattr(app, panel), button)
    message = _messages.FileTransferStartUpload(
        source_component_uuid=handle._impl.uuid,
        transfer_uuid=str(uuid.uuid4()),
        filename="big.file",
        mime_type="",
        part_count=1,
        size_bytes=1001,
    )
    # in a thread of its own: the browser tests' Playwright keeps a loop running in this one
    with ThreadPoolExecutor(1) as pool:
        handle = app.server._websock_server._handle_incoming_message
        pool.submit(asyncio.run, handle(99, message)).result()
    for _ in range(50):  # the browser is told from a thread
        if notes:
            break
        time.sleep(0.05)
    assert notes == [
        (
            f"{title} big.file",
            f"big.file is 1,001 bytes: over the limit of 1,000 bytes "
            f"({'bytes per model file' if 'MODEL' in variable else 'bytes per text file'}; "
            f"{variable} changes it)",
        )
    ]
    assert message.transfer_uuid not in app.server.gui._current_file_upload_states
    assert app.wait_idle(10) and app.session.result is before
