"""The one serving loop of every virtual-chain server (the Python controller, the
firmware bridge, the DS2480B adapter): publish, turn until told to stop, finish."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

__all__ = ["Server", "serve_loop"]


class Server(Protocol):
    """A controller serving one port; its ``serve`` runs ``serve_loop``."""

    def serve(self, stop: Callable[[], bool]) -> None:
        """Serve until ``stop()``; motor and power off and the state final afterwards."""


def serve_loop(
    stop: Callable[[], bool],
    turn: Callable[[], bool | None],
    publish: Callable[[], None],
    finish: Callable[[], None],
) -> None:
    """The state published, then ``turn()`` (read the host, run, answer; False: the
    server ended) until ``stop()``, and ``finish()`` however it ends (motor and power
    off, the state final)."""
    publish()
    try:
        while not stop():
            if turn() is False:
                break
    finally:
        finish()
