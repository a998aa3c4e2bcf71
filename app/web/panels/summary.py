"""The "Summary" panel: model, chains, particles, error, overflows, warnings, fold time."""

from __future__ import annotations

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.panels.guidance import advice_markdown, advise, warning_texts
from chainfold.app.web.panels.replan_progress import ReplanProgress
from chainfold.app.web.panels.summary_text import low_relief, summary_markdown, warnings_label
from chainfold.planner.errors import InputError
from chainfold.planner.ranges import silhouette_depth

#: What the Warnings folder says while the fold analysis of a plan without warnings of
#: its own runs (the analysis may add some).
ANALYSING_LABEL = "Warnings: the fold is being checked"
ANALYSING = "The fold is being analysed; its warnings, if any, follow."

__all__ = ["SummaryPanel"]


class SummaryPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Summary") as self.folder:
            self.text = gui.add_markdown("Planning...")
            self.raise_silhouette = gui.add_button(
                "Raise its silhouette",
                hint="The model is flat face-on and shows nothing: plan its outline raised "
                "off the wall instead (the Model panel's Silhouette depth)",
            )
            self.replan = ReplanProgress(gui)
            with gui.add_folder("Warnings", expand_by_default=False) as self.warnings_folder:
                self.warnings = gui.add_markdown("")
        self.warnings_folder.visible = False
        self.raise_silhouette.visible = False
        self._suggested: float | None = None
        self._waiting = False  # the folder holds only "the fold is being checked"
        self.raise_silhouette.on_click(self._raise)
        ctx.on_result(self.show)
        ctx.on_analysis(self.show)
        ctx.on_fixes(self.show)  # a kind's fix is shown once checked (panels.fixes)

    def busy(self, busy: bool) -> None:
        """Re-planning started (True) or the queue ran empty (False)."""
        if busy:
            self.replan.start()
        else:
            self.replan.stop()

    def planning(self, fraction: float, stage: str) -> None:
        """How far the running re-plan is (planner stages' progress callback)."""
        self.replan.report(fraction, stage)

    def show(self, result: PlanResult) -> None:
        if result.analysis is None:
            self.replan.stop()  # the plan is on screen
        self.text.content = summary_markdown(
            self.ctx.design_name(result.design), result.plan, result.analysis
        )
        self._offer(result)
        texts = warning_texts(result.plan, result.analysis)
        advice = advise(texts)
        self._waiting = False
        if advice:
            self.warnings.content = advice_markdown(advice, check=self.ctx.fixes_of(result))
            self.warnings_folder.label = warnings_label(texts, advice)
        elif result.analysis is None and self.warnings_folder.visible:
            # the fold's own warnings follow with its analysis: hiding the folder now would
            # fold it shut under a user who opened it (viser rebuilds a hidden folder closed)
            self.warnings.content = ANALYSING
            self.warnings_folder.label = ANALYSING_LABEL
            self._waiting = True
            return
        self.warnings_folder.visible = bool(advice)

    def analysis_failed(self, result: PlanResult) -> None:
        """The fold analysis of the plan on screen failed: the folder holds the plan's
        own warnings, or goes (no analysis is coming)."""
        if self._waiting:
            self._waiting = False
            self.warnings_folder.visible = False

    def _offer(self, result: PlanResult) -> None:
        """Offer the silhouette relief the low-relief warning suggests (a model flat face-on)."""
        warning = low_relief(result.plan)
        fields = getattr(warning, "fields", {})
        depth = fields.get("suggest") if fields.get("flat") else None
        if fields.get("silhouette") is not None:
            depth = None  # already on: the warning asks for more depth, the field sets it
        self._suggested = depth
        if depth is not None:
            self.raise_silhouette.label = f"Raise its silhouette ({depth:g} mm)"
        self.raise_silhouette.visible = depth is not None

    def _raise(self, event) -> None:
        depth = self._suggested
        if depth is None or self.ctx.session.design.model is None:
            return
        s = self.ctx.session.design.settings
        try:
            silhouette_depth(s.particles_per_chain, s.edge_length).check(depth)
        except InputError as error:
            self.ctx.notify(event.client, "Silhouette not raised", str(error), Tone.ERROR)
            return
        self.ctx.session.change(lambda d: d.with_silhouette(depth))
        self.ctx.design_replaced()  # the Model panel's Silhouette field shows it
