"""How long device steps are worded: durations, time left, and the real display's time.

Pure, shared by the app's device panel and ``chainfold device`` so both say the same.
A step reports ``done`` of ``total`` units (buses searched, probes, motor runs); the
time left is wall time extrapolated from the share done so far. On the virtual chain
the wall time is the simulator's; the device clock (``device_ms``, what the display's
controller counts) is what the real display would take, so it is shown beside it.
"""

from __future__ import annotations

__all__ = ["seconds_text", "timing_text", "progress_line", "real_display_text", "done_line"]


def seconds_text(seconds: float) -> str:
    """ "4.2 s" below two minutes, "3 min 05 s" below an hour, "1 h 53 min" above.

    >>> seconds_text(4.2), seconds_text(185), seconds_text(6780)
    ('4.2 s', '3 min 05 s', '1 h 53 min')
    """
    seconds = max(float(seconds), 0.0)
    if seconds < 120:
        return f"{seconds:.1f} s"
    if seconds < 3600:
        return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
    minutes = int(round(seconds / 60))
    return f"{minutes // 60} h {minutes % 60:02d} min"


def real_display_text(device_ms: float | None, fraction: float | None) -> str:
    """ "the real display: 21 min 04 s so far, about 2 h 11 min in all" from the device
    clock's time since the step began and the share done ('' without a device time).

    >>> real_display_text(1_264_000.0, 0.16)
    'the real display: 21 min 04 s so far, about 2 h 12 min in all'
    >>> real_display_text(7_839_596.0, 1.0)
    'the real display: about 2 h 11 min'
    """
    if device_ms is None or device_ms <= 0:
        return ""
    so_far = device_ms / 1000.0
    if fraction is None or fraction <= 0:
        return f"the real display: {seconds_text(so_far)} so far"
    if fraction >= 1:
        return f"the real display: about {seconds_text(so_far)}"
    return (
        f"the real display: {seconds_text(so_far)} so far, "
        f"about {seconds_text(so_far / fraction)} in all"
    )


def timing_text(fraction: float | None, elapsed_s: float, device_ms: float | None) -> str:
    """ "10.0 s, about 30.0 s left (the real display: ...)": the wall time so far, the
    time left (from the share done, when it is between 0 and 1), the device clock's.

    >>> timing_text(0.25, 10.0, None)
    '10.0 s, about 30.0 s left'
    """
    elapsed = max(elapsed_s, 0.0)
    text = seconds_text(elapsed)
    if fraction is not None and 0 < fraction < 1 and elapsed > 0:
        text += f", about {seconds_text(elapsed * (1 - fraction) / fraction)} left"
    real = real_display_text(device_ms, fraction)
    return text + (f" ({real})" if real else "")


def progress_line(
    label: str,
    done: int,
    total: int | None,
    unit: str,
    elapsed_s: float,
    device_ms: float | None = None,
) -> tuple[float | None, str]:
    """(bar percent 0..100 or None when the total is unknown, one line of text).

    >>> progress_line("Localizing", 100, 400, "probes", 10.0)
    (25.0, 'Localizing: 100 of 400 probes — 10.0 s, about 30.0 s left')
    >>> print(progress_line("Folding", 3, 12, "runs", 2.0, 5016.0)[1])
    Folding: 3 of 12 runs — 2.0 s, about 6.0 s left (the real display: 5.0 s so far, \
about 20.1 s in all)
    >>> progress_line("Unfolding", 0, None, "", 2.5)
    (None, 'Unfolding — 2.5 s')
    >>> progress_line("Localizing", 547, 470, "probes", 2.8)
    (99.0, 'Localizing: 547 probes (about 470 expected) — 2.8 s')
    """
    if total is not None and 0 < total < done:  # past an estimated total: no time left
        fraction, percent = None, 99.0
        head = f"{label}: {done} {unit} (about {total} expected)"
    elif total is not None and total > 0:
        fraction: float | None = done / total
        head = f"{label}: {done} of {total} {unit}".rstrip()
        percent: float | None = 100.0 * fraction
    else:
        fraction = percent = None
        head = label + (f": {done} {unit}" if done and unit else "")
    return percent, f"{head} — {timing_text(fraction, elapsed_s, device_ms)}"


def done_line(what: str, elapsed_s: float, device_ms: float | None) -> str:
    """ "7376 probes, done in 6.2 s (the real display: about 2 h 11 min)".

    >>> done_line("7376 probes", 6.2, 7_839_596.0)
    '7376 probes, done in 6.2 s (the real display: about 2 h 11 min)'
    """
    real = real_display_text(device_ms, 1.0)
    return f"{what}, done in {seconds_text(elapsed_s)}" + (f" ({real})" if real else "")
