"""``chainfold serve [MESH]``: the web app in the browser (viser).

Prints the URL it serves on the first line of stdout (a free port is taken when
the asked one is busy), then runs until interrupted. Without MESH it opens on a
bundled example.
"""

from __future__ import annotations

import select
import signal
import socket
import sys

from chainfold.planner.plan_model import DisplaySettings

#: The longest the server waits between two looks for a pending signal (s).
WAKE_S = 1.0


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "serve",
        help="design, preview and fold a display in the browser",
        description="Start the chainfold web app; its URL is printed on the first line.",
    )
    parser.add_argument(
        "mesh", nargs="?", metavar="MESH", help="model file to open (STL, OBJ, ...)"
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (127.0.0.1)")
    parser.add_argument("--port", type=int, default=8080, help="port; the next free one if taken")
    parser.add_argument("--chains", type=int, default=None, help="number of chains (24)")
    parser.set_defaults(run=run)


def _initial_model(mesh: str | None):
    from chainfold.planner.files.models import example_names, read_example, read_model_file

    if mesh is not None:
        return read_model_file(mesh)
    names = example_names()
    return read_example(names[0]) if names else None


def run(args) -> int:
    from chainfold.app.web.app import WebApp

    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port must be 0..65535, got {args.port}")
    model = _initial_model(args.mesh)
    settings = DisplaySettings() if args.chains is None else DisplaySettings(chains=args.chains)
    app = WebApp(host=args.host, port=args.port, model=model, settings=settings)
    print(app.url, flush=True)
    name = model.name if model else "no model (no bundled example found)"
    print(f"chainfold: serving {name}; press Ctrl+C to stop", file=sys.stderr, flush=True)
    try:
        _until_signalled()
    finally:
        app.stop()


def _until_signalled() -> None:
    """Block until a signal handler raises (Ctrl+C, SIGTERM: app/cli.py), however busy.

    The kernel hands a process's signal to any of its threads; Python runs the handler
    in the main thread, but only once that thread runs again, and one asleep in
    ``time.sleep(3600)`` slept on for the hour when the server's threads took SIGTERM.
    A signal taken by any thread writes a byte to the wakeup fd this thread waits on, so
    it wakes at once. WAKE_S is a safety net: a byte the full (non-blocking) socket
    dropped would leave the handler to the next timeout."""
    receive, send = socket.socketpair()
    with receive, send:
        receive.setblocking(False)
        send.setblocking(False)
        previous = signal.set_wakeup_fd(send.fileno(), warn_on_full_buffer=False)
        try:
            while True:
                if select.select([receive], [], [], WAKE_S)[0]:
                    receive.recv(4096)
        finally:
            signal.set_wakeup_fd(previous)
