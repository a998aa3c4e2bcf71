"""Byte ports the virtual controller serves on: a file descriptor (pty) or a queue pair."""

from __future__ import annotations

import contextlib
import os
import queue
import select
import signal
import termios
import threading
import time
import tty
from collections.abc import Iterator
from dataclasses import dataclass

__all__ = ["FdPort", "QueuePort", "RawPty", "raw_pty_until_signal"]


class FdPort:
    """A readable and writable file descriptor, e.g. the master side of a pty.

    On a pty master, the host side closing (no process holds the slave open) shows as
    POLLHUP and EIO: ``read`` then waits out its timeout and returns b'', writes are
    dropped, and ``hangup()`` is True once; a new host opening the slave resumes it.
    """

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self._poll = select.poll()
        self._poll.register(fd, select.POLLIN)
        self._connected = True
        self._hung_up = False

    def read(self, timeout: float) -> bytes:
        start = time.monotonic()
        events = self._poll.poll(max(timeout, 0.0) * 1000.0)
        if not events:
            self._connected = True  # a pty master with a slave open polls quiet
            return b""
        mask = events[0][1]
        data = b""
        if mask & select.POLLIN:
            try:
                data = os.read(self.fd, 4096)
            except OSError:
                mask |= select.POLLHUP  # EIO: no one holds the other side
        if data:
            self._connected = True
            return data
        if mask & (select.POLLHUP | select.POLLERR):
            if self._connected:
                self._connected, self._hung_up = False, True
            time.sleep(max(0.0, timeout - (time.monotonic() - start)))  # callers pace on it
        return b""

    def hangup(self) -> bool:
        """True once after the host side closed."""
        hung_up, self._hung_up = self._hung_up, False
        return hung_up

    def write(self, data: bytes) -> None:
        if not self._connected:
            return  # nobody to hear it; a later host must not read it
        view = memoryview(data)
        while view:
            try:
                written = os.write(self.fd, view)
            except BlockingIOError:
                select.select([], [self.fd], [], 0.05)
                continue
            except OSError:
                return
            view = view[written:]


class QueuePort:
    """The device side of an in-process link: bytes in from one queue, out to another."""

    def __init__(self, incoming: queue.Queue, outgoing: queue.Queue) -> None:
        self.incoming = incoming
        self.outgoing = outgoing

    def read(self, timeout: float) -> bytes:
        if timeout <= 0 and not self.incoming.qsize():
            return b""  # nothing waiting: no exception raised and caught for it
        chunks = []
        try:
            chunks.append(
                self.incoming.get(timeout=timeout) if timeout > 0 else self.incoming.get_nowait()
            )
            while True:
                chunks.append(self.incoming.get_nowait())
        except queue.Empty:
            pass
        return b"".join(c for c in chunks if c)

    def write(self, data: bytes) -> None:
        if data:
            self.outgoing.put(bytes(data))


@dataclass(frozen=True)
class RawPty:
    """An open raw pty: ``master`` fd (the simulator's end), ``path`` (the host's end) and
    ``stop``, set by SIGTERM or SIGINT."""

    master: int
    path: str
    stop: threading.Event


@contextlib.contextmanager
def raw_pty_until_signal() -> Iterator[RawPty]:
    """A raw pty (no echo, no newline translation: a host opens its path like any serial
    port) whose ``stop`` SIGTERM and SIGINT set; the master closed and the signal handlers
    restored afterwards. Every pty server of the virtual chain runs inside one. The
    server keeps no slave open, so a host closing its side shows as a hang-up
    (``FdPort.hangup``)."""
    master, slave = os.openpty()
    tty.setraw(slave, termios.TCSANOW)  # the settings stay with the pty while the master is open
    path = os.ttyname(slave)
    os.close(slave)
    stop = threading.Event()
    previous = {
        sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGTERM, signal.SIGINT)
    }
    try:
        yield RawPty(master, path, stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        os.close(master)
