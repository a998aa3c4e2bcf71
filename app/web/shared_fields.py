"""Keeping every browser's fields on the state the plan was made from (docs/app.md "Several
browsers").

The panels' GUI fields are shared by all clients. When two clients change one field at
once, viser sets the server's value to whichever update arrived last and echoes each
update to the *other* clients; a later ``handle.value = v`` with the value the server
already holds sends nothing, so a client whose echo came last keeps a different value.
``show`` therefore always sends the value to every client (late joiners included, through
viser's message buffer, where the newest update of a field replaces the older ones).

``keep_local``: a field whose keystrokes viser should not echo to the other clients (a
number field: its server commits the text and shows the result to everyone,
app/web/number_field.py), so two people typing at once do not type into each other's text.

``take_upload``: an upload button keeps its last file as its value; the panels take the
content and the button lets go of it, so a refused upload does not stay in memory.

``forget_upload_acks``: viser broadcasts an upload's progress acknowledgements to every
client and keeps them in that buffer, so every later client replays them and shows an
"Uploading undefined" notification for a transfer it never started. Once an upload is
done they are dropped from the buffer.

Both reach into viser's message plumbing (its private ``_impl`` and websocket interface);
this module and ``upload_limits`` (uploads refused while they arrive) are the places that do.
"""

from __future__ import annotations

import contextlib
import threading

import viser

__all__ = ["forget_upload_acks", "keep_local", "show", "take_upload"]

#: How long after an upload its acknowledgements stay buffered, so the uploading client
#: (whose connection may lag behind the buffer) still receives the last one.
ACK_GRACE_S = 2.0


def show(handle, value) -> None:
    """Set the shared field ``handle`` to ``value`` and send it to every client (a
    NumberField shows itself: number_field)."""
    from chainfold.app.web.number_field import NumberField  # (it imports this module)

    if isinstance(handle, NumberField):
        handle.show(value)
        return
    handle.value = value  # the server's state (no message when it already holds value)
    try:
        from viser._messages import GuiUpdateMessage

        impl = handle._impl
        impl.gui_api._websock_interface.queue_message(
            GuiUpdateMessage(impl.uuid, {"value": impl.value})
        )
    except (AttributeError, ImportError):  # another viser version: its own sync only
        pass


def keep_local(handle) -> None:
    """Stop viser from echoing ``handle``'s updates from one client to the others."""
    with contextlib.suppress(AttributeError):  # another viser: it echoes, as before
        handle._impl.sync_cb = None


def take_upload(handle) -> tuple[str, bytes]:
    """The (name, content) of an upload button's file, which the button then lets go of.

    viser keeps the last upload as the button's value for as long as the server runs; a
    refused 200 MB upload would stay in memory. The panel that handles it keeps what it
    needs (a loaded model keeps its bytes for projects).
    """
    file = handle.value
    name, content = file.name, file.content
    with contextlib.suppress(AttributeError, TypeError):  # another viser: it keeps the file
        handle._impl.value = type(file)(name=name, content=b"")
    return name, content


def forget_upload_acks(server: viser.ViserServer, delay_s: float = ACK_GRACE_S) -> None:
    """Drop finished uploads' acknowledgements from the buffer new clients replay."""

    def drop() -> None:
        try:
            from viser._messages import FileTransferPartAck

            buffer = server._websock_server.get_message_buffer()
            buffer.remove_from_buffer(lambda message: isinstance(message, FileTransferPartAck))
        except (AttributeError, ImportError):
            pass

    timer = threading.Timer(delay_s, drop)
    timer.daemon = True
    timer.start()
