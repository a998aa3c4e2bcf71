"""Browsers uploading files to a ``chainfold serve`` at once, without a browser: each is a
websocket client speaking viser's protocol as its web client does (a camera report, which
makes it a client the server knows; then the upload's start message and its 512 KB parts),
waiting for the server's last acknowledgement. ``upload_many(url, path, n)`` runs ``n`` in
parallel; ``shows(url, text)`` tells whether a new client is sent ``text`` with the GUI
state (``"(uploaded: NAME)"`` once a model is loaded). And the server's memory and CPU as
/proc tells them (``rss_mb``, ``wait_quiet``: the server and every process under it, its
reader children included, idle for two seconds)."""

from __future__ import annotations

import asyncio
import concurrent.futures
import os
import time
import uuid
from pathlib import Path

PART = 512 * 1024


def _decode(raw: bytes):
    """A server message batch: (decompressed msgpack size, compressed size, zstd msgpack...)."""
    import msgspec
    import zstandard

    size, packed = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[16 : 16 + packed], max_output_size=size)
    return inner, msgspec.msgpack.decode(inner)


def _uuid_of(obj, label: str):
    """The uuid of the GUI element labelled ``label`` in a decoded batch."""
    if isinstance(obj, dict):
        props = obj.get("props")
        if "uuid" in obj and isinstance(props, dict) and props.get("label") == label:
            return obj["uuid"]
        obj = list(obj.values())
    if isinstance(obj, list | tuple):
        for value in obj:
            found = _uuid_of(value, label)
            if found:
                return found
    return None


def _connect(url: str):
    import viser
    import websockets

    return websockets.connect(
        url.replace("http", "ws", 1),
        subprotocols=[f"viser-v{viser.__version__}"],
        max_size=None,
    )


async def upload(url: str, path, button: str = "Upload model", timeout_s: float = 60.0) -> bool:
    """Upload the file ``path`` through ``button`` as one browser; True once the server has
    acknowledged every byte (or refused the file while it arrived), False when no last
    acknowledgement came within ``timeout_s`` (the server drops them from its replay
    buffer after 2 s, shared_fields.forget_upload_acks, and a busy server's client may lag
    further behind)."""
    import msgspec
    from viser import _messages as m

    data = Path(path).read_bytes()
    async with _connect(url) as ws:
        target = None
        while target is None:
            target = _uuid_of(_decode(await asyncio.wait_for(ws.recv(), 60))[1], button)

        async def send(message) -> None:
            await ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

        await send(
            m.ViewerCameraMessage(
                wxyz=(1.0, 0.0, 0.0, 0.0),
                position=(0.0, -2000.0, 500.0),
                fov=1.0,
                near=0.01,
                far=1e5,
                image_height=900,
                image_width=1400,
                look_at=(0.0, 0.0, 500.0),
                up_direction=(0.0, 0.0, 1.0),
            )
        )
        await asyncio.sleep(0.5)  # the server registers the client
        transfer = str(uuid.uuid4())
        parts = [data[i : i + PART] for i in range(0, len(data), PART)] or [b""]
        await send(
            m.FileTransferStartUpload(
                source_component_uuid=target,
                transfer_uuid=transfer,
                filename=os.path.basename(str(path)),
                mime_type="",
                part_count=len(parts),
                size_bytes=len(data),
            )
        )
        for index, part in enumerate(parts):
            await send(
                m.FileTransferPart(
                    source_component_uuid=target,
                    transfer_uuid=transfer,
                    part_index=index,
                    content=part,
                )
            )
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                raw = await asyncio.wait_for(ws.recv(), max(deadline - time.monotonic(), 0.1))
            except TimeoutError:  # the ack may have left the buffer before this client lagged in
                return False
            batch = _decode(raw)[1]
            for message in batch.get("messages", ()):
                if (
                    message.get("type") == "FileTransferPartAck"
                    and message.get("transfer_uuid") == transfer
                    and message.get("transferred_bytes") == message.get("total_bytes")
                ):
                    return True
    return False


def upload_many(url: str, path, count: int, button: str = "Upload model") -> list[bool]:
    """``count`` browsers uploading ``path`` at once."""

    async def every() -> list[bool]:
        return list(await asyncio.gather(*(upload(url, path, button) for _ in range(count))))

    return _run(every())


def shows(url: str, text: str, seconds: float = 20.0) -> bool:
    """Whether a new client's first messages (the GUI state) hold ``text``."""

    async def look() -> bool:
        async with _connect(url) as ws:
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                try:
                    raw = await asyncio.wait_for(ws.recv(), 2)
                except TimeoutError:
                    return False
                if text.encode() in _decode(raw)[0]:
                    return True
        return False

    return _run(look())


def rss_mb(pid: int) -> tuple[float, float]:
    """(VmRSS, VmHWM) of process ``pid`` in MB: resident now, and its peak."""
    fields = {}
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                fields[key] = int(value.split()[0]) / 1024
    return fields["VmRSS"], fields["VmHWM"]


def reset_peak(pid: int) -> None:
    """VmHWM := VmRSS (Linux >= 4.0), so that a peak measured next is the run's own."""
    with open(f"/proc/{pid}/clear_refs", "w") as refs:
        refs.write("5")


def _family_cpu_s(pid: int) -> float:
    """CPU seconds of ``pid`` and every process under it (children's reaped time included)."""
    stats = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    fields = stat.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            stats[int(entry)] = (int(fields[1]), sum(int(f) for f in fields[11:15]))
    family, grew = {pid}, True
    while grew:
        grew = False
        for child, (parent, _) in stats.items():
            if parent in family and child not in family:
                family.add(child)
                grew = True
    return sum(stats[p][1] for p in family if p in stats) / os.sysconf("SC_CLK_TCK")


def wait_quiet(pid: int, timeout_s: float = 600.0) -> None:
    """Until the server and its children used under 5 % of a core for two seconds running."""
    quiet, deadline = 0, time.monotonic() + timeout_s
    while quiet < 2:
        if time.monotonic() > deadline:
            raise TimeoutError(f"the server was still busy after {timeout_s:.0f} s")
        before = _family_cpu_s(pid)
        time.sleep(1.0)
        quiet = quiet + 1 if _family_cpu_s(pid) - before < 0.05 else 0


def _run(coroutine):
    """Run ``coroutine`` to its end on an event loop of its own thread: a browser test
    before it in the same worker (Playwright's sync API) may leave this thread's loop
    marked running, where ``asyncio.run`` refuses to start."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coroutine).result()
