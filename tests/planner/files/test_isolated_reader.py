"""Model readers run in a child process: a crash, a memory bomb or a hang of the reader is
one line naming the file and the limit, and the caller goes on (planner/files/isolated.py)."""

from __future__ import annotations

import ctypes
import os
import signal
import tempfile
import threading
import time
from pathlib import Path

import pytest

from chainfold.assets import bundled_path
from chainfold.planner.errors import InputError
from chainfold.planner.files import isolated, load_mesh, meshes
from chainfold.planner.files.isolated import load_mesh_isolated

BUILDING = bundled_path("examples", "building")


def test_the_child_reads_what_the_reader_reads():
    here, there = load_mesh(BUILDING), load_mesh_isolated(BUILDING)
    assert there.sha256 == here.sha256 and there.name == "building.stl"
    assert (there.mesh.faces == here.mesh.faces).all()
    assert (there.mesh.vertices == here.mesh.vertices).all()
    assert there.unit_scale == here.unit_scale and there.default_up == here.default_up


def test_bytes_and_options_reach_the_reader():
    loaded = load_mesh_isolated(b"v 0 0 0\nv 10 0 0\nv 0 0 10\nf 1 2 3\n", name="t.obj", units="cm")
    assert len(loaded.mesh.faces) == 1 and loaded.unit_scale == 10.0


def test_a_bad_file_is_the_reader_s_own_line():
    with pytest.raises(InputError, match="t.stl"):
        load_mesh_isolated(b"solid nothing here", name="t.stl")


def _crash(*args, **kwargs):
    ctypes.string_at(0)  # a segmentation fault, as the IFC library gave on a cyclic placement


def test_a_reader_that_crashes_is_one_line_and_the_caller_goes_on(monkeypatch):
    monkeypatch.setattr(meshes, "_read_binary_stl", _crash)
    with pytest.raises(InputError, match=r"building.stl: the model reader crashed \(SIGSEGV\)"):
        load_mesh_isolated(BUILDING, start_method="fork")
    monkeypatch.undo()
    assert len(load_mesh_isolated(BUILDING).mesh.faces) == 236
    # the arrays' file in memory is gone after a crash and after a load alike
    assert not list(Path(isolated._memory_dir() or tempfile.gettempdir()).glob("chainfold-mesh-*"))


def _bomb(*args, **kwargs):
    return bytearray(10**12)  # what an expansion bomb asks for


def test_a_memory_bomb_is_refused_at_the_memory_limit(monkeypatch):
    monkeypatch.setattr(meshes, "_read_binary_stl", _bomb)
    monkeypatch.setenv("CHAINFOLD_MAX_LOAD_MEMORY", "1e9")
    with pytest.raises(InputError, match="more than the memory limit of 1 GB.*LOAD_MEMORY"):
        load_mesh_isolated(BUILDING, start_method="fork")


def _hang(*args, **kwargs):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # as the IFC library does
    while True:
        time.sleep(1)


def test_a_reader_past_its_time_is_killed(monkeypatch):
    monkeypatch.setattr(meshes, "_read_binary_stl", _hang)
    monkeypatch.setenv("CHAINFOLD_MAX_LOAD_SECONDS", "1")
    before = set(_children())  # the suite's own (a fork server, a browser) stay
    start = time.monotonic()
    with pytest.raises(InputError, match="more than the limit of 1 s.*LOAD_SECONDS"):
        load_mesh_isolated(BUILDING, start_method="fork")
    assert time.monotonic() - start < 3
    # the reader that ignored SIGTERM is gone: no new child of ours still runs
    assert not [c for c in set(_children()) - before if _state(c) not in ("Z", "X")]


def _children() -> list[str]:
    return [p for p in os.listdir("/proc") if p.isdigit() and _parent(p) == os.getpid()]


def _parent(pid: str) -> int:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return int(stat.read().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return -1


def _state(pid: str) -> str:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "X"


def test_a_threaded_caller_reads_through_the_fork_server():
    """The app's server runs threads; forking it is unsafe, so a fork server is used."""
    stop = threading.Event()
    helper = threading.Thread(target=stop.wait)
    helper.start()
    try:
        loaded = load_mesh_isolated(BUILDING)
        with pytest.raises(InputError, match="t.stl"):
            load_mesh_isolated(b"solid nothing here", name="t.stl")
    finally:
        stop.set()
        helper.join()
    assert len(loaded.mesh.faces) == 236


def test_a_fork_that_fails_is_an_os_error_the_cli_reports_in_one_line(monkeypatch):
    """No AssertionError from joining a child that never started (that was a traceback)."""
    import multiprocessing.process

    def no_fork(self):
        raise OSError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(multiprocessing.process.BaseProcess, "start", no_fork)
    with pytest.raises(OSError, match="Resource temporarily unavailable"):
        load_mesh_isolated(BUILDING, start_method="fork")
    assert not list(Path(isolated._memory_dir() or tempfile.gettempdir()).glob("chainfold-mesh-*"))
