"""The virtual chain's state file (hardware/sim/state.py): what a reader sees of it.

Hand-worked: the file reads back as the snapshot written, an unchanged snapshot leaves the
file alone, a changed one replaces it whole (a new inode: renamed into place), a reader
racing a stream of writes never sees half a file, and a file that cannot be written is
one InputError naming it, with no temporary file left behind; a link is followed and an
existing file keeps its permissions.
"""

from __future__ import annotations

import json
import threading

import pytest

from chainfold.hardware.sim.state import StateFileWriter, read_state
from chainfold.planner.errors import InputError


def _snapshot(time_ms: float, particles: int = 160) -> dict:
    return {
        "protocol": 3,
        "chains": [
            {
                "roms": [f"3a{k:012x}00" for k in range(particles + 1)],
                "particles": ["S"] * particles,
                "heat_peak": [0.125] * particles,
            }
        ],
        "motor": "off",
        "bus": "data",
        "sim_time_ms": time_ms,
        "encoder": 0,
        "silent": False,
    }


def test_the_file_reads_back_as_written_and_an_unchanged_snapshot_is_not_rewritten(tmp_path):
    path = tmp_path / "state.json"
    write = StateFileWriter(path)
    write(_snapshot(1.5))
    assert read_state(path) == _snapshot(1.5)
    first = path.stat()
    write(_snapshot(1.5))
    assert path.stat().st_ino == first.st_ino and path.stat().st_mtime_ns == first.st_mtime_ns
    write(_snapshot(2.5))
    assert path.stat().st_ino != first.st_ino  # a new file renamed into place
    assert read_state(path)["sim_time_ms"] == 2.5
    assert [p.name for p in tmp_path.iterdir()] == ["state.json"]  # no temporary left


def test_a_reader_racing_the_writes_never_sees_half_a_file(tmp_path):
    path = tmp_path / "state.json"
    write = StateFileWriter(path)
    write(_snapshot(0.0))
    done, seen, torn = threading.Event(), [], []

    def read() -> None:
        while not done.is_set():
            text = path.read_text(encoding="utf-8")
            try:
                seen.append(json.loads(text)["sim_time_ms"])
            except json.JSONDecodeError:
                torn.append(text[-40:])

    reader = threading.Thread(target=read)
    reader.start()
    try:
        for k in range(1, 2001):
            write(_snapshot(float(k)))
    finally:
        done.set()
        reader.join()
    assert not torn, torn[:3]
    assert len(seen) > 10 and seen == sorted(seen)  # whole files, in the order written


def test_a_file_that_cannot_be_written_is_one_input_error_and_leaves_nothing(tmp_path):
    folder = tmp_path / "gone"
    with pytest.raises(InputError, match=r"^.*gone/state\.json: cannot write: ") as error:
        StateFileWriter(folder / "state.json")(_snapshot(0.0))
    assert "\n" not in str(error.value)
    directory = tmp_path / "a-directory"
    directory.mkdir()
    with pytest.raises(InputError, match="a-directory: cannot write: "):
        StateFileWriter(directory)(_snapshot(0.0))
    assert [p.name for p in tmp_path.iterdir()] == ["a-directory"]
    assert list(directory.iterdir()) == []


def test_a_link_is_followed_and_an_existing_file_keeps_its_permissions(tmp_path):
    """As plumbing.write_text writes a user's output (docs/limits.md "Files")."""
    target = tmp_path / "truth.json"
    target.write_text("{}")
    target.chmod(0o600)
    link = tmp_path / "state.json"
    link.symlink_to(target.name)
    write = StateFileWriter(link)
    write(_snapshot(1.0))
    write(_snapshot(2.0))
    assert link.is_symlink() and read_state(link)["sim_time_ms"] == 2.0
    assert (target.stat().st_mode & 0o777) == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.json", "truth.json"]
