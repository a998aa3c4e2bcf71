"""The one design a server works on: history, the newest plan, and the background re-plan.

GUI callbacks (on viser's thread pool, overlapping) call ``change``/``undo``/``redo``;
those update the history under a lock and hand the new snapshot to the
``Replanner``. The worker plans it and ``publish`` (set by the app) shows it.
``result`` is always the newest published plan together with the design it came from.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from chainfold.app.web.design.replanner import Replanner
from chainfold.app.web.design.state import History
from chainfold.planner.display.design import Design
from chainfold.planner.display.stages import PlacedModel
from chainfold.planner.mechanics.analysis import Analysis
from chainfold.planner.plan_model import DisplayPlan

__all__ = ["PlanResult", "Session"]


@dataclass(frozen=True)
class PlanResult:
    """A plan and everything shown with it, computed from one design snapshot.

    placed : the placed model, or None without a model.
    curves : the chains' edited target curves, C arrays (m, 2) in (u, v).
    timings_ms : how long each step took (for the summary and the benchmark).
    analysis : the fold-time analysis, once it has run (after the plan is shown).
    """

    design: Design
    plan: DisplayPlan
    placed: PlacedModel | None = None
    curves: tuple = ()
    timings_ms: dict | None = None
    analysis: Analysis | None = None
    generation: int = 0


class Session:
    """History + re-planner for one design; every method is safe from any thread."""

    def __init__(
        self,
        initial: Design,
        compute: Callable[[Design], PlanResult],
        publish: Callable[[PlanResult], None],
        on_error: Callable[[Exception], None],
        on_busy: Callable[[bool], None] | None = None,
    ) -> None:
        self._lock = threading.RLock()
        self._history = History(initial)
        #: called (no arguments, outside the lock) when a finished drag is recorded: the
        #: history changed though the design, and so the plan, did not (Undo's label)
        self.history_listeners: list[Callable[[], None]] = []
        self._result: PlanResult | None = None
        self._publish = publish
        self._on_error = on_error
        self.replanner: Replanner[Design, PlanResult] = Replanner(
            compute, self._published, self._failed, on_busy
        )

    # -- reading --------------------------------------------------------------
    @property
    def design(self) -> Design:
        with self._lock:
            return self._history.current

    @property
    def result(self) -> PlanResult | None:
        with self._lock:
            return self._result

    @property
    def can_undo(self) -> bool:
        with self._lock:
            return self._history.can_undo

    @property
    def can_redo(self) -> bool:
        with self._lock:
            return self._history.can_redo

    def neighbours(self) -> tuple[Design | None, Design, Design | None]:
        """(what Undo goes back to, the current design, what Redo goes to), one snapshot."""
        with self._lock:
            h = self._history
            return h.previous, h.current, h.following

    # -- changing -------------------------------------------------------------
    def change(self, update: Callable[[Design], Design], record: bool = True) -> Design:
        """Apply ``update`` to the current design and re-plan. ``update`` may raise
        (InputError for a bad value): then nothing changes and the error propagates.

        ``record=False`` changes the current snapshot without an undo entry (a live drag).
        """
        with self._lock:
            current = self._history.current
            design = update(current)
            if design == current:
                return current
            if record:
                self._history.push(design)
            else:
                self._history.replace_current(design)
            self.replanner.request(design)
            return design

    def commit(self, before: Design) -> None:
        """Record a finished live drag: one undo entry from ``before`` to the current design."""
        with self._lock:
            current = self._history.current
            self._history.replace_current(before)
            self._history.push(current)
        for listener in self.history_listeners:
            listener()

    def undo(self) -> Design | None:
        with self._lock:
            design = self._history.undo()
            if design is not None:
                self.replanner.request(design)
            return design

    def redo(self) -> Design | None:
        with self._lock:
            design = self._history.redo()
            if design is not None:
                self.replanner.request(design)
            return design

    def replan(self) -> int:
        """Plan the current design again (start-up); returns the request's generation."""
        with self._lock:
            return self.replanner.request(self._history.current)

    def attach_analysis(self, result: PlanResult, analysis: Analysis) -> PlanResult | None:
        """The result with its analysis, stored if it is still the newest (else None)."""
        with self._lock:
            if self._result is None or self._result.generation != result.generation:
                return None
            self._result = PlanResult(**{**result.__dict__, "analysis": analysis})
            return self._result

    def wait_idle(self, timeout: float | None = None) -> bool:
        return self.replanner.wait_idle(timeout)

    def stop(self) -> None:
        self.replanner.stop()

    # -- worker side ----------------------------------------------------------
    def _published(self, result: PlanResult, generation: int) -> None:
        result = PlanResult(**{**result.__dict__, "generation": generation})
        with self._lock:
            self._result = result
        self._publish(result)

    def _failed(self, error: Exception, generation: int) -> None:
        self._on_error(error)
