"""Helpers of the hardware tests: plan files made by hand, the virtual chain in a process,
raw frames on its pty."""

from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import termios
import threading
import time
import tty
from pathlib import Path

import numpy as np
import serial

from chainfold.hardware.framing import (
    CommandFrame,
    FrameError,
    LineSplitter,
    ReplyFrame,
    decode_command,
    decode_reply,
    encode_command,
    encode_reply,
)
from chainfold.hardware.protocol import ReplyKind
from chainfold.planner.files import write_plan
from chainfold.planner.lattice.kinematics import particle_vertices
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings, MotorRun

EDGE = 10.0
CLI = [sys.executable, "-m", "chainfold.app"]


def make_plan(
    folds_per_chain: list[str],
    schedule: list[list[tuple[int, int]]] | None = None,
    edge: float = EDGE,
):
    """A DisplayPlan of C chains from fold strings such as 'RLLRSS' (S0 = (l, 0)), of
    particles of edge ``edge`` mm (the virtual chain's default, 10 mm)."""
    n = len(folds_per_chain[0])
    display = DisplaySettings(
        chains=len(folds_per_chain), pitch=20.0, edge_length=edge, particles_per_chain=n
    )
    start = display.start_point
    chains = []
    for j, (folds, x) in enumerate(zip(folds_per_chain, display.chain_x(), strict=True)):
        roles = tuple("curve" if f != "S" else "spare" for f in folds)
        vertices = tuple(particle_vertices(tuple(folds), edge, start))
        curve = np.array([start, start + (0.0, -edge)])
        chains.append(ChainPlan(j, float(x), "ok", curve, tuple(folds), roles, vertices, 0.0))
    runs = None if schedule is None else tuple(MotorRun(tuple(r)) for r in schedule)
    return DisplayPlan(edge, tuple(chains), display=display, schedule=runs)


def write_fold_plan(
    path: Path, folds_per_chain: list[str], schedule=None, edge: float = EDGE
) -> Path:
    write_plan(make_plan(folds_per_chain, schedule, edge), path)
    return path


def read_state(path: Path) -> dict:
    return json.loads(Path(path).read_text())


def profile_from_truth(state_file: Path, path: Path) -> Path:
    """A device profile with the state file's chain order (top to bottom) and the default
    calibration: folding with it needs no localization (a fault that breaks localization,
    such as reset-rung, can then be met by the fold itself)."""
    from chainfold.hardware.driver.device_profile import DeviceProfile, write_device_profile
    from chainfold.hardware.rom import RomId
    from chainfold.planner.mechanics.profile import HardwareProfile

    chains = tuple(
        tuple(RomId.from_hex(h) for h in chain["roms"])
        for chain in read_state(state_file)["chains"]
    )
    base = DeviceProfile.uncalibrated(HardwareProfile())
    write_device_profile(DeviceProfile(base.calibration, chains), path)
    return path


#: A folder in memory, where the machine has one: the simulator rewrites its state file on
#: every change (thousands of times in a noisy or long run), six times faster there than
#: on a disk.
RAM_DIR = Path("/dev/shm")


@contextlib.contextmanager
def virtual_chain(tmp_path: Path, *options: str):
    """``chainfold virtual-chain`` in its own process; yields (pty path, state file).
    The state file lives in RAM_DIR when it exists (removed afterwards), else in
    ``tmp_path``."""
    with contextlib.ExitStack() as stack:
        folder = tmp_path
        if RAM_DIR.is_dir() and os.access(RAM_DIR, os.W_OK):
            folder = Path(stack.enter_context(tempfile.TemporaryDirectory(dir=RAM_DIR)))
        yield from _virtual_chain(folder / f"state-{time.monotonic_ns()}.json", options)


