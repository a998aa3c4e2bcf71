"""Outputs go where ``-o`` points, the way Unix tools write them (docs/limits.md "Files").

The rules of where a text goes hold for both writers: ``write_texts`` (a command's outputs)
and ``RewrittenFile`` (a file replaced again and again: the virtual chain's state file).
"""

from __future__ import annotations

import os
import stat
import threading

import pytest
from support.limits_helpers import run_capped

from chainfold.planner.errors import InputError
from chainfold.planner.files.plumbing import RewrittenFile, write_texts


@pytest.fixture(params=["write_texts", "RewrittenFile"])
def write(request):
    """write(path, text) by one of the two writers."""
    if request.param == "write_texts":
        return lambda path, text: write_texts([(path, text)])
    return lambda path, text: RewrittenFile(path).write(text)


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_a_new_file_gets_0666_less_the_umask(tmp_path, umask_022, write):
    write(tmp_path / "new.json", "{}")
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o644


def test_an_existing_file_keeps_its_permissions(tmp_path, umask_022, write):
    path = tmp_path / "old.json"
    path.write_text("old")
    os.chmod(path, 0o640)
    write(path, "new")
    assert path.read_text() == "new"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o640


def test_a_symbolic_link_is_followed_and_stays_a_link(tmp_path, write):
    target = tmp_path / "real" / "plan.json"
    target.parent.mkdir()
    target.write_text("old")
    link = tmp_path / "plan.json"
    link.symlink_to(target)
    write(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"


def test_a_dangling_link_creates_the_file_it_names(tmp_path, write):
    link = tmp_path / "out.json"
    link.symlink_to(tmp_path / "made.json")
    write(link, "new")
    assert link.is_symlink() and (tmp_path / "made.json").read_text() == "new"


def _fifo_with_reader(folder):
    """(a new FIFO, its reader thread (started), the list its text lands in)."""
    fifo = folder / "pipe"
    os.mkfifo(fifo)
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    return fifo, reader, got


def test_a_fifo_is_written_in_place(tmp_path, write):
    fifo, reader, got = _fifo_with_reader(tmp_path)
    write(fifo, "through the pipe")
    reader.join(timeout=10)
    assert got == ["through the pipe"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_device_is_written_in_place(write):
    """A terminal (a pty of the test's own, not a device the machine needs)."""
    master, slave = os.openpty()
    try:
        name = os.ttyname(slave)
        write(name, "to the terminal")
        assert stat.S_ISCHR(os.stat(name).st_mode)
        assert b"to the terminal" in os.read(master, 100)
    finally:
        os.close(master)
        os.close(slave)


def test_when_one_output_cannot_be_written_none_is(tmp_path):
    first = tmp_path / "first.json"
    first.write_text("kept")
    with pytest.raises(InputError, match="cannot write"):
        write_texts([(first, "new"), (tmp_path / "missing" / "second.svg", "new")])
    assert first.read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["first.json"]


def test_a_directory_is_refused_in_one_line(tmp_path):
    with pytest.raises(InputError, match="is a directory"):
        write_texts([(tmp_path, "x")])


def test_chainfold_plan_writes_into_a_fifo_and_through_a_link(tmp_path):
    fifo, reader, got = _fifo_with_reader(tmp_path)
    result = run_capped(["plan", "pyramid", "-o", fifo], seconds=60)
    reader.join(timeout=30)
    assert result.returncode == 0, result.stderr
    assert got and got[0].startswith("{") and stat.S_ISFIFO(os.stat(fifo).st_mode)
    target = tmp_path / "kept.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    assert run_capped(["plan", "pyramid", "-o", link], seconds=60).returncode == 0
    assert link.is_symlink() and target.read_text().startswith("{")
