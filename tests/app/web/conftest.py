"""Fixtures of the app's headless tests."""

from __future__ import annotations

import pytest
import viser


@pytest.fixture(scope="module")
def server():
    """A real viser server on a free port (no browser), one per test module."""
    server = viser.ViserServer(port=0, verbose=False)
    yield server
    server.stop()
