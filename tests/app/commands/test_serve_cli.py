"""``chainfold serve``: URL on the first stdout line, a free port when the asked one is taken."""

import ctypes
import os
import platform
import select
import signal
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


def _ended(process) -> tuple[float, str]:
    """(seconds until ``process`` ended, its stderr), at most 30 s after a signal."""
    started = time.monotonic()
    _, err = process.communicate(timeout=30)
    return time.monotonic() - started, err.decode()


def _killed(process) -> None:
    """``process`` killed if it is still running (a failed test leaves no server)."""
    if process.poll() is None:
        process.kill()
        process.communicate()


#: Linux's tgkill(2): a signal to one thread of a process (the kernel's choice made here).
SYS_TGKILL = {"x86_64": 234, "aarch64": 131}.get(platform.machine())


@pytest.mark.skipif(
    not sys.platform.startswith("linux") or SYS_TGKILL is None, reason="tgkill is Linux's"
)
@pytest.mark.parametrize(
    ("signum", "status", "said"),
    [
        (signal.SIGTERM, 143, "chainfold: terminated"),
        (signal.SIGINT, 130, "chainfold: interrupted"),
    ],
)
def test_a_signal_taken_by_any_of_the_servers_threads_stops_it_at_once(signum, status, said):
    """The kernel gives a process's signal to any of its threads; here one of the app's
    own threads (not the main one) takes it, and the server still stops within seconds:
    its main thread slept on for an hour when another thread took the signal."""
    libc = ctypes.CDLL(None, use_errno=True)
    process = _serve("--port", "0", "--chains", "4")
    try:
        _first_line(process)
        time.sleep(1.0)  # every thread of the app started
        threads = sorted(int(t) for t in os.listdir(f"/proc/{process.pid}/task"))
        assert len(threads) >= 3, threads
        workers = [t for t in threads if t != process.pid]
        target = workers[len(workers) // 2]  # one of the app's threads, not the main one
        assert libc.syscall(SYS_TGKILL, process.pid, target, int(signum)) == 0, ctypes.get_errno()
        took, err = _ended(process)
    finally:
        _killed(process)
    assert process.returncode == status and said in err, err[-500:]
    assert took < 10.0, took  # app.stop's bounded joins; an hour before


def test_a_browser_s_idle_spare_connection_does_not_hold_the_stop():
    """Chromium keeps a spare connection open to a server it visited, idle (no request
    yet); viser's stop waited 6 s on it. The server stops within seconds (its port closed
    before the process ends: tests/app/web/test_app_stop.py)."""
    process = _serve("--port", "0", "--chains", "4")
    try:
        port = int(_first_line(process).strip().rsplit(":", 1)[1])
        with socket.create_connection(("127.0.0.1", port)):  # idle, as Chromium's spare
            time.sleep(0.5)
            process.terminate()
            took, err = _ended(process)
    finally:
        _killed(process)
    assert process.returncode == 143 and "chainfold: terminated" in err
    assert took < 4.0, took  # 6.1 s before (viser's 1 s + 5 s joins)
