"""The "Forces" panel: F_w per motor run of the selected chain against the strap limit,
and the chains that cannot fold outlined in the scene."""

from __future__ import annotations

import threading

import numpy as np

from chainfold.app.web.context import AppContext
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.panels.forces_chart import blocked_chain_boxes, force_series, force_summary
from chainfold.app.web.scene.legend import ALERT_COLOR
from chainfold.planner.files import bundled_profiles
from chainfold.planner.mechanics.paper_model import thread_force_limit_n
from chainfold.planner.mechanics.verdict import thread_verdict

__all__ = ["ForcesPanel"]

OUTLINE_ROOT = "/forces/blocked"
OUTLINE_COLOR = ALERT_COLOR


class ForcesPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Forces", expand_by_default=False):
            self.text = gui.add_markdown(force_summary(None, None))
            self.chart = gui.add_uplot(
                data=(np.array([1.0, 2.0]), np.zeros(2), np.zeros(2)),
                series=(
                    {"label": "motor run"},
                    {"label": "F_w [N]", "stroke": "#3b7dd8", "width": 2},
                    {"label": "strap limit [N]", "stroke": "#d62020", "dash": [6, 4]},
                ),
                title="Thread force at unlock per motor run",
                scales={"x": {"time": False}},
                axes=({"label": "motor run"}, {"label": "F_w [N]"}),
                aspect=1.6,
            )
        self._outlined: list[tuple[str, tuple, tuple]] = []  # (name, centre, size) drawn
        self._outline_lock = threading.Lock()
        ctx.on_analysis(self.show)
        ctx.on_selection(lambda _index: self._refresh())

    def _refresh(self) -> None:
        result = self.ctx.session.result if self.ctx.session else None
        if result is not None:
            self.show(result)

    def show(self, result: PlanResult) -> None:
        analysis = result.analysis
        series = force_series(analysis, self.ctx.selected)
        others = []
        if analysis is not None and result.plan is not None:  # the other straps, side by side
            limit = analysis.thread_force_limit_n
            others = [
                thread_verdict(result.plan, analysis, p)
                for p in bundled_profiles()
                if abs(thread_force_limit_n(p) - limit) > 1e-9
            ]
        name = self.ctx.profile.name if self.ctx.profile is not None else ""
        self.text.content = force_summary(analysis, series, others, name)
        if series is not None:
            self.chart.data = (series.runs, series.force_n, series.limit_n)
        self._outline(result)

    def _outline(self, result: PlanResult) -> None:
        """Outline the chains that cannot fold; outlines as drawn already are left as they
        are (an analysis follows every plan, and a selection shows the panel again: removed
        and drawn again, they would flicker in the scene under the user)."""
        boxes = [
            (f"{OUTLINE_ROOT}/{index:03d}", tuple(map(float, centre)), tuple(map(float, size)))
            for index, centre, size in blocked_chain_boxes(result.plan, result.analysis)
        ]
        scene = self.ctx.server.scene
        with self._outline_lock:  # (the analysis's thread and a selection's)
            if boxes == self._outlined:
                return
            for name, _, _ in self._outlined:
                scene.remove_by_name(name)
            for name, centre, size in boxes:
                scene.add_box(
                    name,
                    color=OUTLINE_COLOR,
                    dimensions=size,
                    position=centre,
                    wireframe=True,
                    cast_shadow=False,
                    receive_shadow=False,
                )
            self._outlined = boxes
