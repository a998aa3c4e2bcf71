"""Benchmark: the server's memory when a browser uploads a model over the size limit.

Run with ``python3 dev.py bench upload [MB]`` (default 210 MB; needs Debian's Chromium at
/usr/bin/chromium and Playwright, as the browser tests do). ``chainfold serve`` runs in its
own process; Chromium uploads a file of random bytes named ``big.stl`` through *Upload
model*, and the server's VmRSS and VmHWM (its peak, reset just before the upload) are read
from /proc once the server has gone quiet again (the browser sends the whole file even
after a refusal).

- **refused while it arrives** (docs/app.md "Uploads"): the default model-size limit
  (200 MB), so the file is refused at its first message;
- **baseline, received whole**: the same file with the limit raised above it
  (CHAINFOLD_MAX_MODEL_BYTES), so viser receives every part, joins them and the panel then
  refuses the file as no STL, which is how any oversized file ended before.

Printed: time to the refusal, peak and retained growth in MB, and the ratios of the
baseline's growth to the refused upload's.

``python3 dev.py bench upload parallel [N] [MB]`` (default 6 browsers, a 66 MB STL of
1.3M faces): N browsers upload a model at once, twice, and one browser once, each on a
fresh server (tests/support/upload_client.py: websocket clients speaking viser's protocol,
no Chromium needed); printed per run: the server's resident growth once it and its reader
children are quiet, its peak, and whether the model was loaded.
"""

from __future__ import annotations

import contextlib
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# the websocket upload client and the /proc readings the tests use (one implementation)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from support.upload_client import reset_peak, rss_mb, shows, upload_many, wait_quiet  # noqa: E402

CHROMIUM = "/usr/bin/chromium"


def _serve(env: dict) -> tuple[subprocess.Popen, str]:
    process = subprocess.Popen(
        [sys.executable, "-m", "chainfold.app", "serve", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        env=dict(os.environ, PYTHONUNBUFFERED="1", **env),
    )
    ready, _, _ = select.select([process.stdout], [], [], 120)
    if not ready:
        process.kill()
        raise SystemExit("chainfold serve printed no URL")
    return process, process.stdout.readline().decode().strip()


def measure(browser, path: Path, env: dict) -> dict:
    """Upload ``path`` to a fresh server started with ``env``; its memory figures."""
    process, url = _serve(env)
    try:
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.set_default_timeout(600_000)
        page.goto(url)
        page.get_by_text("chains ×").first.wait_for(timeout=120_000)
        wait_quiet(process.pid)
        with open(f"/proc/{process.pid}/clear_refs", "w") as refs:
            refs.write("5")  # VmHWM := VmRSS
        rss0, _ = rss_mb(process.pid)
        start = time.monotonic()
        with page.expect_file_chooser() as chooser:
            page.get_by_role("button", name="Upload model").click()
        chooser.value.set_files(str(path))
        page.get_by_text("Could not load big.stl").first.wait_for()
        refused_s = time.monotonic() - start
        wait_quiet(process.pid)
        rss1, peak = rss_mb(process.pid)
        alive = process.poll() is None
        page.close()
    finally:
        process.terminate()
        process.wait(10)
    return {"refused_s": refused_s, "peak": peak - rss0, "kept": rss1 - rss0, "alive": alive}


def parallel(count: int, megabytes: float) -> None:
    """N uploads at once against one upload (the module doc)."""
    import numpy as np
    import trimesh

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "model.stl"
        level = int(np.clip(round(np.log(megabytes * 1e6 / 50 / 20) / np.log(4)), 1, 9))
        ball = trimesh.creation.icosphere(subdivisions=level)
        ball.apply_scale(100.0)
        ball.export(path)
        size = path.stat().st_size / 1e6
        print(f"{len(ball.faces):,}-face STL of {size:.0f} MB (server process and its readers)")
        for uploads, rounds in ((1, 1), (count, 2)):
            process, url = _serve({})
            try:
                wait_quiet(process.pid)
                rss0, _ = rss_mb(process.pid)
                reset_peak(process.pid)
                for number in range(rounds):
                    start = time.monotonic()
                    done = upload_many(url, path, uploads)
                    wait_quiet(process.pid)
                    took = time.monotonic() - start
                    rss, peak = rss_mb(process.pid)
                    loaded = shows(url, "(uploaded: model.stl)")
                    print(
                        f"  {uploads} upload(s) at once, round {number + 1}: {took:.1f} s, "
                        f"kept +{rss - rss0:.0f} MB, peak +{peak - rss0:.0f} MB, "
                        f"{sum(done)} acknowledged, model {'loaded' if loaded else 'NOT loaded'}"
                    )
            finally:
                process.terminate()
                process.wait(10)


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "parallel":
        count = int(sys.argv[2]) if len(sys.argv) > 2 else 6
        parallel(count, float(sys.argv[3]) if len(sys.argv) > 3 else 66.0)
        return
    from playwright.sync_api import sync_playwright

    size = int(float(sys.argv[1]) * 1e6) if len(sys.argv) > 1 else 210_000_000
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.stl"
        block = os.urandom(1 << 20)
        with open(path, "wb") as out:
            for start in range(0, size, len(block)):
                out.write(block[: min(len(block), size - start)])
        limit = 200e6 if size > 200e6 else size - 1
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=CHROMIUM, headless=True, args=["--no-sandbox", "--disable-gpu"]
            )
            with contextlib.closing(browser):
                refused = measure(browser, path, {"CHAINFOLD_MAX_MODEL_BYTES": f"{limit:.0f}"})
                whole = measure(browser, path, {"CHAINFOLD_MAX_MODEL_BYTES": f"{size * 2}"})
    print(f"upload of {size / 1e6:.0f} MB, limit {limit / 1e6:.0f} MB (server process)")
    for name, r in (("refused while it arrives", refused), ("baseline, received whole", whole)):
        print(
            f"  {name}: refused after {r['refused_s']:.1f} s, peak +{r['peak']:.0f} MB, "
            f"kept +{r['kept']:.0f} MB, server {'running' if r['alive'] else 'GONE'}"
        )
    print(
        f"  baseline / refused: peak {whole['peak'] / max(refused['peak'], 0.1):.0f}x, "
        f"kept {whole['kept'] / max(refused['kept'], 0.1):.0f}x, "
        f"time to the refusal {whole['refused_s'] / refused['refused_s']:.0f}x"
    )


if __name__ == "__main__":
    main()
