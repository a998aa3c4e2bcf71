"""A coalescing background worker: the newest request wins, results never go backwards.

viser runs sync GUI callbacks in a thread pool, so a slider drag can fire many
overlapping callbacks. Each one calls ``request(job)``, which only records the job
with a new generation number and wakes one worker thread. The worker always
computes the newest recorded job (older unstarted ones are dropped) and publishes
a result only when its generation is newer than everything published so far, so
a slow old computation can never replace a newer result on screen.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ["Replanner", "ReplanStats"]

Job = TypeVar("Job")
Result = TypeVar("Result")


@dataclass
class ReplanStats:
    """Counts for tests and the benchmark: requested, computed, published, dropped, failed."""

    requested: int = 0
    computed: int = 0
    published: int = 0
    dropped: int = 0
    failed: int = 0


class Replanner(Generic[Job, Result]):
    """Runs ``compute(job)`` off the callers' threads; hands results to ``publish``.

    ``publish(result, generation)`` and ``on_error(error, generation)`` run on the
    worker thread, one at a time; ``on_busy(bool)`` reports when work starts and
    when the queue runs empty (for a progress indicator).
    """

    def __init__(
        self,
        compute: Callable[[Job], Result],
        publish: Callable[[Result, int], None],
        on_error: Callable[[Exception, int], None],
        on_busy: Callable[[bool], None] | None = None,
        name: str = "chainfold-replanner",
    ) -> None:
        self._compute = compute
        self._publish = publish
        self._on_error = on_error
        self._on_busy = on_busy or (lambda busy: None)
        self._lock = threading.Condition()
        self._pending: tuple[int, Job] | None = None
        self._generation = 0
        self._published = 0
        self._running = False
        self._stopped = False
        self._failed_generation = 0
        self._idle = threading.Event()
        self._idle.set()
        self.stats = ReplanStats()
        self._thread = threading.Thread(target=self._work, name=name, daemon=True)
        self._thread.start()

    def request(self, job: Job) -> int:
        """Record ``job`` as the newest; returns its generation number."""
        with self._lock:
            self._generation += 1
            if self._pending is not None:
                self.stats.dropped += 1
            self._pending = (self._generation, job)
            self.stats.requested += 1
            self._idle.clear()
            self._lock.notify()
            return self._generation

    @property
    def latest_generation(self) -> int:
        with self._lock:
            return self._generation

    @property
    def pending(self) -> bool:
        """True when a newer request waits to be computed."""
        with self._lock:
            return self._pending is not None

    @property
    def failed_generation(self) -> int:
        """The newest request whose compute failed (0: none)."""
        with self._lock:
            return self._failed_generation

    @property
    def published_generation(self) -> int:
        with self._lock:
            return self._published

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until every request so far is computed (True) or the timeout passes."""
        return self._idle.wait(timeout)

    def stop(self) -> None:
        with self._lock:
            self._stopped = True
            self._lock.notify()
        self._thread.join(timeout=5)

    def _work(self) -> None:
        while True:
            with self._lock:
                while self._pending is None and not self._stopped:
                    if self._running:
                        self._running = False
                        self._idle.set()
                        self._lock.release()
                        try:
                            self._on_busy(False)
                        finally:
                            self._lock.acquire()
                        continue
                    self._lock.wait()
                if self._stopped:
                    self._idle.set()
                    return
                generation, job = self._pending
                self._pending = None
                was_running, self._running = self._running, True
            if not was_running:
                self._on_busy(True)
            self._run_one(generation, job)

    def _run_one(self, generation: int, job: Job) -> None:
        try:
            result = self._compute(job)
        except Exception as error:  # reported to the user by on_error, never lost
            self.stats.failed += 1
            with self._lock:
                newest = generation == self._generation
                self._failed_generation = max(self._failed_generation, generation)
            if newest:
                self._on_error(error, generation)
            return
        self.stats.computed += 1
        with self._lock:
            if generation <= self._published:
                self.stats.dropped += 1
                return
            self._published = generation
        self._publish(result, generation)
        self.stats.published += 1
