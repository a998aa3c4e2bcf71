"""The "Fold animation" panel: play / pause, speed, a step slider to scrub, elapsed time.

A daemon thread advances the position while playing and draws every chain in its
partial pose (planner.lattice.kinematics.forward with per-particle phi). A new plan stops
the animation and shows the plan folded. The camera follows the particles that
move (they start a chain's length below the display), unless the user moved it;
at the end, and on *Show folded plan*, it frames the plan again. The step slider
moves by whole runs and the label always says what is drawn.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import viser

from chainfold.app.web.context import AppContext
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.scene.animation import (
    FoldTimeline,
    chain_pose,
    fold_timeline,
    moving_mask,
)
from chainfold.app.web.scene.geometry import chain_colors

__all__ = ["AnimationPanel"]

FRAME_S = 0.1


class AnimationPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        gui = ctx.server.gui
        with gui.add_folder("Fold animation", expand_by_default=False):
            self.play = gui.add_button(
                "Play",
                icon=viser.Icon.PLAYER_PLAY,
                hint="Fold the display run by run from straight, as the device would",
            )
            self.pause = gui.add_button(
                "Pause", icon=viser.Icon.PLAYER_PAUSE, hint="Hold at the current run"
            )
            self.speed = gui.add_slider(
                "Speed (runs/s)", 0.5, 30.0, 0.5, 4.0, hint="Motor runs shown per second"
            )
            self.step = gui.add_slider(
                "Step",
                0.0,
                1.0,
                1.0,
                0.0,
                hint="Scrub: the number of motor runs done (0: every chain straight)",
            )
            self.time = gui.add_markdown("Run 0 of 0")
            self.show_plan = gui.add_button(
                "Show folded plan", hint="Stop the animation and show the plan as planned"
            )
        self._lock = threading.Lock()
        self._playing = False
        self._timeline: FoldTimeline | None = None
        self._result: PlanResult | None = None
        self._position = 0.0
        self.play.on_click(lambda e: self._set_playing(True))
        self.pause.on_click(lambda e: self._set_playing(False))
        self.step.on_update(self._scrubbed)
        self.show_plan.on_click(self._show_plan)
        ctx.on_result(self._new_result)
        ctx.on_analysis(self._new_analysis)
        threading.Thread(target=self._run, name="chainfold-animation", daemon=True).start()

    def _new_result(self, result: PlanResult) -> None:
        timeline = fold_timeline(result.plan, result.analysis)
        with self._lock:
            self._playing = False
            self._result, self._timeline = result, timeline
            self._position = float(timeline.runs)
        self.step.max = max(float(timeline.runs), 1.0)
        self.step.value = float(timeline.runs)
        self._label(float(timeline.runs), folded=True)

    def _new_analysis(self, result: PlanResult) -> None:
        """Run times (and the analysis's fold order) for the elapsed-time label."""
        timeline = fold_timeline(result.plan, result.analysis)
        with self._lock:
            if self._result is None or self._result.generation != result.generation:
                return
            self._result, self._timeline = result, timeline
        self._label(self._position, folded=self._position >= timeline.runs)

    def _set_playing(self, playing: bool) -> None:
        with self._lock:
            if self._timeline is None:
                return
            if playing and self._position >= self._timeline.runs:
                self._position = 0.0
            self._playing = playing

    def _scrubbed(self, event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        s = float(round(self.step.value))
        with self._lock:
            self._playing = False
            self._position = s
            runs = self._timeline.runs if self._timeline is not None else 0
        if s >= runs:
            self._show_plan()  # the end of the fold is the plan: drawn, labelled, framed as such
        else:
            self.draw(s)

    def _show_plan(self, event: viser.GuiEvent | None = None) -> None:
        """Back to the plan as planned: folded, labelled, framed."""
        with self._lock:
            self._playing = False
            result, timeline = self._result, self._timeline
            if timeline is not None:
                self._position = float(timeline.runs)
        if result is None or timeline is None:
            return
        self.ctx.view.show_plan(result.plan)
        self.ctx.view.set_rungs_visible(True)
        if self.ctx.labels is not None:
            self.ctx.labels.show(result.plan)
        if self.ctx.camera is not None:
            self.ctx.camera.reframe()
        self.step.value = float(timeline.runs)
        self._label(float(timeline.runs), folded=True)

    def _label(self, s: float, folded: bool = False) -> None:
        timeline = self._timeline
        if timeline is None:
            return
        if folded:
            self.time.content = f"Run {timeline.runs} of {timeline.runs} — the folded plan"
            return
        text = f"Run {min(int(s), timeline.runs)} of {timeline.runs}"
        elapsed = timeline.elapsed_ms(s)
        if elapsed is not None:
            text += (
                f" — {elapsed / 1000:.1f} s of {timeline.elapsed_ms(timeline.runs) / 1000:.1f} s"
            )
        self.time.content = text

    def draw(self, s: float) -> None:
        """Every chain at animation position s."""
        with self._lock:
            result, timeline = self._result, self._timeline
        if result is None or timeline is None or result.plan.display is None:
            return
        plan = result.plan
        self.ctx.view.set_rungs_visible(False)
        if self.ctx.labels is not None:
            self.ctx.labels.show(None)  # they name the plan's particles, not these poses
        moving = []
        with self.ctx.server.atomic():
            spare = bool(self.ctx.view.options.spare)
            for chain in plan.chains:
                quads = chain_pose(plan, chain.index, timeline.phi(chain.index, s), spare)
                if len(quads) == 0:
                    continue
                moving.append(quads[moving_mask(plan, timeline, chain.index, s, spare)])
                keep = [k for k, role in enumerate(chain.roles) if spare or role != "spare"]
                by = self.ctx.view.options.color_by
                colors = chain_colors(chain, keep, by, plan.edge_length)
                self.ctx.view.show_pose(chain.index, chain.x, quads, colors)
        self._label(s)
        zone = [q[..., 1] for q in moving if len(q)]
        if zone and self.ctx.camera is not None:
            v = np.concatenate([z.ravel() for z in zone])
            self.ctx.camera.follow(float(v.min()), float(v.max()))

    def _run(self) -> None:
        last = time.monotonic()
        while True:
            time.sleep(FRAME_S)
            now = time.monotonic()
            with self._lock:
                playing, timeline = self._playing, self._timeline
                if playing and timeline is not None:
                    self._position = min(
                        self._position + (now - last) * float(self.speed.value),
                        float(timeline.runs),
                    )
                    if self._position >= timeline.runs:
                        self._playing = False
                position = self._position
            last = now
            if playing:
                self.draw(position)
                self.step.value = float(int(position))
                if position >= timeline.runs:
                    self._show_plan()
