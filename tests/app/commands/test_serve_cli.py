"""``chainfold serve``: URL on the first stdout line, a free port when the asked one is taken."""

import select
import socket
import subprocess
import sys
import time

import pytest


def _serve(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "chainfold.app", "serve", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def _first_line(process, timeout=60.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if select.select([process.stdout], [], [], 0.2)[0]:
            return process.stdout.readline().decode()
        if process.poll() is not None:
            break
    raise AssertionError(process.stderr.read().decode()[-1000:])


def test_url_is_the_first_line_and_a_taken_port_is_skipped():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        process = _serve("--port", str(port), "--chains", "4")
        try:
            line = _first_line(process).strip()
            assert line.startswith("http://127.0.0.1:")
            assert int(line.rsplit(":", 1)[1]) != port
        finally:
            process.terminate()
            _, err = process.communicate(timeout=60)  # seconds on a loaded machine
        # nothing of viser's before the URL on the terminal: its banner is not printed
        assert "╭" not in err.decode() and "Websocket" not in err.decode()


def test_a_missing_mesh_is_one_line_and_exit_2(tmp_path):
    process = _serve(str(tmp_path / "nope.stl"), "--port", "0")
    out, err = process.communicate(timeout=60)
    assert process.returncode == 2 and out == b""
    lines = err.decode().strip().splitlines()
    assert len(lines) == 1 and "nope.stl" in lines[0]


@pytest.mark.parametrize("port", ["-1", "70000"])
def test_a_bad_port_is_refused(port):
    process = _serve("--port", port)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 2 and "--port" in err.decode()
