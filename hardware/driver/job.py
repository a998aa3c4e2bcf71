"""The job runner: a plan's schedule run by run, with progress, pause, abort and resume.

Pause and abort are ``threading.Event`` objects the caller sets from any thread;
both are honoured between runs (a run in progress completes, so the display is
never left half-folded). ``FoldJob.run`` may be called again after an abort or
an error: it resumes after the last completed run.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from chainfold.hardware.driver.operations import FoldTiming, fold_operation
from chainfold.hardware.driver.plan_runs import plan_runs
from chainfold.hardware.driver.rig import Rig
from chainfold.hardware.errors import JobAborted, PlanMismatch
from chainfold.planner.plan_model import DisplayPlan

__all__ = ["JobState", "JobProgress", "FoldJob"]


class JobState(StrEnum):
    READY = "ready"
    RUNNING = "running"
    PAUSED = "paused"
    ABORTED = "aborted"
    FAILED = "failed"
    DONE = "done"


@dataclass(frozen=True)
class JobProgress:
    """Where a job stands; ``time_ms`` sums the device-clock time of its completed runs."""

    state: JobState
    completed_runs: int
    total_runs: int
    time_ms: float
    last: FoldTiming | None = None
    message: str = ""

    @property
    def fraction(self) -> float:
        return self.completed_runs / self.total_runs if self.total_runs else 1.0


class FoldJob:
    """One plan on one connected display."""

    def __init__(
        self,
        rig: Rig,
        plan: DisplayPlan,
        on_progress: Callable[[JobProgress], None] | None = None,
        pause: threading.Event | None = None,
        abort: threading.Event | None = None,
    ) -> None:
        self.rig = rig
        self.plan = plan
        self.runs = plan_runs(plan, rig.chains)
        for run in self.runs:
            for j, folds in run.items():
                for i, _ in folds:
                    if rig.chains[j].states[i] != "S":
                        raise PlanMismatch(
                            f"particle {i} of chain {j} is already folded; unfold first"
                        )
        self.on_progress = on_progress
        self.pause = pause or threading.Event()
        self.abort = abort or threading.Event()
        self.completed = 0
        self.timings: list[FoldTiming] = []
        self.progress = JobProgress(JobState.READY, 0, len(self.runs), 0.0)

    def _report(self, state: JobState, message: str = "") -> None:
        self.progress = JobProgress(
            state,
            self.completed,
            len(self.runs),
            sum(t.time_ms for t in self.timings),
            self.timings[-1] if self.timings else None,
            message,
        )
        if self.on_progress is not None:
            self.on_progress(self.progress)

    def _hold_while_paused(self) -> None:
        if self.pause.is_set():
            self._report(JobState.PAUSED, f"paused after run {self.completed}")
            while self.pause.is_set() and not self.abort.is_set():
                self.abort.wait(0.05)

    def run(self) -> JobProgress:
        """Run the remaining runs; raises JobAborted or the device's error."""
        total = len(self.runs)
        while self.completed < total:
            self._hold_while_paused()
            if self.abort.is_set():
                self._report(JobState.ABORTED, f"aborted after run {self.completed} of {total}")
                raise JobAborted(f"fold aborted after run {self.completed} of {total}")
            run = self.runs[self.completed]
            folds = sum(len(v) for v in run.values())
            self._report(
                JobState.RUNNING,
                f"run {self.completed + 1} of {total}: folding {folds} particle(s)",
            )
            try:
                timing = fold_operation(self.rig, run, self.plan.edge_length)
            except BaseException as error:
                self._report(
                    JobState.FAILED, f"run {self.completed + 1} of {total} failed: {error}"
                )
                raise
            self.timings.append(timing)
            self.completed += 1
            self._report(
                JobState.RUNNING,
                f"run {self.completed} of {total} done: {timing.switches} switch write(s), "
                f"{timing.time_ms / 1000:.1f} s on the display's clock",
            )
        self._report(JobState.DONE, f"{total} run(s) done")
        return self.progress
