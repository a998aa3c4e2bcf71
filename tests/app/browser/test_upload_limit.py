"""A real browser uploads a model just over the model-size limit (docs/limits.md, docs/app.md
"Uploads"): one notification naming the limit, the design unchanged, the server running,
and the server's memory not grown by the file, which viser no longer buffers.

The limit is lowered to 40 MB through CHAINFOLD_MAX_MODEL_BYTES so the test is quick; the
file is one byte over it. Before the upload was refused while arriving, a 210 MB upload
left the server 203 MB larger (peak 404 MB above its resident size).
"""

from __future__ import annotations

import contextlib
import os
import time

import numpy as np
import trimesh

from .helpers import canvas_image, open_app, scene_region, summary_text, upload

LIMIT = 40_000_000


def _rss_mb(pid: int) -> tuple[float, float]:
    """(VmRSS, VmHWM) of process ``pid`` in MB: resident now, and its peak."""
    fields = {}
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                fields[key] = int(value.split()[0]) / 1024
    return fields["VmRSS"], fields["VmHWM"]


def _reset_peak(pid: int) -> None:
    """Set VmHWM back to VmRSS (Linux >= 4.0), so the peak measured is the upload's own."""
    with contextlib.suppress(OSError), open(f"/proc/{pid}/clear_refs", "w") as refs:
        refs.write("5")


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait_idle(pid: int, timeout_s: float = 120.0) -> None:
    """Until the server has used under 5 % of a core for two seconds running (the browser
    keeps sending the refused file's parts, which the server reads and drops)."""
    deadline = time.monotonic() + timeout_s
    quiet = 0
    while time.monotonic() < deadline:
        before = _cpu_s(pid)
        time.sleep(1.0)
        quiet = quiet + 1 if _cpu_s(pid) - before < 0.05 else 0
        if quiet >= 2:
            return
    raise AssertionError(f"the server was still busy after {timeout_s:.0f} s")


def test_an_upload_over_the_model_limit_is_refused_while_it_arrives(server, page, tmp_path):
    app = server(env={"CHAINFOLD_MAX_MODEL_BYTES": str(LIMIT)})
    open_app(page, app.url)
    summary = summary_text(page)
    scene = scene_region(canvas_image(page))
    big = tmp_path / "big.stl"
    block = os.urandom(1 << 20)
    with open(big, "wb") as out:
        for start in range(0, LIMIT + 1, len(block)):
            out.write(block[: min(len(block), LIMIT + 1 - start)])
    _wait_idle(app.pid)
    _reset_peak(app.pid)
    rss_before, peak_before = _rss_mb(app.pid)

    upload(page, "Upload model", big)
    note = page.get_by_text("Could not load big.stl")
    note.first.wait_for(timeout=30_000)
    body = note.first.locator("xpath=..").inner_text()
    assert "big.stl is 40,000,001 bytes: over the limit of 40,000,000 bytes" in body
    assert "CHAINFOLD_MAX_MODEL_BYTES" in body
    _wait_idle(app.pid)
    rss_after, peak_after = _rss_mb(app.pid)

    assert app.alive
    assert note.count() == 1  # one notification
    assert page.get_by_text("Uploading big.stl").count() == 0  # viser's progress is gone
    assert page.get_by_role("button", name="Upload model").is_enabled()
    assert summary_text(page) == summary  # the design and its plan stay
    after = scene_region(canvas_image(page))
    assert np.abs(after.astype(int) - scene.astype(int)).mean() < 5
    size_mb = (LIMIT + 1) / 2**20
    assert rss_after - rss_before < size_mb / 2, (rss_before, rss_after)
    assert peak_after - max(peak_before, rss_before) < size_mb / 2, (peak_before, peak_after)

    # The button works again: a small model under the limit loads.
    box = tmp_path / "box.stl"
    trimesh.creation.box(extents=(40.0, 30.0, 20.0)).export(box)
    upload(page, "Upload model", box)
    page.get_by_text("Loaded box.stl").first.wait_for(timeout=60_000)
    page.get_by_text("box.stl").first.wait_for()
    assert app.alive
