"""The suite's own plumbing: which worker group a test joins under pytest-xdist, the order
the workers take the tiers in (tests/conftest.py), and the worker count of dev.py test."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


tiers = _load("tiers_conftest", ROOT / "tests" / "conftest.py")
dev = _load("tiers_dev", ROOT / "dev.py")


class Item:
    """What the two functions read of a pytest item: node id, fixtures and their scopes,
    markers."""

    def __init__(self, nodeid: str, marks=(), fixtures: dict[str, str] | None = None):
        self.nodeid = nodeid
        self.fixturenames = list(fixtures or {})
        defs = {name: [SimpleNamespace(scope=scope)] for name, scope in (fixtures or {}).items()}
        self._fixtureinfo = SimpleNamespace(name2fixturedefs=defs)
        self.marks = [getattr(pytest.mark, m) for m in marks]

    def add_marker(self, mark) -> None:
        self.marks.append(mark)

    def iter_markers(self):
        return (m.mark for m in self.marks)

    def get_closest_marker(self, name):
        return next((m for m in self.iter_markers() if m.name == name), None)


def test_a_module_fixture_keeps_its_module_on_one_worker_and_a_shared_build_its_users():
    assert tiers._xdist_group(Item("tests/a.py::t", fixtures={"tmp_path": "function"})) is None
    module = Item("tests/app/web/test_b.py::t[1]", fixtures={"server": "module"})
    assert tiers._xdist_group(module) == "tests/app/web/test_b.py"
    both = Item("tests/c.py::t", fixtures={"house_ifc_path": "session", "app": "module"})
    assert tiers._xdist_group(both) == "house_ifc_path"
    # a session fixture of each worker's own (the browser) groups nothing
    assert tiers._xdist_group(Item("tests/d.py::t", fixtures={"browser": "session"})) is None


def test_workers_take_the_slow_tiers_first_and_a_group_stays_together_in_file_order():
    group = pytest.mark.xdist_group("tests/m.py")
    items = [
        Item("plain1"),
        Item("m1"),
        # the program-starting tier, by place: its name written here would put this test in it
        Item("sub", [tiers.HEAVY_FIRST[-1]]),
        Item("m2", ["firmware"]),
        Item("browser", ["browser"]),
        Item("slow", ["slow", "browser"]),
        Item("plain2"),
    ]
    for item in items[1], items[3]:
        item.add_marker(group)
    tiers._heavy_first(items)
    assert [i.nodeid for i in items] == ["slow", "m1", "m2", "browser", "sub", "plain1", "plain2"]


SPARE = ["-n", str(os.cpu_count() + 1)]


@pytest.mark.parametrize(
    ("options", "added"),
    [
        ([], SPARE),
        (["-m", "browser"], SPARE),
        (["-n", "0"], []),
        (["-n2"], []),
        (["--numprocesses=3"], []),
    ],
)
def test_dev_py_test_runs_one_worker_more_than_cores_unless_told_otherwise(options, added):
    assert dev.workers(options) == added
    quick = dev.workers(options, quick=True)
    assert quick == ([] if not added else ["-n", str(os.cpu_count())])
