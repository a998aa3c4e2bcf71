"""``chainfold device``: drive a display over a serial port, a pty or the virtual chain.

Results are JSON on stdout, progress lines on stderr. Exit 2 for bad usage or
input (a missing port, a port in use by another process, a plan ``chainfold validate``
refuses or that does not fit, a device profile out of range, a display already folded),
3 for a device fault; after a fault the motor and the SMA power are off. ``status``
only reads (docs/hardware.md "One user at a time"). Every wait on the controller has a
bound (docs/protocol.md "The exchange").
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from chainfold.hardware.driver.device_profile import read_device_profile, write_device_profile
from chainfold.hardware.driver.job import JobProgress, JobState
from chainfold.hardware.driver.localize import LocalizeMethod
from chainfold.hardware.driver.progress import done_line, progress_line, timing_text
from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.settings import DriverSettings, MotorSpeed
from chainfold.planner.errors import InputError
from chainfold.planner.files import plan_from_dict, read_json, read_profile
from chainfold.planner.plan_checks import geometry_problems, schema_problems

ACTIONS = ("status", "discover", "localize", "calibrate", "fold", "unfold", "stop")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "device",
        help="drive a display: discover, localize, fold a plan, unfold, stop",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument(
        "--port", required=True, help="device path, pty or URL (chainfoldsim://?..)"
    )
    parser.add_argument("--profile", metavar="HW.json", help="hardware profile (constants)")
    parser.add_argument(
        "--device-profile",
        metavar="DEVICE.json",
        help="calibration and chain order: read when present, updated by localize/calibrate",
    )
    parser.add_argument(
        "--motor-speed",
        choices=[s.value for s in MotorSpeed],
        default=MotorSpeed.MEASURED.value,
        help="motor time per particle as measured (default, 1050 ms at 33 mm) or the paper's "
        "printed nominal figure (56 ms; it rests on two slips, docs/mechanics.md: a what-if for "
        "the virtual chain, no speed a real motor reaches)",
    )
    parser.add_argument(
        "--method",
        choices=[m.value for m in LocalizeMethod],
        default=LocalizeMethod.GROUP.value,
        help="localization: group testing (default) or the paper's pairwise walk",
    )
    actions = parser.add_subparsers(dest="action", metavar="ACTION", parser_class=type(parser))
    actions.required = True
    for name in ACTIONS:
        sub = actions.add_parser(name, help=f"{name}")
        if name == "fold":
            sub.add_argument("plan", metavar="PLAN.json", help="plan file to fold")
    parser.set_defaults(run=run)


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


class _Progress:
    """Progress lines of one counted step on stderr, at most one a second (and the last):
    done of total, time left and the real display's time (hardware/driver/progress.py,
    the app's wording)."""

    INTERVAL_S = 1.0

    def __init__(self, session: DeviceSession, label: str, unit: str) -> None:
        self.session, self.label, self.unit = session, label, unit
        self.started = time.monotonic()
        self.device_start = self._clock()
        self._last = -math.inf

    def _clock(self) -> float | None:
        rig = self.session.rig
        return rig.controller.last_time_ms if rig is not None else None

    def device_ms(self) -> float | None:
        now = self._clock()
        return None if now is None or self.device_start is None else now - self.device_start

    def elapsed(self) -> float:
        return time.monotonic() - self.started

    def step(self, done: int, total: int | None) -> None:
        now = time.monotonic()
        if now - self._last >= self.INTERVAL_S:  # the last line is ``done``'s
            self._last = now
            line = progress_line(
                self.label, done, total, self.unit, self.elapsed(), self.device_ms()
            )[1]
            _say(line)

    def job(self, progress: JobProgress) -> None:
        """A fold's runs: "[3/12] run 3 of 12 done: ... — 2.1 s, about 6.3 s left (...)"."""
        going = progress.state in (JobState.RUNNING, JobState.DONE) and progress.total_runs
        fraction = progress.fraction if going else None  # a failed run has no time left
        timing = timing_text(fraction, self.elapsed(), self.device_ms())
        _say(f"[{progress.completed_runs}/{progress.total_runs}] {progress.message} — {timing}")

    def done(self, what: str) -> None:
        _say(done_line(what, self.elapsed(), self.device_ms()))


