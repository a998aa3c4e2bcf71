"""One device user at a time: the port lock, a read-only status, and fold on a folded display.

The concurrency cases run two ``chainfold device`` processes over a real pty served by
``chainfold virtual-chain``; every verdict on the device comes from its state file.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import time

import pytest
from support.hw_helpers import (
    CLI,
    device,
    profile_from_truth,
    read_state,
    virtual_chain,
    write_fold_plan,
)

from chainfold.hardware.driver.client import Controller
from chainfold.hardware.driver.port_lock import PortBusy, PortLock
from chainfold.hardware.driver.ports import virtual_chain_url
from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.errors import NotUnfolded, PortError

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs POSIX signals")


@pytest.fixture(autouse=True)
def lock_dir(tmp_path, monkeypatch):
    """Lock files of this test only (the child processes inherit the variable)."""
    folder = tmp_path / "locks"
    monkeypatch.setenv("CHAINFOLD_LOCK_DIR", str(folder))
    return folder


def _wait_for(predicate, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError("timed out waiting")


def _motor_running(state_file) -> bool:
    try:
        state = read_state(state_file)
    except (OSError, ValueError):
        return False
    return state["motor"] != "off" or state["bus"] == "power"


def test_status_during_a_fold_is_refused_naming_the_folding_process(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", ["RLLRS", "LLRRS"])
    # real time (speed 1): the fold's four runs take seconds, long enough to be interrupted;
    # the chains' true order given (no localization first: it would add seconds)
    with virtual_chain(tmp_path, "--chains", "2", "--particles", "5", "--speed", "1") as (
        pty,
        state_file,
    ):
        profile_from_truth(state_file, tmp_path / "device.json")
        command = f"device --port {pty} --device-profile device.json fold"  # in tmp_path
        folding = subprocess.Popen(
            [*CLI, *command.split(), str(plan)],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ, PYTHONUNBUFFERED="1"),
        )
        try:
            _wait_for(lambda: _motor_running(state_file))
            status = device(pty, "status")
            second_fold = device(pty, "fold", str(plan))
            out, err = folding.communicate(timeout=120)
        finally:
            if folding.poll() is None:
                folding.kill()
        truth = read_state(state_file)
    for refused in (status, second_fold):
        assert refused.returncode == 2, refused.stderr
        lines = refused.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in refused.stderr
        assert f"in use by pid {folding.pid} (chainfold {command}" in lines[0]
    # the first fold was not disturbed: it finished, and the display holds the plan
    assert folding.returncode == 0, err
    assert [c["particles"] for c in truth["chains"]] == [list("RLLRS"), list("LLRRS")]
    assert truth["motor"] == "off" and truth["bus"] == "data"


def test_folding_an_already_folded_display_says_so_and_heats_nothing(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", ["RLLRS", "LLRRS"])
    fast = ("--chains", "2", "--particles", "5", "--speed", "max")
    with virtual_chain(tmp_path, *fast) as (pty, state_file):
        first = device(pty, "fold", str(plan))
        before = read_state(state_file)
        again = device(pty, "fold", str(plan))
        after = read_state(state_file)
        unfolded = device(pty, "unfold")
        refolded = device(pty, "fold", str(plan))
        final = read_state(state_file)
    assert first.returncode == 0, first.stderr
    assert again.returncode == 2, again.stderr
    line = again.stderr.strip()
    assert "\n" not in line and "STALL" not in line
    assert "already folded" in line and f"chainfold device --port {pty} unfold" in line
    # nothing was heated or wound: the particles and the encoder are as the first fold left
    assert after["chains"] == before["chains"] and after["encoder"] == before["encoder"]
    assert after["sim_time_ms"] - before["sim_time_ms"] < 50  # a few commands, no strap heat
    assert unfolded.returncode == 0 and refolded.returncode == 0, refolded.stderr
    assert [c["particles"] for c in final["chains"]] == [list("RLLRS"), list("LLRRS")]


@contextlib.contextmanager
def _other_process_holding(port: str):
    """A process that holds the lock of ``port`` until it is killed; yields it."""
    holder = subprocess.Popen(
        [
            CLI[0],
            "-c",
            "import time\n"
            "from chainfold.hardware.driver.port_lock import PortLock\n"
            f"PortLock.acquire({port!r}); print('locked', flush=True); time.sleep(60)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        yield holder
    finally:
        holder.kill()  # SIGKILL: no chance to release; the kernel drops the flock
        holder.wait(10)


def test_a_killed_holder_leaves_the_port_free(tmp_path):
    with virtual_chain(tmp_path, "--particles", "3", "--speed", "max") as (pty, _):
        with _other_process_holding(pty) as holder:
            busy = device(pty, "status")
            assert busy.returncode == 2 and f"in use by pid {holder.pid}" in busy.stderr
        free = device(pty, "status")
    assert free.returncode == 0, free.stderr
    assert json.loads(free.stdout)["motor"] == "off"


def test_two_sessions_in_one_process_share_the_lock():
    url = virtual_chain_url(1, 3, speed="max")
    first = DeviceSession(url)
    first.connect()
    try:
        with pytest.raises(PortBusy, match=r"in use by this process \(pid"):
            DeviceSession(url).connect()
    finally:
        first.close()
    second = DeviceSession(url)
    second.connect()
    second.close()


def test_virtual_chains_conflict_only_through_a_shared_state_file(tmp_path):
    """Each process opening a chainfoldsim:// URL gets its own virtual chain; only its state
    file is shared, so two processes conflict exactly when they name the same one."""
    url = virtual_chain_url(1, 3, speed="max")
    shared = f"{url}&state={tmp_path / 'state.json'}"
    with _other_process_holding(url):
        own = device(url, "status")
        assert own.returncode == 0, own.stderr
    with _other_process_holding(shared) as holder:
        busy = device(shared, "status")
        assert busy.returncode == 2 and f"in use by pid {holder.pid}" in busy.stderr


def test_two_names_of_one_tty_are_one_port(tmp_path):
    with virtual_chain(tmp_path, "--particles", "3", "--speed", "max") as (pty, _):
        alias = tmp_path / "ttyALIAS"
        alias.symlink_to(pty)
        with _other_process_holding(pty) as holder:
            busy = device(str(alias), "status")
        assert busy.returncode == 2 and f"in use by pid {holder.pid}" in busy.stderr


def test_a_lock_can_be_released_twice_and_taken_again(tmp_path):
    lock = PortLock.acquire("chainfoldsim://?x=1")
    lock.release()
    lock.release()
    assert not lock.held
    PortLock.acquire("chainfoldsim://?x=1").release()


def test_status_is_read_only(monkeypatch):
    """A status session sends HELLO and STATUS only: no STOP on connect, none on close."""
    sent = []
    original_command = Controller.stop

    def record_stop(self):
        sent.append("STOP")
        return original_command(self)

    monkeypatch.setattr(Controller, "stop", record_stop)
    monkeypatch.setattr(Controller, "safe_off", lambda self: sent.append("SAFE_OFF"))
    session = DeviceSession(virtual_chain_url(1, 3, speed="max"), read_only=True)
    status = session.status()
    with pytest.raises(PortError, match="read-only"):
        session.unfold()
    session.close()
    assert status["motor"] == "off" and sent == []
    writable = DeviceSession(virtual_chain_url(1, 3, speed="max"))
    writable.connect()
    writable.close()
    assert sent == ["STOP", "SAFE_OFF"]  # a session that may drive switches it all off


def test_a_fold_in_process_is_refused_on_a_wound_thread(monkeypatch):
    from support.hw_helpers import make_plan

    session = DeviceSession(virtual_chain_url(1, 3, speed="max"))
    try:
        session.connect()
        rig = session.rig
        encoder = int(rig.calibration.counts_per_particle * 2)
        status = rig.controller.status()
        monkeypatch.setattr(
            rig.controller,
            "status",
            lambda: type(status)(status.time_ms, status.bus, status.motor, encoder),
        )
        with pytest.raises(NotUnfolded, match="already folded.*about 2 particle"):
            session.fold(make_plan(["RLS"]))
        assert session.job is None
    finally:
        session.close()


def test_the_app_panel_and_the_cli_share_the_lock(tmp_path):
    from chainfold.app.web.app import WebApp
    from chainfold.planner.plan_model import DisplaySettings

    with virtual_chain(tmp_path, "--particles", "3", "--speed", "max") as (pty, _):
        app = WebApp(port=0, settings=DisplaySettings(chains=1, particles_per_chain=3, height=30))
        try:
            assert app.wait_idle(60)
            panel = app.device_panel
            panel._connect_work(pty)
            assert panel.device is not None and panel.device.rig is not None
            busy = device(pty, "status")
            assert busy.returncode == 2
            assert f"in use by pid {os.getpid()}" in busy.stderr
            panel._disconnect_work()
            free = device(pty, "status")
            assert free.returncode == 0, free.stderr
            # and the other way round: the panel is refused while another process holds it
            with _other_process_holding(pty) as holder:
                with pytest.raises(PortBusy, match=f"in use by pid {holder.pid}"):
                    panel._connect_work(pty)
                assert panel.device is None
        finally:
            app.stop()
