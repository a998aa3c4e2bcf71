"""Undo/redo history over design snapshots (planner.display.design.Design).

Snapshots share what did not change, so a step costs little, except a model: each loaded
model holds its mesh and its file's bytes (hundreds of MB for a big upload). The history
therefore reaches back through at most ``models`` models (the current one included); a
step further back, into an older model, is forgotten, and that model's memory is
returned once nothing else holds it (docs/app.md, the Edit panel).

No viser, no threads here.
"""

from __future__ import annotations

from chainfold.planner.display.design import Design

__all__ = ["History"]


class History:
    """Undo/redo over snapshots; pushing after an undo drops the redo branch."""

    def __init__(self, initial: Design, limit: int = 500, models: int = 3) -> None:
        self._past: list[Design] = []
        self._current = initial
        self._future: list[Design] = []
        self._limit = limit
        self._models = models

    @property
    def current(self) -> Design:
        return self._current

    @property
    def can_undo(self) -> bool:
        return bool(self._past)

    @property
    def can_redo(self) -> bool:
        return bool(self._future)

    @property
    def previous(self) -> Design | None:
        """The design Undo goes back to, or None."""
        return self._past[-1] if self._past else None

    @property
    def following(self) -> Design | None:
        """The design Redo goes forward to, or None."""
        return self._future[-1] if self._future else None

    def push(self, design: Design) -> bool:
        """Make ``design`` current; False (nothing recorded) when it equals the current one."""
        if design == self._current:
            return False
        self._past.append(self._current)
        del self._past[: -self._limit]
        self._current = design
        self._future.clear()
        self._forget_old_models()
        return True

    def _forget_old_models(self) -> None:
        """Drop the steps back into models older than the newest ``models`` ones."""
        kept = set() if self._current.model is None else {self._current.model}
        for i in range(len(self._past) - 1, -1, -1):
            model = self._past[i].model
            if model is None or model in kept:
                continue
            if len(kept) >= self._models:
                del self._past[: i + 1]
                return
            kept.add(model)

    def replace_current(self, design: Design) -> None:
        """Change the current snapshot without a history entry (live drags before release)."""
        self._current = design

    def undo(self) -> Design | None:
        if not self._past:
            return None
        self._future.append(self._current)
        self._current = self._past.pop()
        return self._current

    def redo(self) -> Design | None:
        if not self._future:
            return None
        self._past.append(self._current)
        self._current = self._future.pop()
        return self._current
