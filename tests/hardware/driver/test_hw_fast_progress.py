"""Progress in plain words: the push shows time left like discover and localize, beside
the real display's time, and no jargon ("k=36") is left in the lines."""

from __future__ import annotations

import re
import subprocess

from support.hw_helpers import CLI, make_plan, write_fold_plan

from chainfold.hardware.driver.progress import (
    done_line,
    progress_line,
    real_display_text,
    seconds_text,
)
from chainfold.hardware.driver.session import DeviceSession


def test_durations_read_in_hours_minutes_or_seconds():
    assert [seconds_text(s) for s in (0.04, 119.9, 120, 3599, 3600, 6780)] == [
        "0.0 s",
        "119.9 s",
        "2 min 00 s",
        "59 min 59 s",
        "1 h 00 min",
        "1 h 53 min",
    ]


def test_a_line_gives_time_left_and_the_real_displays_time():
    percent, text = progress_line("Localizing", 1200, 7376, "probes", 1.0, 1_274_000.0)
    assert percent == 100 * 1200 / 7376
    assert text == (
        "Localizing: 1200 of 7376 probes — 1.0 s, about 5.1 s left "
        "(the real display: 21 min 14 s so far, about 2 h 11 min in all)"
    )
    # past an estimated total: no time left is made up
    assert progress_line("Localizing", 8000, 7376, "probes", 9.0)[1] == (
        "Localizing: 8000 probes (about 7376 expected) — 9.0 s"
    )
    assert done_line("7376 probes", 6.2, 6_780_000.0) == (
        "7376 probes, done in 6.2 s (the real display: about 1 h 53 min)"
    )
    assert real_display_text(None, 0.5) == "" and real_display_text(0.0, 0.5) == ""


def test_the_jobs_messages_are_plain_words():
    messages = []
    url = "chainfoldsim://?chains=2&particles=5&seed=3"
    with DeviceSession(url) as session:
        session.fold(make_plan(["LRLSS", "RLRSS"]), on_progress=lambda p: messages.append(p))
    texts = [p.message for p in messages]
    assert texts and not any("k=" in t for t in texts), texts
    done = [t for t in texts if " done: " in t]
    assert done and all(
        re.fullmatch(
            r"run \d+ of \d+ done: \d+ switch write\(s\), \d+\.\d s on the display's clock", t
        )
        for t in done
    ), done
    assert texts[-1] == f"{messages[-1].total_runs} run(s) done"


def test_chainfold_device_fold_shows_time_left_and_the_real_displays_time(tmp_path):
    plan = write_fold_plan(tmp_path / "plan.json", ["LRLSS", "RLRSS"])
    # a speed at which the runs take measurable wall time
    port = "chainfoldsim://?chains=2&particles=5&seed=3&speed=50"
    result = subprocess.run(
        [*CLI, "device", "--port", port, "fold", str(plan)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    runs = [line for line in lines if re.match(r"\[\d+/\d+\] ", line)]
    assert runs and not any("k=" in line for line in lines)
    middle = [line for line in runs if " done: " in line and not line.startswith("[3/3]")]
    assert middle and all(", about " in line and " left " in line for line in middle), middle
    assert all("(the real display: " in line for line in runs[1:]), runs
    assert lines[0] == "Discovering: 0 of 2 buses — 0.0 s"  # the first step at once
    assert any(line.startswith("discovered: 12 switches on 2 buses, done in ") for line in lines)
    assert any(line.startswith("localized, done in ") for line in lines), lines
    assert re.fullmatch(
        r"folded: 3 runs, done in \d+\.\d s \(the real display: about \d+\.\d s\)", lines[-1]
    ), lines[-1]
