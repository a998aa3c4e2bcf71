"""A real browser uploads a model just over the model-size limit (docs/limits.md, docs/app.md
"Uploads"): one notification naming the limit, the design unchanged, the server running,
and the server's memory not grown by the file, which viser no longer buffers.

The limit is lowered to 40 MB through CHAINFOLD_MAX_MODEL_BYTES so the test is quick; the
file is one byte over it. Before the upload was refused while arriving, a 210 MB upload
left the server 203 MB larger (peak 404 MB above its resident size).
"""

from __future__ import annotations

import os

import numpy as np
import trimesh
from support.upload_client import reset_peak, rss_mb, wait_quiet

from .helpers import canvas_image, open_app, scene_region, summary_text, upload

LIMIT = 40_000_000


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
    wait_quiet(app.pid, timeout_s=120.0)
    reset_peak(app.pid)
    rss_before, peak_before = rss_mb(app.pid)

    upload(page, "Upload model", big)
    note = page.get_by_text("Could not load big.stl")
    note.first.wait_for(timeout=30_000)
    body = note.first.locator("xpath=..").inner_text()
    assert "big.stl is 40,000,001 bytes: over the limit of 40,000,000 bytes" in body
    assert "CHAINFOLD_MAX_MODEL_BYTES" in body
    wait_quiet(app.pid, timeout_s=120.0)
    rss_after, peak_after = rss_mb(app.pid)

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
