"""docs/images/app-device.png: the app after pushing the plan to the virtual chain.

The bundled example on 2 chains of 30 particles, 100 mm high, the Device panel open:
connected to the virtual chain, discovered, localized (the Switches folder open: each
chain's order), the plan pushed and folded, and *Show device state*
drawing each chain as the device knows it beside the planned one (the colours of
app/web/scene/palette.py). A real ``chainfold serve`` driven in Debian's Chromium
(/usr/bin/chromium, never ``playwright install``) by Playwright, with the browser tests'
own waits (tests/app/browser/helpers.py). Run: ``.venv/bin/python
docs/figures/make_app_device_figure.py [OUT.png]``.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "images" / "app-device.png"
CHROMIUM = "/usr/bin/chromium"
#: The browser tests' window and flags (tests/app/browser/conftest.py).
VIEWPORT = {"width": 1400, "height": 900}
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"]
#: The display (the browser test's): every chain fits the example (no overflow) and the
#: motor pulls them within its rating (3 or 4 such chains on one motor stall the virtual
#: chain: planner.mechanics.analysis finds them infeasible).
CHAINS, PARTICLES, HEIGHT_MM = 2, 30, 100


def _helpers():
    """The browser tests' helpers module (opening the app, its fields, the canvas waits)."""
    path = ROOT / "tests" / "app" / "browser" / "helpers.py"
    spec = importlib.util.spec_from_file_location("browser_helpers", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def shoot(url: str, out: Path) -> None:
    h = _helpers()
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport=VIEWPORT)
        page.set_default_timeout(60_000)
        try:
            _drive(h, page, url)
        except Exception:
            page.screenshot(path=str(out.with_suffix(".failed.png")))  # what it showed
            raise
        page.screenshot(path=str(out))
        browser.close()


def _drive(h, page, url: str) -> None:
    """Open the app, make the display small, connect, discover, localize, push the plan."""
    h.open_app(page, url, f"{CHAINS} chains")
    h.set_number(page, "Particles per chain", str(PARTICLES))
    page.get_by_text(f"{CHAINS} chains × {PARTICLES} particles").first.wait_for()
    h.wait_for_scene(page)
    tall = h.scene_region(h.canvas_image(page))
    h.set_number(page, "Height (mm)", str(HEIGHT_MM))
    h.canvas_when(
        page,
        lambda image: np.abs(h.scene_region(image).astype(int) - tall.astype(int)).mean() > 1,
        "the display re-planned lower",
    )
    h.wait_for_scene(page)
    page.get_by_text("Device", exact=True).click()
    h.choose(page, "Virtual speed", "max")
    page.get_by_role("button", name="Connect", exact=True).click()
    page.get_by_text("Connected: chainfold-sim").first.wait_for()
    for step, done in (("Discover", "Discovered: "), ("Localize", "Localized: ")):
        page.get_by_role("button", name=step, exact=True).click()
        page.get_by_text(re.compile(f"^{done}")).first.wait_for(timeout=120_000)
    page.get_by_text("Switches", exact=True).click()  # open it: each chain's order
    page.get_by_role("button", name="Push plan").click()
    page.get_by_text(re.compile("^Folded: .* runs, done in ")).first.wait_for(timeout=120_000)
    known = page.get_by_text("Matches the plan.").first
    known.wait_for()
    known.scroll_into_view_if_needed()
    notices = page.locator(".mantine-Notification-root button")  # WebGL in software
    for i in reversed(range(notices.count())):
        notices.nth(i).click()
    page.mouse.move(700, 20)  # no tooltip in the picture
    h.wait_for_scene(page)


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else OUT
    server = subprocess.Popen(
        [sys.executable, "-m", "chainfold.app", "serve", "--port", "0", "--chains", str(CHAINS)],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        url = server.stdout.readline().strip()
        if not url:
            print("chainfold serve did not print its URL", file=sys.stderr)
            return 1
        shoot(url, out)
    finally:
        server.terminate()
        server.wait(timeout=30)
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
