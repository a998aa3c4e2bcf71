"""What every panel shares: the server, the session, the scene, the selection, notifications,
upload limits.

Panels get one ``AppContext`` and register ``on_result`` (a plan was published)
and ``on_design`` (the design was replaced by undo/redo/open, so GUI fields must
show it again) listeners; the app calls them. The selection is the one piece of
view state several panels change, so it lives here too.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from enum import StrEnum

import viser

from chainfold.app.web.design.session import PlanResult, Session
from chainfold.app.web.scene.view import SceneView
from chainfold.app.web.upload_limits import UploadLimits

__all__ = ["AppContext", "Tone"]


class Tone(StrEnum):
    """How a notification looks."""

    INFO = "info"
    SUCCESS = "success"
    ERROR = "error"


_COLORS = {Tone.INFO: "blue", Tone.SUCCESS: "green", Tone.ERROR: "red"}


class AppContext:
    """Shared by all panels; thread-safe."""

    def __init__(self, server: viser.ViserServer, view: SceneView) -> None:
        self.server = server
        self.view = view
        self.uploads = UploadLimits(server)  # size limits checked while a file arrives
        self.session: Session | None = None  # set by the app right after construction
        self.camera = None  # scene.camera.CameraDirector, set by the app
        self.labels = None  # scene.labels.SceneLabels, set by the app
        self.profile = None  # the HardwareProfile every plan is checked against, set by the app
        self._lock = threading.Lock()
        self._selected: int | None = None
        self._result_listeners: list[Callable[[PlanResult], None]] = []
        self._design_listeners: list[Callable] = []
        self._selection_listeners: list[Callable[[int | None], None]] = []
        self._pick_listeners: list[Callable[[int], None]] = []
        self._analysis_listeners: list[Callable[[PlanResult], None]] = []
        self._fix_listeners: list[Callable[[PlanResult], None]] = []
        self._fixes: tuple[int, object] | None = None  # (generation, FixCheck or True)
        self._imported: dict[int, tuple[object, str]] = {}

    # -- where a design came from ------------------------------------------------
    def imported(self, design, name: str) -> None:
        """Remember that ``design`` (no model, its curves as edits) came from plan file ``name``."""
        if design.edits:
            first = design.edits[0]
            with self._lock:
                self._imported[id(first)] = (first, name)

    def design_name(self, design) -> str | None:
        """The model's file name, "NAME (imported plan, no model)", or None.

        An imported plan's curves are the design's first edits; later edits and undo
        keep those objects, so the name follows the design through them.
        """
        if design.model is not None:
            return design.model.name
        if not design.edits:
            return None
        with self._lock:
            entry = self._imported.get(id(design.edits[0]))
        if entry is None or entry[0] is not design.edits[0]:
            return None
        return f"{entry[1]} (imported plan, no model)"

    # -- listeners --------------------------------------------------------------
    def on_result(self, func: Callable[[PlanResult], None]) -> Callable[[PlanResult], None]:
        self._result_listeners.append(func)
        return func

    def on_analysis(self, func: Callable[[PlanResult], None]) -> Callable[[PlanResult], None]:
        """``func(result)`` when the fold-time analysis of a shown plan is ready."""
        self._analysis_listeners.append(func)
        return func

    def analysis_ready(self, result: PlanResult) -> None:
        for listener in self._analysis_listeners:
            listener(result)

    def on_fixes(self, func: Callable[[PlanResult], None]) -> Callable[[PlanResult], None]:
        """``func(result)`` when the fix check of a shown plan is done (panels.fixes)."""
        self._fix_listeners.append(func)
        return func

    def checking_fixes(self, result: PlanResult) -> None:
        """The fixes of ``result`` are being checked (``fixes_of`` says True until done)."""
        with self._lock:
            self._fixes = (result.generation, True)

    def fixes_ready(self, result: PlanResult, check) -> None:
        """The fix check of ``result`` is done (dropped when a newer plan is shown)."""
        with self._lock:
            if self._fixes is not None and self._fixes[0] > result.generation:
                return
            self._fixes = (result.generation, check)
        for listener in self._fix_listeners:
            listener(result)

    def fixes_of(self, result: PlanResult):
        """The FixCheck of ``result`` (planner.display.fix_check), True while it runs, or
        None (no checker, or a check of another plan)."""
        with self._lock:
            fixes = self._fixes
        return fixes[1] if fixes is not None and fixes[0] == result.generation else None

    def on_design(self, func: Callable) -> Callable:
        self._design_listeners.append(func)
        return func

    def on_selection(self, func: Callable[[int | None], None]) -> Callable[[int | None], None]:
        self._selection_listeners.append(func)
        return func

    def result_published(self, result: PlanResult) -> None:
        for listener in self._result_listeners:
            listener(result)

    def design_replaced(self) -> None:
        """Tell the panels that the design changed outside their own fields."""
        design = self.session.design
        for listener in self._design_listeners:
            listener(design)

    # -- selection ----------------------------------------------------------------
    @property
    def selected(self) -> int | None:
        with self._lock:
            return self._selected

    def select(self, index: int | None) -> None:
        with self._lock:
            if index == self._selected:
                return
            self._selected = index
        result = self.session.result if self.session else None
        self.view.show_selection(result.plan if result else None, index)
        for listener in self._selection_listeners:
            listener(index)

    def on_pick(self, func: Callable[[int], None]) -> Callable[[int], None]:
        """``func(index)`` when a chain is clicked in the scene (the inspector opens)."""
        self._pick_listeners.append(func)
        return func

    def pick(self, index: int) -> None:
        """A chain clicked in the scene: select it, and tell the panels that show it."""
        self.select(index)
        for listener in self._pick_listeners:
            listener(index)

    # -- notifications -----------------------------------------------------------
    def notify(
        self,
        client: viser.ClientHandle | None,
        title: str,
        body: str,
        tone: Tone = Tone.INFO,
        loading: bool = False,
        seconds: float | None = None,
    ) -> list[viser.NotificationHandle]:
        """Show a notification to ``client``, or to every client when it is None."""
        if seconds is None and not loading:
            seconds = 10.0 if tone is Tone.ERROR else 4.0
        clients = [client] if client is not None else list(self.server.get_clients().values())
        return [
            c.add_notification(
                title,
                body,
                loading=loading,
                with_close_button=True,
                auto_close_seconds=seconds,
                color=_COLORS[tone],
            )
            for c in clients
        ]
