"""Checked fixes in the app: the fix of a warning is offered only after a dry run shows it
helps (planner.display.fix_check), with its figures and an Apply button.

``FixChecker`` runs the check in the background once the plan and its fold analysis are
shown and the design has stayed so for ``SETTLE_S`` (never on viser's event loop): a
coalescing worker (design.replanner) whose newest request wins, and whose running check
stops within one chain's work once a newer design is asked for. Its dry runs plan with
the app's own pipeline (the same caches, so Apply re-plans the checked design from
them). ``FixPanel`` shows the result in the Summary:
"Fix: Raise Particles per chain to 175: overflows 5 → 0, front miss 66 → 40 mm
(checked)" and [Apply], or "No checked fix found; try: …".
"""

from __future__ import annotations

import threading
import time

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.app.web.design.replanner import Replanner
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.panels.fit_text import one_fix
from chainfold.app.web.panels.guidance import (
    advise,
    checked_fix_text,
    fix_groups,
    warning_texts,
)
from chainfold.planner.display.fix_check import CHECKED_KINDS, Budget, FixCheck, checked_fixes
from chainfold.planner.errors import InputError

__all__ = ["FixChecker", "FixPanel", "SLOTS"]

#: Checked fixes shown at once (one per kind of warning, in the guidance's order).
SLOTS = 3
#: The longest change an Apply button names (a longer one: "Apply the fix above").
LABEL = 36
#: Seconds the shown design must stay as it is before its dry runs start: a user who
#: changes a setting is likely to change it again, and a change that meets no dry run
#: plans alone on the machine (docs/app.md "Checked fixes").
SETTLE_S = 0.4


class _Stale(Exception):
    """Raised by a dry run's progress callback to stop it: a newer design was asked for."""


class FixChecker:
    """Checks the fixes of every shown plan in the background; ``ctx.fixes_ready`` tells
    the panels. Create it before the panels that show fixes, so that a new plan reads
    "being checked" from the first moment it is on screen."""

    def __init__(
        self,
        ctx: AppContext,
        pipeline: MeshPipeline,
        budget: Budget | None = None,
        settle_s: float = SETTLE_S,
    ):
        self.ctx = ctx
        self.pipeline = pipeline
        self.budget = budget or Budget()
        self.settle_s = settle_s
        self.worker: Replanner[PlanResult, tuple] = Replanner(
            self._check, self._publish, self._failed, name="chainfold-fix-check"
        )
        ctx.on_result(lambda result: ctx.checking_fixes(result))
        ctx.on_analysis(self.worker.request)

    def stop(self) -> None:
        self.worker.stop()

    def wait_idle(self, timeout: float | None = None) -> bool:
        return self.worker.wait_idle(timeout)

    def _stale(self, result: PlanResult) -> bool:
        """A newer check waits, or a newer design was asked for (waiting or being planned),
        or the shown plan is no longer this one."""
        session = self.ctx.session
        shown = session.result
        newest = session.replanner.latest_generation
        newer_asked = newest != result.generation and newest != session.replanner.failed_generation
        return (
            self.worker.pending
            or newer_asked  # (a newer design that failed to plan leaves this plan shown)
            or shown is None
            or shown.generation != result.generation
        )

    def recheck_shown(self) -> None:
        """Check the fixes of the plan on screen again if its check never finished (a newer
        design stopped it and then failed to plan, so this plan stays shown)."""
        shown = self.ctx.session.result
        if shown is not None and self.ctx.fixes_of(shown) is True:
            self.worker.request(shown)

    def _settled(self, result: PlanResult) -> bool:
        """Wait until ``result``'s design has been shown for ``settle_s`` unchanged (True),
        or until it is stale (False), looking every 20 ms."""
        end = time.monotonic() + self.settle_s
        while not self._stale(result):
            left = end - time.monotonic()
            if left <= 0:
                return True
            time.sleep(min(left, 0.02))
        return False

    def _check(self, result: PlanResult) -> tuple[PlanResult, FixCheck]:
        def progress(fraction: float, stage: str) -> None:
            # a dry run stops within one chain's work once stale: the user's re-plan goes
            # first (every stage of the planner reports per chain)
            if self._stale(result):
                raise _Stale

        if not self._settled(result):
            return result, FixCheck(result.design, (), 0, 0.0, cancelled=True)
        try:
            check = checked_fixes(
                result.design,
                result.plan,
                lambda design: self.pipeline.compute(design, progress).plan,
                self.budget,
                notices=warning_texts(result.plan, result.analysis),
                analyse=lambda plan: self.pipeline.analyse(plan).problems,
                cancelled=lambda: self._stale(result),
            )
        except _Stale:
            check = FixCheck(result.design, (), 0, 0.0, cancelled=True)
        except Exception as error:  # the plan stays shown: its fixes read as unchecked
            self._failed(error, 0)
            check = FixCheck(result.design, (), 0, 0.0)
        return result, check

    def _publish(self, done: tuple[PlanResult, FixCheck], generation: int) -> None:
        result, check = done
        if not check.cancelled and not self._stale(result):
            self.ctx.fixes_ready(result, check)

    def _failed(self, error: Exception, generation: int) -> None:
        self.ctx.notify(None, "Could not check the fixes", str(error), Tone.ERROR)