def _virtual_chain(state: Path, options: tuple[str, ...]):
    process = subprocess.Popen(
        [*CLI, "virtual-chain", "--state-file", str(state), *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        pty = process.stdout.readline().strip()
        assert pty.startswith("/dev/"), f"no pty path: {pty!r} {process.stderr.read()}"
        for _ in range(100):
            if state.exists():
                break
            time.sleep(0.02)
        yield pty, state
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            code = process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            raise
    assert code == 0, process.stderr.read()


def session_in_true_order(port: str, state_file: Path):
    """A connected DeviceSession on ``port`` whose chains hold the state file's order
    (top to bottom), taken as known: no probe runs before a fold (for faults that break
    localization and the check of a device profile's order, such as reset-rung)."""
    from chainfold.hardware.driver.session import DeviceSession
    from chainfold.hardware.rom import RomId

    session = DeviceSession(port)
    session.connect()
    session.discover()
    for chain, truth in zip(session.rig.chains, read_state(state_file)["chains"], strict=True):
        chain.rungs = [RomId.from_hex(h) for h in truth["roms"]]
        chain.localized = True
    return session


def start_fold(port: str, plan: Path, *options: str) -> subprocess.Popen:
    """``chainfold device --port PORT OPTIONS fold PLAN`` started in the background
    (progress on its stderr, line by line)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [*CLI, "device", "--port", port, *options, "fold", str(plan)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def wait_for_run(process: subprocess.Popen, run: int = 2, timeout: float = 60) -> None:
    """Read a fold's progress on stderr until run ``run`` has started."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if f"[{run}/" in line:
            return
        if not line and process.poll() is not None:
            raise AssertionError(f"the fold ended early ({process.returncode})")
    raise AssertionError(f"the fold never reached run {run}")


def wait_for_state(state_file: Path, done, timeout: float = 10.0, poll_s: float = 0.01):
    """The first state (and the seconds it took) for which ``done(state)`` holds."""
    started = time.monotonic()
    while True:
        with contextlib.suppress(ValueError, OSError):  # a state file being replaced
            state = read_state(state_file)
            if done(state):
                return state, time.monotonic() - started
        if time.monotonic() - started > timeout:
            raise AssertionError(f"the state file never got there within {timeout} s")
        time.sleep(poll_s)


def powered(state: dict) -> bool:
    return state["bus"] == "power"


def safe(state: dict) -> bool:
    return state["bus"] == "data" and state["motor"] == "off"


def kill_while_powered(port: str, plan: Path, state_file: Path, *options: str) -> float:
    """Start a fold, SIGKILL it while run 2 has the bus in power (the state file says so);
    returns the monotonic time of the kill. The kernel closes its port and drops its lock."""
    with signal_while_powered(port, plan, state_file, signal.SIGKILL, *options) as sent:
        return sent


@contextlib.contextmanager
def signal_while_powered(port: str, plan: Path, state_file: Path, sig: int, *options: str):
    """Start a fold and send it ``sig`` while run 2 has the bus in power; yields the
    monotonic time it was sent (a SIGSTOPped host keeps its port open and says nothing).
    The fold process is killed on the way out."""
    fold = start_fold(port, plan, *options)
    try:
        wait_for_run(fold)
        wait_for_state(state_file, powered, timeout=30, poll_s=0.002)
        fold.send_signal(sig)
        yield time.monotonic()
    finally:
        fold.kill()
        fold.communicate()


def device(port: str, *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """``chainfold device --port PORT ARGS`` as a subprocess."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(
        [*CLI, "device", "--port", port, *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


class RawLink:
    """Frames in and out of the pty, with no retries: what the firmware says, verbatim."""

    def __init__(self, port: serial.Serial) -> None:
        self.port = port
        self.splitter = LineSplitter()
        self.seq = 100

    def send(self, name: str, *args: str, seq: int | None = None) -> int:
        if seq is None:
            self.seq += 1
            seq = self.seq
        self.port.write(encode_command(CommandFrame(seq, name, tuple(args))))
        return seq

    def raw(self, data: bytes) -> None:
        self.port.write(data)

    def replies(self, seconds: float) -> list:
        """Every reply frame that arrives within ``seconds``."""
        out, end = [], time.monotonic() + seconds
        while time.monotonic() < end:
            for line in self.splitter.feed(self.port.read(4096)):
                try:
                    out.append(decode_reply(line))
                except FrameError:
                    out.append(None)
        return out

    def until(self, seq: int | None, kinds=("OK", "ERR"), seconds: float = 5.0):
        """The first reply of ``seq`` with a kind in ``kinds`` (and everything before it)."""
        seen, end = [], time.monotonic() + seconds
        while time.monotonic() < end:
            for line in self.splitter.feed(self.port.read(4096)):
                reply = decode_reply(line)
                seen.append(reply)
                if reply.seq == seq and reply.kind.value in kinds:
                    return reply, seen
        raise AssertionError(f"no {kinds} for {seq} within {seconds} s; saw {seen}")

    def wait_ready(self, seconds: float = 30.0) -> None:
        """HELLO until the firmware answers: simavr may still be starting (a loaded machine)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            seq = self.send("HELLO")
            if any(r is not None and r.seq == seq for r in self.replies(0.5)):
                return
        raise AssertionError(f"the firmware did not answer HELLO within {seconds} s")

    def command(self, name: str, *args: str):
        reply, _ = self.until(self.send(name, *args))
        return reply

    def safe(self) -> None:
        assert self.command("STOP").kind.value == "OK"


@contextlib.contextmanager
def stuck_controller(period_s: float = 0.05):
    """A pty whose "controller" answers every numbered frame with ``SEQ BUSY`` every
    ``period_s``, forever (a controller stuck in a command); yields (pty path, frames seen)."""
    master, slave = os.openpty()
    tty.setraw(slave, termios.TCSANOW)
    stop = threading.Event()
    seen: list[CommandFrame] = []

    def serve() -> None:
        splitter, busy = LineSplitter(), None
        while not stop.is_set():
            ready, _, _ = select.select([master], [], [], period_s)
            if ready:
                try:
                    data = os.read(master, 4096)
                except OSError:
                    data = b""
                for line in splitter.feed(data):
                    with contextlib.suppress(FrameError):
                        frame = decode_command(line)
                        seen.append(frame)
                        busy = frame.seq if frame.seq is not None else busy
            if busy is not None:
                with contextlib.suppress(OSError):
                    os.write(master, encode_reply(ReplyFrame(busy, ReplyKind.BUSY)))

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield os.ttyname(slave), seen
    finally:
        stop.set()
        thread.join(timeout=5)
        os.close(master)
        os.close(slave)
