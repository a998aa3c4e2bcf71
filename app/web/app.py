"""The web app: one viser server, one design, the panels and the scene, wired together.

``WebApp(...)`` starts the server (a free port when the asked one is taken),
plans the initial design in the background and keeps running until ``stop()``.
viser's own start-up banner goes to stderr so that the caller controls stdout
(``chainfold serve`` prints the URL on its first line).
"""

from __future__ import annotations

import contextlib
import io
import sys
import threading
import time

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.design.session import PlanResult, Session
from chainfold.app.web.panels.animation import AnimationPanel
from chainfold.app.web.panels.device import DevicePanel
from chainfold.app.web.panels.display import DisplayPanel
from chainfold.app.web.panels.edit import EditPanel
from chainfold.app.web.panels.files import FilesPanel
from chainfold.app.web.panels.fixes import FixChecker, FixPanel
from chainfold.app.web.panels.forces import ForcesPanel
from chainfold.app.web.panels.help import HelpPanel
from chainfold.app.web.panels.inspector import InspectorPanel
from chainfold.app.web.panels.model import ModelPanel
from chainfold.app.web.panels.summary import SummaryPanel
from chainfold.app.web.panels.view_panel import ViewPanel
from chainfold.app.web.scene.camera import CameraDirector, drawn_points
from chainfold.app.web.scene.gizmo import ModelGizmo
from chainfold.app.web.scene.labels import SceneLabels
from chainfold.app.web.scene.view import SceneView
from chainfold.app.web.shared_fields import forget_upload_acks
from chainfold.planner.display.design import Design, Model
from chainfold.planner.display.placement import Placement
from chainfold.planner.errors import ChainfoldError
from chainfold.planner.plan_model import DisplaySettings

__all__ = ["WebApp"]

#: How long the re-planner pauses between sending a plan and its fold-time analysis (pure
#: Python, tens of ms): viser's network thread then takes the interpreter at once to
#: serialise and send the plan, not after the analysis's switch interval (5 ms,
#: sys.getswitchinterval); app benchmark: 3-6 ms -> 1 ms from the publish to the tab.
SEND_FIRST_S = 0.002
#: How long ``stop`` waits for viser's server to wind down before it returns (s).
SERVER_STOP_S = 1.0


