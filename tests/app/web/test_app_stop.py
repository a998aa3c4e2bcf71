"""Stopping the web app in-process (``WebApp.stop``) while a browser's idle spare connection
is open: Chromium keeps one to a server it visited, and viser's own stop waits on it (1 s
and 5 s joins). The app's stop returns within a second or two all the same, its port is
closed by then, and the process's stdout is its own again (viser's stop is run with stdout
on stderr, and that thread may outlive the call)."""

from __future__ import annotations

import socket
import sys
import time

from chainfold.app.web.app import SERVER_STOP_S, WebApp
from chainfold.planner.plan_model import DisplaySettings


def test_stop_returns_with_the_port_closed_and_stdout_as_it_was():
    stdout = sys.stdout
    app = WebApp(port=0, settings=DisplaySettings(chains=2, particles_per_chain=20, height=60.0))
    assert app.wait_idle(60)
    port = app.server.get_port()
    with socket.create_connection(("127.0.0.1", port)):  # idle: no request sent
        time.sleep(0.2)
        started = time.monotonic()
        app.stop()
        took = time.monotonic() - started
        assert took < SERVER_STOP_S + 2.0, took  # 6 s when viser's stop was waited for
        assert sys.stdout is stdout
        refused = False
        try:
            socket.create_connection(("127.0.0.1", port), timeout=2).close()
        except ConnectionRefusedError:
            refused = True
        assert refused, "the app's port still takes connections after stop"
