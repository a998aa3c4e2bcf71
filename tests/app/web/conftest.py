"""Fixtures of the app's headless tests."""

from __future__ import annotations

import pytest
import viser

from chainfold.app.web.app import WebApp
from chainfold.planner.plan_model import DisplaySettings

#: The app's display when a module sets no ``APP_SETTINGS``: no model, so every chain's curve
#: is the straight wall line, planned in milliseconds.
SMALL = DisplaySettings(chains=2, particles_per_chain=8, height=30.0)


@pytest.fixture(scope="module")
def server():
    """A real viser server on a free port (no browser), one per test module."""
    server = viser.ViserServer(port=0, verbose=False)
    yield server
    server.stop()


@pytest.fixture(scope="module")
def app(request):
    """The web app without a model on its own viser server (a free port, no browser), idle
    after its first plan, one per test module: the module's ``APP_SETTINGS``, else SMALL."""
    app = WebApp(port=0, settings=getattr(request.module, "APP_SETTINGS", SMALL))
    assert app.wait_idle(60)
    yield app
    app.stop()