class WebApp:
    """Everything ``chainfold serve`` runs. ``url`` is where it listens."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        model: Model | None = None,
        settings: DisplaySettings | None = None,
        pipeline: MeshPipeline | None = None,
    ) -> None:
        # viser's own banner is swallowed: the URL chainfold prints is the first line a user
        # sees (README.md), on stdout, with nothing of viser's before it on either stream
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host=host, port=port, label="chainfold", verbose=False)
        self.host = host
        self.pipeline = pipeline or MeshPipeline()
        settings = settings or DisplaySettings()
        self.view = SceneView(self.server)
        self.ctx = AppContext(self.server, self.view)
        self.ctx.profile = self.pipeline.profile
        self.session = Session(
            Design(model=model, placement=Placement(), settings=settings),
            lambda design: self.pipeline.compute(design, self._planning),
            self._publish,
            self._failed,
            self._busy,
        )
        self.ctx.session = self.session
        self._shown_placed = None
        self._shown_settings = None
        self._publish_lock = threading.Lock()
        self.view.setup(settings)
        self.camera = CameraDirector(self.server)
        self.labels = SceneLabels(self.server)
        self.ctx.camera, self.ctx.labels = self.camera, self.labels
        self._framed: tuple | None = None
        self.server.gui.configure_theme(control_width="large")
        # the fix check listens first, so a new plan reads "being checked" at once
        self.fix_checker = FixChecker(self.ctx, self.pipeline)
        self.summary = SummaryPanel(self.ctx)
        self.fixes = FixPanel(self.ctx, self.summary.folder, before=self.summary.warnings_folder)
        self.view_panel = ViewPanel(self.ctx, self.camera, self.labels)
        self.model_panel = ModelPanel(self.ctx)
        self.display_panel = DisplayPanel(self.ctx)
        self.gizmo = ModelGizmo(self.ctx, self.model_panel)
        self.inspector = InspectorPanel(self.ctx)
        self.forces_panel = ForcesPanel(self.ctx)
        self.edit_panel = EditPanel(self.ctx)
        self.animation = AnimationPanel(self.ctx)
        self.files_panel = FilesPanel(self.ctx)
        self.device_panel = DevicePanel(self.ctx)
        self.help_panel = HelpPanel(self.ctx)
        self.panels = [
            self.summary,
            self.fixes,
            self.view_panel,
            self.model_panel,
            self.display_panel,
            self.gizmo,
            self.inspector,
            self.forces_panel,
            self.edit_panel,
            self.animation,
            self.files_panel,
            self.device_panel,
            self.help_panel,
        ]
        for button in (
            self.model_panel.upload,
            self.files_panel.import_plan,
            self.files_panel.open,
        ):
            button.on_upload(lambda _event: forget_upload_acks(self.server))
        self.session.replan()

    @property
    def url(self) -> str:
        host = "localhost" if self.host in ("0.0.0.0", "") else self.host
        return f"http://{host}:{self.server.get_port()}"

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until the newest requested plan is published (for tests and benchmarks)."""
        return self.session.wait_idle(timeout)

    def stop(self) -> None:
        self.device_panel.close()
        self.gizmo.drags.stop()
        self.session.stop()
        self.fix_checker.stop()
        # viser's stop waits up to 6 s for its event loop, which waits on any connection
        # still opening: Chromium keeps a spare idle socket to a page's server, so a
        # Ctrl+C took 6 s after a browser visited. The device is off by now and the port
        # closes at once; the loop's wind-down goes on in a thread of its own.
        # (sys.stdout is the process's: it is redirected here, in the caller, for as long as
        # stop waits, never left to a thread that may outlive it)
        with contextlib.redirect_stdout(sys.stderr):
            stopping = threading.Thread(target=self.server.stop, name="viser-stop", daemon=True)
            stopping.start()
            stopping.join(SERVER_STOP_S)

    # -- re-planner callbacks (worker thread) -------------------------------------
    def _publish(self, result: PlanResult) -> None:
        with self._publish_lock:
            settings = result.plan.display
            if settings is not None and settings != self._shown_settings:
                self._shown_settings = settings
            if result.placed is not self._shown_placed:
                placed = result.placed
                if placed is None:
                    self.view.show_model(None, None)
                else:  # the file's mesh, moved by its placement (sent only when new)
                    mesh = result.design.model.loaded.mesh
                    self.view.show_model(mesh.vertices, mesh.faces, placed.transform)
                self._shown_placed = placed
            self.view.show_plan(result.plan)
            self.labels.show(result.plan)
            self._frame(result)
            selected = self.ctx.selected
            if selected is not None and selected >= len(result.plan.chains):
                self.ctx.select(None)
            else:
                self.view.show_selection(result.plan, selected)
            self.ctx.result_published(result)
        # every message of the new plan is queued: send them now, not at viser's next
        # window (up to 1/60 s later), and let the network thread take the interpreter
        self.server.flush()
        time.sleep(SEND_FIRST_S)
        self._analyse(result)

    def _frame(self, result: PlanResult) -> None:
        """Re-frame the cameras after a load or a display change (not after an edit)."""
        settings = result.plan.display or result.design.settings
        key = (id(result.design.model), settings)
        if key != self._framed:
            self._framed = key
            points = drawn_points(result.plan, settings)
            self.camera.content(points.min(axis=0), points.max(axis=0), points)

    def _analyse(self, result: PlanResult) -> None:
        """The fold-time analysis after the plan is on screen, skipped when newer work waits."""
        if self.session.replanner.pending:
            return
        try:
            analysis = self.pipeline.analyse(result.plan)
        except ChainfoldError as error:
            self.ctx.notify(None, "Could not analyse the fold", str(error), Tone.ERROR)
            self.summary.analysis_failed(result)
            self.fix_checker.worker.request(result)  # the plan's own warnings still checked
            return
        if self.session.replanner.pending:
            return
        updated = self.session.attach_analysis(result, analysis)
        if updated is not None:
            self.ctx.analysis_ready(updated)

    def _failed(self, error: Exception) -> None:
        self.ctx.notify(None, "Could not plan this design", str(error), Tone.ERROR)
        shown = self.session.result
        if shown is not None and shown.analysis is None:
            # the failed design skipped the shown plan's fold analysis (newer work waited):
            # the plan stays on screen, so it is analysed now (its Warnings and fixes follow)
            self._analyse(shown)
        else:
            self.fix_checker.recheck_shown()

    def _busy(self, busy: bool) -> None:
        self.summary.busy(busy)

    def _planning(self, fraction: float, stage: str) -> None:
        self.summary.planning(fraction, stage)
