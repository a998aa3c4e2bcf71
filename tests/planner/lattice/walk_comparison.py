"""Compare chainfold.planner.plan_curve with the reference walker on one curve."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from reference_walk import ReferenceDegenerate, ReferenceRejection, reference_plan

from chainfold.planner import plan_curve
from chainfold.planner.errors import PlanningError

#: Keywords that name each rejection in the reference's and in the planner's messages.
_REJECTION_WORDS = (
    ("first_segment", ("first segment",)),
    ("reversal", ("reverses",)),
    ("above_rung", ("above the rung",)),
    ("higher", ("higher than the first", "above the first")),
    ("too_few", ("fewer than 2", "at least 2")),
    ("not_finite", ("nan", "finite")),
    ("edge", ("edge length",)),
)


def rejection_kind(error: Exception) -> str:
    text = str(error).lower()
    for kind, words in _REJECTION_WORDS:
        if any(word in text for word in words):
            return kind
    return f"unknown: {error}"


@dataclass(frozen=True)
class Comparison:
    """What happened to one curve: outcome 'planned', 'rejected' or 'degenerate'."""

    outcome: str
    mismatch: str | None = None
    particles: int = 0


def compare(points: np.ndarray, edge_length: float) -> Comparison:
    """Plan with both walkers; mismatch describes the first difference, None when they agree."""
    try:
        expected = reference_plan(points, edge_length)
    except ReferenceDegenerate:
        return Comparison("degenerate")
    except ReferenceRejection as error:
        return _compare_rejection(points, edge_length, error)
    try:
        got = plan_curve(points, edge_length)
    except PlanningError as error:
        return Comparison("planned", f"reference plans {''.join(expected.folds)!r}, fast: {error}")
    folds_expected, folds_got = "".join(expected.folds), "".join(got.folds)
    if folds_expected != folds_got:
        return Comparison("planned", f"folds: reference {folds_expected!r}, fast {folds_got!r}")
    triangles = np.asarray(got.triangles)
    if triangles.shape != expected.triangles.shape or not np.allclose(
        triangles, expected.triangles, rtol=0, atol=1e-9 * edge_length * (1 + len(triangles))
    ):
        return Comparison("planned", "triangles differ (folds agree)")
    # The planner's cells are the floors of (i, j, k) = (p, y, q) in the reference's notation.
    a, b, r = expected.end_cell
    if tuple(int(c) for c in got.end_cell) != (a, r, b):
        return Comparison("planned", f"end cell: reference {(a, r, b)}, fast {tuple(got.end_cell)}")
    return Comparison("planned", None, len(folds_got))


def _compare_rejection(points, edge_length, reference_error) -> Comparison:
    want = rejection_kind(reference_error)
    try:
        got = plan_curve(points, edge_length)
    except PlanningError as error:
        have = rejection_kind(error)
        if have != want:
            return Comparison("rejected", f"rejection: reference {want}, fast {have} ({error})")
        return Comparison("rejected")
    return Comparison(
        "rejected", f"reference rejects ({reference_error}), fast plans {''.join(got.folds)!r}"
    )


def describe(points, edge_length, comparison: Comparison) -> str:
    """A failing case as text that can be pasted into a test."""
    pts = np.array2string(np.asarray(points), separator=", ", precision=17, max_line_width=200)
    return f"{comparison.mismatch}\n  edge_length={edge_length!r}\n  points={pts}"
