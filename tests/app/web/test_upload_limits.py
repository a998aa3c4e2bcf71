"""Uploads over their size limit are refused while they arrive (app/web/upload_limits.py).

viser's own message handlers are fed the messages its browser client sends for an upload
(one FileTransferStartUpload, then 512 KB FileTransferParts), so these tests check what
the server keeps, against viser's real receiving code. The real browser is in
tests/app/browser/test_upload_limit.py.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
import uuid
from concurrent.futures import ThreadPoolExecutor
from types import SimpleNamespace

import pytest
from viser import _messages

from chainfold.app.web.upload_limits import UploadLimits, at_most
from chainfold.planner.limits import MODEL_BYTES

PART = 512 * 1024  # the part size of viser's browser client
CLIENT = 7


class FakeConnection:
    """What the uploading browser is sent."""

    def __init__(self) -> None:
        self.sent = []

    @contextlib.contextmanager
    def atomic(self):
        yield

    def queue_message(self, message) -> None:
        self.sent.append(message)


@pytest.fixture
def rig(server, monkeypatch):
    """An upload button capped at 1 MB, the browser it tells, and what it told."""
    monkeypatch.setenv(MODEL_BYTES.env, "1000000")
    button = server.gui.add_upload_button("Upload")
    uploads, refusals, told = [], [], threading.Event()
    button.on_upload(lambda event: uploads.append(button.value))
    connection = FakeConnection()
    client = SimpleNamespace(_websock_connection=connection)
    monkeypatch.setitem(server._connected_clients, CLIENT, client)  # a browser, connected

    def refused(who, name, why):
        refusals.append((who, name, why))
        told.set()

    limits = UploadLimits(server)
    assert limits.add(button, MODEL_BYTES, refused)
    yield SimpleNamespace(
        server=server,
        button=button,
        uploads=uploads,
        refusals=refusals,
        told=told,
        connection=connection,
        client=client,
        states=server.gui._current_file_upload_states,
    )
    button.remove()


def _send(server, message) -> None:
    """Hand ``message`` to viser as its websocket would; in a thread of its own, because
    the browser tests' Playwright keeps an event loop running in the main thread."""
    handle = server.gui._websock_interface._handle_incoming_message
    with ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, handle(CLIENT, message)).result()


