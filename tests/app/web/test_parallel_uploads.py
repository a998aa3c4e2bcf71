"""Many browsers uploading at once: what the server holds once they are done.

Six browsers upload a file over the model-size limit at the same time (websocket clients
speaking viser's protocol: tests/support/upload_client.py); each is refused while it arrives
(app/web/upload_limits.py), so the server keeps none of their parts: it is at most a few MB
larger once it and its reader children are quiet, and it still loads a model afterwards.
``python3 dev.py bench upload parallel`` measures accepted uploads (docs/limits.md).
"""

from __future__ import annotations

import os
import select
import subprocess
import sys

import pytest
import trimesh
from support.upload_client import reset_peak, rss_mb, shows, upload_many, wait_quiet

pytestmark = pytest.mark.slow  # a server of its own and 60 MB sent

LIMIT = 5_000_000
BROWSERS = 6


@pytest.fixture
def serve():
    started = []

    def start(env: dict) -> tuple[int, str]:
        process = subprocess.Popen(
            [sys.executable, "-m", "chainfold.app", "serve", "--port", "0"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=dict(os.environ, PYTHONUNBUFFERED="1", **env),
        )
        started.append(process)
        ready, _, _ = select.select([process.stdout], [], [], 120)
        assert ready, "chainfold serve printed no URL"
        return process.pid, process.stdout.readline().decode().strip()

    yield start
    for process in started:
        process.terminate()
        process.wait(10)


def test_parallel_uploads_over_the_limit_leave_the_server_as_it_was(serve, tmp_path):
    pid, url = serve({"CHAINFOLD_MAX_MODEL_BYTES": str(LIMIT)})
    big = tmp_path / "big.stl"
    big.write_bytes(os.urandom(2 * LIMIT))
    wait_quiet(pid)
    before, _ = rss_mb(pid)
    reset_peak(pid)
    assert upload_many(url, big, BROWSERS) == [True] * BROWSERS  # each refused, and told
    wait_quiet(pid)
    after, peak = rss_mb(pid)
    sent_mb = BROWSERS * 2 * LIMIT / 2**20
    assert after - before < 15, (before, after)  # of 57 MB sent
    assert peak - before < sent_mb / 2, (before, peak)
    box = tmp_path / "box.stl"
    trimesh.creation.box(extents=(40.0, 30.0, 20.0)).export(box)
    upload_many(url, box, 1)
    wait_quiet(pid)
    assert shows(url, "(uploaded: box.stl)")  # the server still loads what fits
