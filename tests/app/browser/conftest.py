"""Real-browser tests of the web app: Playwright driving Debian's Chromium (/usr/bin/chromium).

Never ``playwright install``: the tests use the system Chromium and are skipped,
with the way to get it, when it is missing. Each test starts its own
``chainfold serve`` on a free port (the URL is read from its first stdout line)
and opens it in a fresh page of one shared, headless browser. In parallel runs
(pytest-xdist) every worker has its own browser with its own profile folder, and no
server has a fixed port, so workers never meet. How a test waits: tests/app/browser/helpers.py.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support.meshes import real_mesh

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1400, "height": 900}

if not CHROMIUM.exists():
    pytest.skip(
        "browser tests need Debian's Chromium at /usr/bin/chromium: install it with "
        "'sudo apt-get install chromium' (python3 dev.py test does this when run as root)",
        allow_module_level=True,
    )
sync_api = pytest.importorskip("playwright.sync_api", reason="pip install -e '.[test]'")


class Server:
    """A running ``chainfold serve`` subprocess."""

    def __init__(self, *args: str, timeout: float = 60.0, env: dict | None = None) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED="1", **(env or {}))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "chainfold.app", "serve", "--port", "0", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
        )
        self.first_line = self._read_first_line(timeout)
        self.url = self.first_line.strip()

    def _read_first_line(self, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.process.stdout], [], [], 0.2)
            if ready:
                line = self.process.stdout.readline().decode()
                if line:
                    return line
            if self.process.poll() is not None:
                break
        self.stop()
        err = self.process.stderr.read().decode()[-2000:]
        raise RuntimeError(f"chainfold serve did not print its URL: {err}")

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


#: The profile's preferences: no network prediction. Chromium otherwise opens a spare
#: connection to the server ahead of need and leaves it idle; the server's websocket
#: library then waits for that connection's handshake when it stops, and viser gives up
#: only after 6 s (1 + 5 s of joins): 6 s of every test's teardown, for nothing.
PREFERENCES = {"net": {"network_prediction_options": 2}}  # 2: never


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    profile = tmp_path_factory.mktemp("chromium-profile")
    (profile / "Default").mkdir()
    (profile / "Default" / "Preferences").write_text(json.dumps(PREFERENCES))
    with sync_api.sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            user_data_dir=str(profile),
            executable_path=str(CHROMIUM),
            headless=True,
            args=CHROMIUM_ARGS,
            viewport=VIEWPORT,
            accept_downloads=True,
        )
        yield context
        context.close()


@pytest.fixture
def server():
    servers: list[Server] = []

    def start(*args: str, env: dict | None = None) -> Server:
        """``chainfold serve ARGS``, with ``env`` added to its environment."""
        s = Server(*args, env=env)
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.stop()


@pytest.fixture
def mesh():
    """A real public model from $CHAINFOLD_MESHES, or a skip saying why it is absent."""

    return real_mesh


@pytest.fixture
def page(browser):
    page = browser.new_page()
    page.set_default_timeout(30_000)
    yield page
    page.close()
