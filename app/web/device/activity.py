"""What a long device step shows while it runs: text, a bar's fraction, elapsed time and an ETA.

Pure, so the wording is tested without a browser. A step reports ``done`` of
``total`` units (buses searched, probes); without a total (an unfold is one motor
command, a calibration a few heating tries) the bar is indeterminate and the text
gives the elapsed time and the driver's latest message. The ETA is real time
(wall clock), extrapolated from the share done so far: the virtual chain's speed
setting changes it, the device clock does not; the device clock's time is shown beside
it as the real display's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from chainfold.hardware.driver.progress import progress_line, seconds_text

__all__ = ["Activity", "activity_text", "seconds_text"]


@dataclass(frozen=True)
class Activity:
    """One running device step.

    label : what runs, as a verb ("Localizing").
    started : time.monotonic() when it began.
    done, total : units done and expected (total None: unknown).
    unit : what is counted ("probes", "buses", "runs").
    note : the driver's latest message, shown as it is.
    device_ms : the device clock's time since the step began (None: not known): what
        the real display takes, shown beside the wall time of the virtual chain.
    """

    label: str
    started: float
    done: int = 0
    total: int | None = None
    unit: str = ""
    note: str = ""
    device_ms: float | None = None

    def step(self, done: int, total: int | None, device_ms: float | None = None) -> Activity:
        return replace(
            self,
            done=int(done),
            total=None if total is None else int(total),
            device_ms=self.device_ms if device_ms is None else float(device_ms),
        )

    def noted(self, note: str) -> Activity:
        return replace(self, note=note)


def activity_text(activity: Activity, now: float) -> tuple[float | None, str]:
    """(bar percent 0..100 or None for an indeterminate bar, Markdown line): the wording
    of ``chainfold device`` too (hardware/driver/progress.py ``progress_line``).

    >>> activity_text(Activity("Localizing", 0.0, 100, 400, "probes"), 10.0)
    (25.0, 'Localizing: 100 of 400 probes — 10.0 s, about 30.0 s left')
    >>> activity_text(Activity("Unfolding", 0.0), 2.5)
    (None, 'Unfolding — 2.5 s')
    """
    percent, text = progress_line(
        activity.label,
        activity.done,
        activity.total,
        activity.unit,
        now - activity.started,
        activity.device_ms,
    )
    if activity.note:
        text += f"\n\n{activity.note}"
    return percent, text
