"""The "Device" panel: connect to a display (real or virtual), discover, localize, fold, unfold.

Every device operation runs in a background thread (``DeviceWorker``); the
button callbacks only change the panel's state (``DeviceUiState``, which also
decides what is enabled) and return. Errors become notifications naming the
problem; the server keeps running. Pause, abort and emergency stop act on the
running fold at once from the callback: pause and abort are events the job
honours between runs, the emergency stop bypasses the device's queue.

The scene shows the chains as the driver knows them (``device_view``) beside the
planned ones, redrawn whenever a motor run completes.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.device.activity import Activity, activity_text
from chainfold.app.web.device.messages import STOPPED_BODY, ended
from chainfold.app.web.device.ports import DEFAULT_SPEED, SPEEDS, port_choices, url_for
from chainfold.app.web.device.state import (
    Control,
    DeviceUiState,
    InvalidTransition,
    Operation,
    Phase,
)
from chainfold.app.web.device.worker import DeviceWorker
from chainfold.app.web.panels.status import StatusWindow, status_line
from chainfold.app.web.scene.device_view import (
    chains_markdown,
    device_chains,
    known_state_markdown,
)
from chainfold.hardware.driver.job import JobProgress, JobState
from chainfold.hardware.driver.progress import done_line
from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.errors import DeviceError
from chainfold.planner.errors import ChainfoldError

__all__ = ["DevicePanel"]

#: Least real time between two progress updates sent to the browser (the last one always goes).
PROGRESS_INTERVAL_S = 0.1
#: How often a running step's elapsed time and ETA are refreshed without a driver report.
TICK_S = 0.5

#: The status line's verb for each running operation.
_DOING = {
    Operation.CONNECT: "Connecting",
    Operation.DISCONNECT: "Disconnecting",
    Operation.DISCOVER: "Discovering",
    Operation.LOCALIZE: "Localizing",
    Operation.CALIBRATE: "Calibrating",
    Operation.FOLD: "Folding",
    Operation.UNFOLD: "Unfolding",
}
#: The last line left in the status window when an operation ends well.
_DONE = {
    Operation.CONNECT: "Connected",
    Operation.DISCONNECT: "Disconnected",
    Operation.DISCOVER: "Discovered",
    Operation.LOCALIZE: "Localized",
    Operation.CALIBRATE: "Calibrated",
    Operation.FOLD: "Folded",
    Operation.UNFOLD: "Unfolded",
}
#: What a step counts (Activity.unit).
_UNITS = {Operation.DISCOVER: "buses", Operation.LOCALIZE: "probes", Operation.FOLD: "runs"}


class DevicePanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        self._lock = threading.RLock()
        self._state = DeviceUiState()
        self._session: DeviceSession | None = None
        self._worker = DeviceWorker()
        self._pause = threading.Event()
        self._abort = threading.Event()
        self._last_progress = 0.0
        self._drawn_runs = -1
        settings = ctx.session.design.settings
        self._choices = port_choices(settings.chains, settings.particles_per_chain, DEFAULT_SPEED)
        self.window = StatusWindow(gui)
        self.stop_button = self.window.stop
        self.progress, self.progress_text = self.window.bar, self.window.text
        self._activity: Activity | None = None
        self._device_start: float | None = None  # the device clock when the step began
        self._doing: str | None = None
        with gui.add_folder("Device", expand_by_default=False):
            self.port = gui.add_dropdown(
                "Port",
                options=[c.label for c in self._choices],
                hint="The virtual chain simulates a display sized like the plan",
            )
            self.speed = gui.add_dropdown(
                "Virtual speed",
                options=SPEEDS,
                initial_value=DEFAULT_SPEED,
                hint="Simulated ms per real ms of the virtual chain (max: no waiting, the "
                "default; the real display's time is shown beside the progress)",
            )
            self.connect_button = gui.add_button(
                "Connect", icon=viser.Icon.PLUG_CONNECTED, hint="Open the port and shake hands"
            )
            self.disconnect_button = gui.add_button(
                "Disconnect", icon=viser.Icon.PLUG_X, hint="Motor and power off, port closed"
            )
            self.info = gui.add_markdown("Not connected.")
            self.discover_button = gui.add_button(
                "Discover", hint="Search every bus for its switches (about 1 s per bus)"
            )
            self.localize_button = gui.add_button(
                "Localize", hint="Order every chain's switches top to bottom by current probes"
            )
            self.calibrate_button = gui.add_button(
                "Calibrate",
                hint="Measure encoder counts per particle and the SMA unlock time "
                "(every particle must be straight)",
            )
            with gui.add_folder("Switches", expand_by_default=False):
                self.chains_text = gui.add_markdown("Not discovered yet.")
            self.push_button = gui.add_button(
                "Push plan",
                icon=viser.Icon.PLAYER_PLAY,
                hint="Fold the plan on screen, run by run (the same plan again resumes it)",
            )
            self.pause_button = gui.add_button(
                "Pause fold", icon=viser.Icon.PLAYER_PAUSE, hint="Hold after the current run"
            )
            self.resume_button = gui.add_button(
                "Resume fold", icon=viser.Icon.PLAYER_PLAY, hint="Go on with the next run"
            )
            self.abort_button = gui.add_button(
                "Abort fold",
                icon=viser.Icon.PLAYER_STOP,
                hint="Stop after the current run (Push plan resumes)",
            )
            self.unfold_button = gui.add_button(
                "Unfold", hint="Release the threads: every particle straightens"
            )
            self.show_known = gui.add_checkbox(
                "Show device state",
                initial_value=True,
                hint="Draw the chains as the device knows them beside the planned ones",
            )
            self.state_text = gui.add_markdown("")
        self._controls = {
            Control.PORT: self.port,
            Control.SPEED: self.speed,
            Control.CONNECT: self.connect_button,
            Control.DISCONNECT: self.disconnect_button,
            Control.DISCOVER: self.discover_button,
            Control.LOCALIZE: self.localize_button,
            Control.CALIBRATE: self.calibrate_button,
            Control.PUSH: self.push_button,
            Control.PAUSE: self.pause_button,
            Control.RESUME: self.resume_button,
            Control.ABORT: self.abort_button,
            Control.UNFOLD: self.unfold_button,
            Control.EMERGENCY_STOP: self.stop_button,
        }
        self.connect_button.on_click(lambda e: self.connect(e.client))
        self.disconnect_button.on_click(lambda e: self.disconnect(e.client))
        self.discover_button.on_click(lambda e: self.discover(e.client))
        self.localize_button.on_click(lambda e: self.localize(e.client))
        self.calibrate_button.on_click(lambda e: self.calibrate(e.client))
        self.push_button.on_click(lambda e: self.push(e.client))
        self.pause_button.on_click(lambda e: self.pause(e.client))
        self.resume_button.on_click(lambda e: self.resume(e.client))
        self.abort_button.on_click(lambda e: self.abort(e.client))
        self.unfold_button.on_click(lambda e: self.unfold(e.client))
        self.stop_button.on_click(lambda e: self.emergency_stop(e.client))
        self.speed.on_update(lambda e: self._refresh_ports())
        self.show_known.on_update(lambda e: self.draw_known())
        ctx.on_result(self._result)
        self._refresh_controls()

    # -- reading ----------------------------------------------------------------------
    @property
    def state(self) -> DeviceUiState:
        with self._lock:
            return self._state

    @property
    def device(self) -> DeviceSession | None:
        return self._session

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until no device operation runs (for tests)."""
        return self._worker.wait_idle(timeout)

    def close(self, timeout: float = 10.0) -> None:
        """Server shutdown: end a running fold after its run, then motor and power off."""
        self._abort.set()
        self._pause.clear()
        self._worker.wait_idle(timeout)
        session, self._session = self._session, None
        if session is not None:
            try:
                session.close()
            except (DeviceError, OSError):
                with contextlib.suppress(DeviceError, OSError):
                    session.emergency_stop()

    def _plan(self):
        """The plan on screen when it can be folded (every chain fits), else None."""
        result = self.ctx.session.result
        if result is None or not result.plan.chains:
            return None
        if not all(c.fits for c in result.plan.chains):
            return None
        return result.plan

    # -- operations (each callback only starts one) --------------------------------------
    def connect(self, client: viser.ClientHandle | None = None) -> None:
        try:
            url = url_for(self._choices, self.port.value)
        except ChainfoldError as error:
            self.ctx.notify(client, "Cannot connect", str(error), Tone.ERROR)
            return
        self._start(Operation.CONNECT, client, lambda: self._connect_work(url))

    def disconnect(self, client: viser.ClientHandle | None = None) -> None:
        self._start(Operation.DISCONNECT, client, self._disconnect_work)

    def discover(self, client: viser.ClientHandle | None = None) -> None:
        self._start(Operation.DISCOVER, client, self._discover_work)

    def localize(self, client: viser.ClientHandle | None = None) -> None:
        self._start(Operation.LOCALIZE, client, self._localize_work)

    def calibrate(self, client: viser.ClientHandle | None = None) -> None:
        self._start(Operation.CALIBRATE, client, self._calibrate_work)

    def unfold(self, client: viser.ClientHandle | None = None) -> None:
        self._start(Operation.UNFOLD, client, self._unfold_work)

    def push(self, client: viser.ClientHandle | None = None) -> None:
        """Fold the plan on screen (the same plan again resumes an aborted fold)."""
        plan = self._plan()
        if plan is None:
            self.ctx.notify(
                client,
                "Nothing to fold",
                "The plan on screen has an overflowing chain or is not ready yet.",
                Tone.ERROR,
            )
            return
        self._pause.clear()
        self._abort.clear()
        self._start(Operation.FOLD, client, lambda: self._fold_work(plan))

    def pause(self, client: viser.ClientHandle | None = None) -> None:
        if self._transition(lambda s: s.pause(), client):
            self._pause.set()
            self._noted("Pausing after the current run...")

    def resume(self, client: viser.ClientHandle | None = None) -> None:
        if self._transition(lambda s: s.resume(), client):
            self._pause.clear()

    def abort(self, client: viser.ClientHandle | None = None) -> None:
        """Stop the fold after the current run (a run in progress completes)."""
        with self._lock:
            if self._state.operation is not Operation.FOLD:
                return
        self._abort.set()
        self._pause.clear()

    def emergency_stop(self, client: viser.ClientHandle | None = None) -> None:
        """Motor and power off now; the running fold ends with an error."""
        session = self._session
        self._abort.set()
        self._pause.clear()
        if session is None:
            self.ctx.notify(client, "Emergency stop", "No device is connected.", Tone.ERROR)
            return

        def send() -> None:
            try:
                session.emergency_stop()
            except (DeviceError, OSError) as error:
                self.ctx.notify(client, "Emergency stop failed", str(error), Tone.ERROR)
                return
            self.ctx.notify(client, "Emergency stop sent", STOPPED_BODY, Tone.ERROR, seconds=6)

        # Not through the worker: it must not wait for the operation it interrupts.
        threading.Thread(target=send, name="chainfold-emergency-stop", daemon=True).start()

    # -- running ------------------------------------------------------------------------
    def _transition(self, change: Callable[[DeviceUiState], DeviceUiState], client) -> bool:
        with self._lock:
            try:
                self._state = change(self._state)
            except InvalidTransition as error:
                self.ctx.notify(client, "Device busy", str(error), Tone.ERROR, seconds=4)
                return False
        self._refresh_controls()
        return True

    def _start(self, operation: Operation, client, work: Callable[[], str | None]) -> None:
        if not self._transition(lambda s: s.start(operation), client):
            return

        def run() -> None:
            self._begin(operation)
            last = ""
            try:
                message = work()
                if message:
                    last = f"{_DONE[operation]}: {message}"
                    self.ctx.notify(client, f"Device: {operation}", message, Tone.SUCCESS)
            except (ChainfoldError, OSError) as error:
                title, body, is_error = ended(operation, error)
                last = f"{title}. {body}"
                self.ctx.notify(client, title, body, Tone.ERROR if is_error else Tone.INFO)
            except Exception as error:  # a driver bug must not leave the panel busy forever
                self.ctx.notify(
                    client,
                    f"{str(operation.value).capitalize()} failed",
                    f"{type(error).__name__}: {_one_line(error)}",
                    Tone.ERROR,
                )
            finally:
                with self._lock:
                    connected = self._session is not None and self._session.rig is not None
                    self._state = self._state.finish(connected)
                self._end(last)
                if not connected:
                    self._refresh_ports()
                self._refresh_controls()
                self.draw_known()

        self._worker.submit(run)

    def _connect_work(self, url: str) -> str:
        session = DeviceSession(url)
        info = session.connect()
        self._session = session
        self.info.content = (
            f"Connected: {info.name}, protocol {info.protocol}, {info.buses} buses "
            f"(power limit {info.max_power_ms:.0f} ms)."
        )
        self.chains_text.content = "Not discovered yet."
        return f"{info.name} on {self.port.value}"

    def _disconnect_work(self) -> None:
        session, self._session = self._session, None
        if session is not None:
            session.close()
        self.info.content = "Not connected."
        self.chains_text.content = "Not discovered yet."

    def _discover_work(self) -> str:
        chains = self._session.discover(on_step=self._stepped)
        snapshot = self._session.snapshot()
        self.chains_text.content = chains_markdown(chains, snapshot.localized)
        rungs = sum(len(c) for c in chains)
        return self._done(f"{rungs} switches on {len(chains)} buses")

    def _localize_work(self) -> str:
        report = self._session.localize(progress=self._noted, on_step=self._stepped)
        snapshot = self._session.snapshot()
        text = chains_markdown([list(c) for c in snapshot.chains], snapshot.localized)
        if report is None:
            self.chains_text.content = text + "\n\n(order from the device profile)"
            return "Chains ordered from the device profile"
        self.chains_text.content = (
            f"{text}\n\nLocalized by {report.method}: {report.probes} probes, "
            f"{report.switch_writes} switch writes, {report.time_ms / 1000:.1f} s device time."
        )
        return self._done(f"{report.probes} probes")

    def _calibrate_work(self) -> str:
        result = self._session.calibrate(progress=self._noted)
        return (
            f"{result.counts_per_particle:.0f} counts per particle, t_SMA {result.t_sma_ms:.0f} ms"
        )

    def _fold_work(self, plan) -> str:
        self._drawn_runs = -1
        job = self._session.fold(
            plan, on_progress=self._progressed, pause=self._pause, abort=self._abort
        )
        self._progressed(job.progress)
        return self._done(f"{job.progress.total_runs} runs")

    def _unfold_work(self) -> str:
        took = self._session.unfold()
        return f"every particle released in {took / 1000:.1f} s device time"

    # -- progress and display --------------------------------------------------------------
    def _progressed(self, progress: JobProgress) -> None:
        """The job's progress callback (worker thread): the runs done as the step's count
        (time left, the real display's time: ``activity_text``), a redraw per run."""
        final = progress.state in (JobState.DONE, JobState.PAUSED, JobState.ABORTED)
        with self._lock:
            if self._activity is not None:
                self._activity = self._activity.step(
                    progress.completed_runs, progress.total_runs, self._device_ms()
                ).noted(progress.message)
        self._tick(force=final)
        self._set_doing(f"folding run {progress.completed_runs} of {progress.total_runs}")
        if progress.completed_runs != self._drawn_runs:
            self._drawn_runs = progress.completed_runs
            self.draw_known()

    def _device_ms(self) -> float | None:
        """The device clock's time since the running step began (None: not known)."""
        session = self._session
        rig = session.rig if session is not None else None
        now = rig.controller.last_time_ms if rig is not None else None
        if now is None or self._device_start is None:
            return None
        return now - self._device_start

    def _done(self, what: str) -> str:
        """The end of a step: what it did, its wall time, the real display's time."""
        with self._lock:
            started = self._activity.started if self._activity is not None else None
        elapsed = time.monotonic() - started if started is not None else 0.0
        return done_line(what, elapsed, self._device_ms())

    # -- long steps without a job: text, bar and ETA (device.activity) ------------------------
    def _begin(self, operation: Operation) -> None:
        label = _DOING.get(operation)
        self._set_doing(label.lower() if label else None)
        session = self._session
        rig = session.rig if session is not None else None
        self._device_start = rig.controller.last_time_ms if rig is not None else None
        if label is None:
            return
        with self._lock:
            self._activity = Activity(label, time.monotonic(), unit=_UNITS.get(operation, ""))
        self._tick(force=True)
        threading.Thread(target=self._ticker, name="chainfold-device-ticker", daemon=True).start()

    def _end(self, last: str) -> None:
        with self._lock:
            had, self._activity = self._activity is not None, None
        self._set_doing(None)
        if had or last:
            self.window.done(last)

    def _stepped(self, done: int, total: int | None) -> None:
        """A driver step (worker thread): record it; the ticker shows it."""
        device_ms = self._device_ms()
        with self._lock:
            if self._activity is not None:
                self._activity = self._activity.step(done, total, device_ms)
        self._tick(force=total is not None and done == total)

    def _noted(self, message: str) -> None:
        with self._lock:
            if self._activity is not None:
                self._activity = self._activity.noted(message)
        self._tick()

    def _tick(self, force: bool = False) -> None:
        now = time.monotonic()
        with self._lock:
            activity = self._activity
            if activity is None or (not force and now - self._last_progress < PROGRESS_INTERVAL_S):
                return
            self._last_progress = now
        percent, text = activity_text(activity, now)
        self.window.show(percent, text)

    def _ticker(self) -> None:
        """While a step runs, its elapsed time and ETA move even between driver reports."""
        while True:
            time.sleep(TICK_S)
            with self._lock:
                if self._activity is None:
                    return
            self._tick(force=True)

    def _set_doing(self, doing: str | None) -> None:
        session = self._session
        rig = session.rig if session is not None else None
        self._doing = doing
        self.window.status.content = status_line(
            rig is not None,
            rig.info.name if rig is not None else None,
            self.port.value if rig is not None else None,
            doing,
        )

    def draw_known(self) -> None:
        """Draw (or remove) the chains as the driver knows them, and describe them."""
        session = self._session
        result = self.ctx.session.result
        if session is None or result is None:
            self.ctx.view.clear_device()
            self.state_text.content = ""
            return
        snapshot = session.snapshot()
        self.state_text.content = known_state_markdown(
            snapshot.particles, snapshot.localized, result.plan
        )
        if self.show_known.value and snapshot.particles:
            self.ctx.view.show_device(device_chains(snapshot.particles, result.design.settings))
        else:
            self.ctx.view.clear_device()

    def _result(self, result: PlanResult) -> None:
        """A new plan: the virtual chain follows its size; the comparison is redone."""
        if self.state.phase is Phase.DISCONNECTED:
            self._refresh_ports()
        else:
            self.draw_known()
        self._refresh_controls()

    def _refresh_ports(self) -> None:
        if self.state.phase is not Phase.DISCONNECTED:
            return
        result = self.ctx.session.result
        settings = result.design.settings if result else self.ctx.session.design.settings
        try:
            choices = port_choices(settings.chains, settings.particles_per_chain, self.speed.value)
        except ChainfoldError as error:
            self.ctx.notify(None, "Cannot list ports", str(error), Tone.ERROR)
            return
        old = self.port.value
        was_virtual = any(c.virtual and c.label == old for c in self._choices)
        self._choices = choices
        labels = [c.label for c in choices]
        if tuple(labels) != tuple(self.port.options):
            self.port.options = labels
        if was_virtual or old not in labels:
            self.port.value = labels[0]
        else:
            self.port.value = old

    def _refresh_controls(self) -> None:
        enabled = self.state.enabled(has_plan=self._plan() is not None)
        for control, handle in self._controls.items():
            disabled = control not in enabled
            if handle.disabled != disabled:
                handle.disabled = disabled


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__
