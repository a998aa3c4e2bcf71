"""The "Chain inspector": pick a chain (dropdown, or click it in the scene) and see its figures.

The selected chain is highlighted in the scene with its lattice, curve and
particle outlines (SceneView.show_selection); the panel lists its status,
particles used, error and warnings.

The folder starts folded; a chain picked in the scene opens it. viser 1.1.1 has no call
that opens a folder: its client reads ``expand_by_default`` once, when the folder is
created, and keeps the open state in the browser (an update of the prop is ignored). So
the panel builds its folder again, open, at the same place (its ``order``), with the same
choice and text, whenever a chain is clicked in the scene (AppContext.pick), the chain
already selected included.
"""

from __future__ import annotations

import threading

import viser

from chainfold.app.web.context import AppContext
from chainfold.app.web.design.session import PlanResult
from chainfold.planner.plan_model import ChainPlan

__all__ = ["InspectorPanel", "chain_markdown"]

NONE = "none"
PICK = "Pick a chain here or click one in the scene."


def chain_markdown(chain: ChainPlan) -> str:
    """The figures of one chain as Markdown."""
    folded = chain.folded_count
    curve = chain.curve_particles if chain.curve_particles is not None else folded
    sides = sum(
        1 for f, r in zip(chain.folds, chain.roles, strict=True) if f == "L" and r == "curve"
    )
    lines = [
        f"**Chain {chain.index}** at x = {chain.x:.1f} mm — {chain.status}",
        "",
        f"Particles: {curve} on the curve, {folded} folded, {len(chain.folds)} in all",
        "",
        f"Curve particles L / R: {sides} / {curve - sides if chain.status == 'ok' else '-'}",
        "",
        f"Error: {chain.error_mm:.2f} mm",
    ]
    if chain.follows == "seen_region":
        lines += [
            "",
            "Follows its **seen region** (its section with everything behind it filled): "
            "its full outline overflows; the error is still the true section's",
        ]
    if chain.warnings:
        lines += ["", "Warnings:"] + [f"- {w}" for w in chain.warnings]
    return "\n".join(lines)


class InspectorPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        self._lock = threading.Lock()  # the folder and its handles are replaced together
        self.folder = None
        self._build(expanded=False, options=[NONE], value=NONE, text=PICK)
        ctx.on_result(self._result)
        ctx.on_selection(self._selected)
        ctx.on_pick(self._picked)

    def _build(self, expanded: bool, options, value: str, text: str) -> None:
        """(Re)create the folder with its choice and text; the old one goes."""
        gui = self.ctx.server.gui
        old = self.folder
        order = old.order if old is not None else None
        if old is not None:
            old.remove()
        with gui.add_folder(
            "Chain inspector", expand_by_default=expanded, order=order
        ) as self.folder:
            self.choice = gui.add_dropdown(
                "Chain",
                options=options,
                initial_value=value,
                hint="The chain to outline with its lattice and curve (or click one in the scene)",
            )
            self.text = gui.add_markdown(text)
        self.choice.on_update(self._chosen)

    def _chosen(self, event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        value = self.choice.value
        self.ctx.select(None if value == NONE else int(value))

    def _result(self, result: PlanResult) -> None:
        options = [NONE] + [str(c.index) for c in result.plan.chains]
        with self._lock:
            if tuple(options) != tuple(self.choice.options):
                self.choice.options = options
            self._show(self.ctx.selected, result)

    def _selected(self, index: int | None) -> None:
        with self._lock:
            self.choice.value = NONE if index is None else str(index)
            self._show(index, self.ctx.session.result)

    def _picked(self, index: int) -> None:
        """A chain clicked in the scene (selected already): the folder opens showing it."""
        with self._lock:
            self._build(True, self.choice.options, self.choice.value, self.text.content)

    def _show(self, index: int | None, result: PlanResult | None) -> None:
        if result is None or index is None or index >= len(result.plan.chains):
            self.text.content = PICK
            return
        self.text.content = chain_markdown(result.plan.chains[index])
