"""Settings for the whole test suite: hypothesis profiles and the tiers' markers.

Every test is marked by what it needs, so that ``python3 dev.py test --quick`` can leave
out what is slow to start (README.md "More"):

- ``browser``: a real Chromium (the tests/app/browser folder, or a browser fixture);
- ``firmware``: the reference firmware built and run in simavr;
- ``owfs``: the OWFS 1-Wire stack (owserver);
- ``subprocess``: starts a program (the CLI, a virtual chain on a pty, a capped child);
- ``slow``: in-process tests of more than a few seconds: marked by hand, and every test of
  the real models (README.md "Testing"; its source names ``MESHES`` or calls
  ``real_mesh(``, support/meshes.py).

Markers are derived from the test's path, its fixtures and its own source, so a new test
is placed in its tier without a list to keep.

In parallel (pytest-xdist: ``python3 dev.py test`` starts one worker more than cores;
``--dist loadgroup`` in pyproject.toml) each test goes to whichever worker is free, except
that the tests of a module sharing a module- or class-scoped fixture (one server, one page
used in file order) stay together on one worker, and so do the tests of a session fixture
that builds something worth building once (``SHARED_BUILDS``): ``xdist_group`` markers,
set here.
Every worker has its own temporary folder, browser and servers on ports of their own.
The workers take the slowest tiers first (``HEAVY_FIRST``), so that no long test starts
last while the others have nothing left to do; a run in one process keeps file order.
"""

from __future__ import annotations

import inspect
import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# CI machines are shared and noisy: judge property tests by what they find, not by
# how long one example takes.
settings.register_profile("chainfold", deadline=None)
# The quick tier: the same properties, fewer examples.
settings.register_profile("quick", deadline=None, max_examples=10)
settings.load_profile(os.environ.get("CHAINFOLD_HYPOTHESIS", "chainfold"))

# The helpers shared by the test folders are imported as ``support.<module>`` (tests/support).
sys.path.insert(0, str(Path(__file__).parent))

#: Fixtures that bring up a browser.
BROWSER_FIXTURES = {"browser", "page", "server", "pages"}
#: Session fixtures that build something slow (seconds) and hand it to several modules'
#: tests: those tests run on one worker, which builds it once.
SHARED_BUILDS = ("house_ifc_path",)
#: Fixture scopes narrower than the session whose tests must share a worker.
SHARED_SCOPES = {"module", "class", "package"}
#: Under xdist, tests run in this order of their tiers (the rest last), each tier in file
#: order: the long ones (minutes of simulated localizing, simavr) are spread out first.
HEAVY_FIRST = ("slow", "firmware", "browser", "subprocess")
#: What a test's own source names when it reads the real models (support/meshes.py).
REAL_MODELS = ("MESHES", "real_mesh(")
#: What a test's own source calls when it starts another program.
SPAWNS = ("subprocess", "Popen", "virtual_chain(", "run_capped(", "device(", "sys.executable")


def _source(item: pytest.Item) -> str:
    """The test function's own source ('' when it has none, e.g. a doctest)."""
    try:
        return inspect.getsource(item.function)
    except (AttributeError, OSError, TypeError):
        return ""


def _xdist_group(item: pytest.Item) -> str | None:
    """The worker group of ``item`` (see the module docstring), or None to go anywhere."""
    for name in SHARED_BUILDS:
        if name in item.fixturenames:
            return name
    info = getattr(item, "_fixtureinfo", None)
    definitions = info.name2fixturedefs.values() if info is not None else ()
    if any(defs and defs[-1].scope in SHARED_SCOPES for defs in definitions):
        return item.nodeid.split("::", 1)[0]
    return None


def pytest_collection_modifyitems(config, items) -> None:
    for item in items:
        group = _xdist_group(item)
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))
        path = Path(str(item.fspath))
        params = getattr(getattr(item, "callspec", None), "params", {})
        if "browser" in path.parts or BROWSER_FIXTURES & set(item.fixturenames):
            item.add_marker(pytest.mark.browser)
        firmware = "firmware" in path.name or "parity" in path.name
        if firmware or params.get("controller") == "firmware":
            item.add_marker(pytest.mark.firmware)
        if "owfs" in path.name:
            item.add_marker(pytest.mark.owfs)
        source = _source(item)
        if any(token in source for token in SPAWNS):
            item.add_marker(pytest.mark.subprocess)
        if any(token in source for token in REAL_MODELS):
            item.add_marker(pytest.mark.slow)
    if hasattr(config, "workerinput"):  # an xdist worker: every worker sorts alike
        _heavy_first(items)


def _heavy_first(items: list[pytest.Item]) -> None:
    """Sort ``items`` in place by HEAVY_FIRST (stable); the tests of one xdist group keep
    together, in file order, at the place of their heaviest test."""

    def tier(item: pytest.Item) -> int:
        marks = {mark.name for mark in item.iter_markers()}
        return next((k for k, name in enumerate(HEAVY_FIRST) if name in marks), len(HEAVY_FIRST))

    groups: dict[str, int] = {}
    for item in items:
        mark = item.get_closest_marker("xdist_group")
        if mark is not None:
            groups[mark.args[0]] = min(groups.get(mark.args[0], len(HEAVY_FIRST)), tier(item))

    def key(item: pytest.Item) -> int:
        mark = item.get_closest_marker("xdist_group")
        return groups[mark.args[0]] if mark is not None else tier(item)

    items.sort(key=key)