class FixPanel:
    """The checked fixes in the Summary folder (``folder``), each with an Apply button."""

    def __init__(self, ctx: AppContext, folder: viser.GuiFolderHandle, before=None) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        order = (before.order - 0.5) if before is not None else None
        with folder:
            self.status = gui.add_markdown("", order=order)
            self.slots = []
            for k in range(SLOTS):
                at = None if order is None else order + 0.01 * (2 * k + 1)
                text = gui.add_markdown("", order=at)
                button = gui.add_button(
                    "Apply",
                    color="green",
                    hint="Apply the change above: its dry run showed that it helps (one undo step)",
                    order=None if at is None else at + 0.01,
                )
                text.visible = button.visible = False
                button.on_click(lambda event, k=k: self._apply(event, k))
                self.slots.append((text, button))
        self.status.visible = False
        self._fixes: list = []  # (FixCheck, Trial) per shown slot
        self._lock = threading.Lock()  # a new plan (re-planner) and a check (its worker)
        ctx.on_result(self._planned)
        ctx.on_fixes(self.show)

    def _planned(self, result: PlanResult) -> None:
        """A new plan is on screen: its fixes are being checked."""
        with self._lock:
            self._show_checking(result)

    def _show_checking(self, result: PlanResult) -> None:
        self._fixes = []
        for text, button in self.slots:
            text.visible = button.visible = False
        kinds = {a.code for a in advise(warning_texts(result.plan))} & CHECKED_KINDS
        self.status.content = "**Fix:** being checked by a dry run..."
        self.status.visible = bool(kinds)

    def show(self, result: PlanResult) -> None:
        """The check of the shown plan is done: its fixes, or what to try."""
        with self._lock:
            shown = self.ctx.session.result
            check = self.ctx.fixes_of(result)
            current = shown is not None and shown.generation == result.generation
            if isinstance(check, FixCheck) and current:
                self._show_fixes(result, check)

    def _show_fixes(self, result: PlanResult, check: FixCheck) -> None:
        fixes = fix_groups(check)[:SLOTS]
        self._fixes = [(check, group[0].fix) for group in fixes]
        for k, (text, button) in enumerate(self.slots):
            if k < len(fixes):
                first, *also = fixes[k]
                line = checked_fix_text(first.kind, first.before, first.fix, *also)
                text.content = f"**Fix:** {line}"
                label = first.fix.candidate.label
                button.label = f"Apply: {label}" if len(label) <= LABEL else "Apply the fix above"
            text.visible = button.visible = k < len(fixes)
        codes = {a.code for a in advise(warning_texts(result.plan, result.analysis))}
        if fixes or not codes & CHECKED_KINDS:
            self.status.visible = False
            return
        hint = one_fix(result.plan)
        self.status.content = (
            "**No checked fix found**"
            + (f"; try: {hint}" if hint else "")
            + (" (the Warnings say what each change did)")
        )
        self.status.visible = True

    def _apply(self, event: viser.GuiEvent, k: int) -> None:
        if k >= len(self._fixes):
            return
        check, trial = self._fixes[k]
        session = self.ctx.session

        def update(design):
            if design != check.design:
                raise InputError("the design changed since this fix was checked")
            return trial.design

        try:
            session.change(update)
        except InputError as error:
            self.ctx.notify(event.client, "Fix not applied", str(error), Tone.ERROR)
            return
        self.ctx.design_replaced()
        self.ctx.notify(event.client, "Fix applied", trial.candidate.label, Tone.SUCCESS)