def _start(rig, size: int, parts: int | None = None) -> str:
    transfer = str(uuid.uuid4())
    parts = -(-size // PART) if parts is None else parts
    _send(
        rig.server,
        _messages.FileTransferStartUpload(
            source_component_uuid=rig.button._impl.uuid,
            transfer_uuid=transfer,
            filename="big.stl",
            mime_type="model/stl",
            part_count=parts,
            size_bytes=size,
        ),
    )
    return transfer


def _part(rig, transfer: str, index: int, content: bytes) -> None:
    _send(
        rig.server,
        _messages.FileTransferPart(
            source_component_uuid=rig.button._impl.uuid,
            transfer_uuid=transfer,
            part_index=index,
            content=content,
        ),
    )


def _held(rig) -> int:
    """Bytes viser holds for transfers in flight."""
    return sum(sum(map(len, s["parts"].values())) for s in rig.states.values())


def test_an_upload_announced_over_the_limit_is_refused_at_its_start(rig):
    size = 1_000_001
    transfer = _start(rig, size)
    assert transfer not in rig.states  # refused before a single part was kept
    for index in range(-(-size // PART)):  # the browser sends every part all the same
        _part(rig, transfer, index, b"x" * min(PART, size - index * PART))
        assert _held(rig) == 0
    assert rig.told.wait(5)
    assert rig.uploads == [] and rig.button.value.content == b""
    [(who, name, why)] = rig.refusals
    assert who is rig.client and name == "big.stl"
    assert why == (
        "big.stl is 1,000,001 bytes: over the limit of 1,000,000 bytes "
        "(bytes per model file; CHAINFOLD_MAX_MODEL_BYTES changes it)"
    )
    # The browser's "Uploading" notification goes and its button is enabled again
    # (an acknowledgement of every announced byte).
    removed, ack = rig.connection.sent
    assert isinstance(removed, _messages.RemoveNotificationMessage)
    assert removed.uuid == f"upload-{transfer}"  # the id viser's client gives it
    assert isinstance(ack, _messages.FileTransferPartAck)
    assert (ack.transfer_uuid, ack.transferred_bytes, ack.total_bytes) == (transfer, size, size)
    assert ack.source_component_uuid == rig.button._impl.uuid


def test_a_client_sending_more_than_it_announced_is_cut_off(rig):
    transfer = _start(rig, 1000, parts=10)  # announces 1,000 bytes, sends 512 KB parts
    _part(rig, transfer, 0, b"x" * PART)
    assert transfer in rig.states and _held(rig) == PART  # 524,288: under the limit
    _part(rig, transfer, 1, b"x" * PART)
    assert transfer not in rig.states and _held(rig) == 0  # 1,048,576: over, dropped
    for index in range(2, 10):
        _part(rig, transfer, index, b"x" * PART)
    assert _held(rig) == 0
    assert rig.told.wait(5)
    [(_, _, why)] = rig.refusals
    assert why.startswith("big.stl sent 1,048,576 bytes: over the limit of 1,000,000 bytes")
    assert rig.uploads == []
    # viser broadcast an acknowledgement per part; a browser connecting later must not
    # replay them (it would show "Uploading undefined").
    buffer = rig.server._websock_server.get_message_buffer()

    def acks():
        return [
            m
            for m in list(buffer.message_from_id.values())
            if isinstance(m, _messages.FileTransferPartAck) and m.transfer_uuid == transfer
        ]

    assert acks()
    for _ in range(60):
        if not acks():
            break
        threading.Event().wait(0.1)
    assert not acks()


def test_an_upload_at_the_limit_arrives_whole(rig):
    size = 1_000_000
    transfer = _start(rig, size)
    content = bytes(range(256)) * (size // 256) + b"y" * (size % 256)
    for index in range(-(-size // PART)):
        _part(rig, transfer, index, content[index * PART : (index + 1) * PART])
    for _ in range(50):  # on_upload runs in viser's thread pool
        if rig.uploads:
            break
        threading.Event().wait(0.1)
    assert [u.content for u in rig.uploads] == [content]
    assert rig.refusals == [] and rig.connection.sent == []


def test_an_empty_file_is_not_refused(rig):
    transfer = _start(rig, 0)
    assert transfer not in rig.states  # viser finished it at once
    assert rig.refusals == [] and rig.connection.sent == []


def test_the_limit_is_read_when_the_upload_starts(rig, monkeypatch):
    monkeypatch.setenv(MODEL_BYTES.env, "2000000")
    transfer = _start(rig, 1_500_000)
    assert transfer in rig.states  # under the new limit: viser keeps receiving it
    rig.states.pop(transfer)


def test_other_buttons_are_left_alone(rig):
    other = rig.server.gui.add_upload_button("Other")
    try:
        transfer = str(uuid.uuid4())
        _send(
            rig.server,
            _messages.FileTransferStartUpload(
                source_component_uuid=other._impl.uuid,
                transfer_uuid=transfer,
                filename="big.bin",
                mime_type="",
                part_count=3,
                size_bytes=1_500_000,
            ),
        )
        assert transfer in rig.states
        rig.states.pop(transfer)
    finally:
        other.remove()


def test_a_viser_without_those_internals_is_not_hooked():
    server = SimpleNamespace(gui=SimpleNamespace())  # no upload states, no message interface
    button = SimpleNamespace(_impl=SimpleNamespace(uuid="u"))
    limits = UploadLimits(server)
    assert limits.add(button, MODEL_BYTES, lambda *a: None) is False
    assert limits.add(SimpleNamespace(), MODEL_BYTES, lambda *a: None) is False


def test_the_tooltip_words_the_limit(monkeypatch):
    monkeypatch.setenv(MODEL_BYTES.env, "200e6")
    assert at_most(MODEL_BYTES) == "at most 200 MB"
    monkeypatch.setenv(MODEL_BYTES.env, "nan")  # set wrongly: said when a file comes
    assert at_most(MODEL_BYTES) == ""


def test_a_transfer_state_of_another_shape_is_left_to_viser(rig):
    transfer = str(uuid.uuid4())
    rig.states[transfer] = ["not", "a", "dict"]  # what another viser might keep
    button = rig.button._impl.uuid
    limits = UploadLimits(rig.server)
    assert limits.add(rig.button, MODEL_BYTES, lambda *a: rig.refusals.append(a))
    part = SimpleNamespace(source_component_uuid=button, transfer_uuid=transfer)
    limits._part(CLIENT, part)  # no error into viser's message loop, nothing refused
    assert rig.states[transfer] == ["not", "a", "dict"] and rig.refusals == []
    rig.states.pop(transfer)