def _discover(session: DeviceSession) -> list[list[str]]:
    steps = _Progress(session, "Discovering", "buses")
    buses = session.discover(on_step=steps.step)
    steps.done(f"discovered: {sum(len(b) for b in buses)} switches on {len(buses)} buses")
    return buses


def _chains_out(session: DeviceSession) -> list[dict]:
    snap = session.snapshot()
    return [
        {"roms": list(roms), "particles": list(states)}
        for roms, states in zip(snap.chains, snap.particles, strict=True)
    ]


def run(args) -> int:
    profile = read_profile(args.profile) if args.profile else None
    device_path = Path(args.device_profile) if args.device_profile else None
    device_profile = (
        read_device_profile(device_path) if device_path and device_path.exists() else None
    )
    notes: list[str] = []
    plan = _valid_plan(args.plan, notes) if args.action == "fold" else None
    for note in notes:
        print(f"warning: {args.plan}: {note}", file=sys.stderr)
    settings = DriverSettings(motor_speed=MotorSpeed(args.motor_speed))
    # status only reads: it sends no STOP, so it never changes what the device does
    read_only = args.action == "status"
    session = DeviceSession(args.port, profile, settings, device_profile, read_only=read_only)
    try:
        session.connect()
        result = _act(session, args, plan)
        if device_path is not None and args.action in ("localize", "calibrate", "fold"):
            write_device_profile(session.device_profile(), device_path)
    finally:
        session.close()
    print(json.dumps(result, indent=2))
    return 0


def _valid_plan(path: str, notes: list[str]):
    """The plan in ``path`` if ``chainfold validate`` finds nothing wrong with it (the same
    checks: the schema, then the contract's geometry, kinematics and schedule); else one
    line with the first problem (exit 2), before the port is even opened."""
    data = read_json(path, "plan file")
    problems = schema_problems(data)
    plan = None
    if not problems:
        try:
            plan = plan_from_dict(data, notes)
        except (InputError, TypeError) as error:
            problems = [str(error)]
        else:
            problems = geometry_problems(plan)
    if problems:
        more = (
            f" (and {len(problems) - 1} more: chainfold validate {path})"
            if len(problems) > 1
            else ""
        )
        raise InputError(f"{path}: not folded, the plan is invalid: {problems[0]}{more}")
    return plan


def _act(session: DeviceSession, args, plan) -> dict:
    if args.action == "status":
        return session.status()
    if args.action == "stop":
        session.stop()
        return {"stopped": True, **session.status()}
    if args.action == "discover":
        buses = _discover(session)
        return {"roms": [rom for bus in buses for rom in bus], "buses": buses}
    if args.action == "fold":
        session.check_unfolded()  # before anything heats a strap
    _discover(session)
    for note in session.notes:  # a device profile that does not fit the display
        _say(f"warning: {note}")
    if args.action == "localize":
        steps = _Progress(session, "Localizing", "probes")
        report = session.localize(args.method, progress=_say, force=True, on_step=steps.step)
        steps.done(f"localized: {report.probes} probes")
        return {
            "chains": session.chains(),
            "method": report.method.value,
            "probes": report.probes,
            "switch_writes": report.switch_writes,
            "time_ms": round(report.time_ms, 3),
        }
    if args.action == "calibrate":
        calibration = session.calibrate(progress=_say)
        return {
            "counts_per_particle": calibration.counts_per_particle,
            "t_sma_ms": calibration.t_sma_ms,
            "t_sma_min_ms": calibration.t_sma_min_ms,
        }
    if args.action == "unfold":
        unfolding = _Progress(session, "Unfolding", "")
        took = session.unfold()
        unfolding.done("unfolded")
        return {"chains": _chains_out(session), "time_ms": round(took, 3)}
    localizing = _Progress(session, "Localizing", "probes")
    if session.localize(args.method, progress=_say, on_step=localizing.step) is not None:
        localizing.done("localized")
    _say(f"folding {args.plan}")
    runs = _Progress(session, "Folding", "runs")
    job = session.fold(plan, on_progress=runs.job)
    runs.done(f"folded: {len(job.timings)} runs")
    return {
        "chains": _chains_out(session),
        "runs": len(job.timings),
        "time_ms": round(sum(t.time_ms for t in job.timings), 3),
        "runs_ms": [round(t.time_ms, 3) for t in job.timings],
        "switches": [t.switches for t in job.timings],
        "warnings": [w for t in job.timings for w in t.warnings],
    }
