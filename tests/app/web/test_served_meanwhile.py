"""While the app reads a big project or plan, every other browser is still served: the file
is parsed in a reader child (planner/files/isolated.py), never in the server's process.

A project whose one curve edit holds 3,000,000 points took the server's interpreter for
13 s when it was parsed in the server (json.loads and the points' array hold it); another
client's request waited that long (1,500,000 points here: 5 s; a plan of 1,000,000 curve
points: 4 s; 1,500,000 here). The other client here is a process of its own (a
browser is), asking for the app's page every 20 ms while the file is read; its longest wait
is measured. Both files are refused once read (an unknown edit after the big one; a plan
whose particles do not match its folds), so the design stays and nothing is re-planned.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from types import SimpleNamespace

import pytest
from viser import UploadedFile

pytestmark = pytest.mark.slow  # seconds of parsing, on purpose

#: The other browser: GET the page until told to stop; prints its count of requests and
#: its longest and median waits (s).
CLIENT = r"""
import os, sys, time, urllib.request
url, stop = sys.argv[1], sys.argv[2]
waits = []
while not os.path.exists(stop):
    start = time.monotonic()
    urllib.request.urlopen(url, timeout=120).read(100)
    waits.append(time.monotonic() - start)
    time.sleep(0.02)
print(len(waits), max(waits), sorted(waits)[len(waits) // 2])
"""

#: The longest a page request may wait while a file is read (the server answers in ms).
MAX_WAIT_S = 1.0


def _big_project() -> bytes:
    points = ",".join(["[1.5,2.5]"] * 1_500_000)
    return (
        '{"format": "chainfold-project", "version": 1, "model": null, "edits": ['
        f'{{"type": "curve", "x": 0, "points": [{points}]}}, {{"type": "nonsense"}}]}}'
    ).encode()


def _big_plan() -> bytes:
    spare = {"fold": "S", "role": "spare", "vertices": [[0, 0], [10, 0], [10, -10], [0, -10]]}
    curve = [[5.0, -0.5 * k] for k in range(1_500_000)]
    chain = {"index": 0, "x": 0.0, "status": "ok", "curve": curve, "particles": [spare] * 3,
             "error_mm": 0.0, "warnings": []}  # fmt: skip
    plan = {"format": "chainfold-plan", "version": 1, "units": "mm", "edge_length": 10.0,
            "chains": [chain]}  # fmt: skip
    return json.dumps(plan).encode()


@pytest.mark.parametrize(
    ("button", "build", "refusal"),
    [("open", _big_project, "unknown edit type"), ("import_plan", _big_plan, "invalid plan")],
    ids=["open-project", "import-plan"],
)
def test_another_browser_is_served_while_a_big_file_is_read(
    app, monkeypatch, tmp_path, button, build, refusal
):
    shown = []
    monkeypatch.setattr(app.ctx, "notify", lambda client, title, body, *a, **k: shown.append(body))
    content = build()
    before = app.session.result
    stop = tmp_path / "stop"
    other = subprocess.Popen(
        [sys.executable, "-c", CLIENT, app.url, str(stop)], stdout=subprocess.PIPE, text=True
    )
    try:
        time.sleep(1.0)  # the other browser is being served
        panel = app.files_panel
        getattr(panel, button)._impl.value = UploadedFile(name="big.json", content=content)
        handler = panel._open if button == "open" else panel._import
        start = time.monotonic()
        handler(SimpleNamespace(client=None))
        took = time.monotonic() - start
    finally:
        stop.touch()
        requests, longest, median = other.communicate(timeout=120)[0].split()
    assert len(shown) == 1 and refusal in shown[0], shown
    # the file took its time to read (seconds), and the other browser never waited a
    # fraction of that: it was served meanwhile
    assert took > 0.5, took
    waited = float(longest)
    assert int(requests) > 10 and waited < min(MAX_WAIT_S, took / 3), (
        took,
        requests,
        longest,
        median,
    )
    assert app.wait_idle(10) and app.session.result is before  # ... and changed nothing
