"""What the browser tests do to the app: open it, read the summary, upload, look at the canvas.

Waiting: a test waits for what it needs, never for a fixed time. Text and fields:
Playwright's own waits (``locator.wait_for()``, ``page.wait_for_function``); the 3D canvas:
``canvas_when`` (until a picture shows what the test expects) and ``still_canvas_image``
(until the picture stops changing); anything else: ``wait_until``. Each has a deadline and
fails saying what did not happen. A fixed ``wait_for_timeout`` is only for what happens in
real time (an animation's pace, "nothing changes for a second"), with a comment saying so.
"""

from __future__ import annotations

import io
import time
import uuid
from collections.abc import Callable
from typing import TypeVar

import numpy as np
from PIL import Image

T = TypeVar("T")

#: The chain colours of the scene (curve particles, L and R), sRGB.
CHAIN_COLORS = np.array([(232, 118, 36), (38, 110, 214)], dtype=float)


def open_app(page, url: str, summary_text: str | None = None, *, scene: bool = True) -> None:
    """Load the app and wait until the first plan is in the summary (and, with ``scene``,
    drawn: a test that never looks at the canvas can leave it drawing)."""
    open_apps([page], url, summary_text, scene=scene)


def open_apps(pages, url: str, summary_text: str | None = None, *, scene: bool = True) -> None:
    """``open_app`` for several pages at once: all are loaded before any is waited for,
    so their loads overlap each other and the server's first plan."""
    for page in pages:
        page.goto(url)
    for page in pages:
        page.get_by_text("Summary").first.wait_for()
        page.get_by_text("chains ×").first.wait_for(timeout=60_000)
        if summary_text:
            page.get_by_text(summary_text).first.wait_for(timeout=60_000)
        # The app sends the scene before the summary (one websocket, in order): once the
        # summary shows, the meshes are in; wait until they are drawn and the camera is still.
        if scene:
            wait_for_scene(page)


def wait_until(
    condition: Callable[[], T], what: str, timeout_s: float = 30.0, poll_s: float = 0.1, page=None
) -> T:
    """Poll ``condition()`` until it returns something true and return that; AssertionError
    naming ``what`` after ``timeout_s``. With ``page``, the poll waits through Playwright
    (its event loop keeps running), else with time.sleep."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"not within {timeout_s:g} s: {what}")
        if page is None:
            time.sleep(poll_s)
        else:
            page.wait_for_timeout(poll_s * 1000)


def canvas_when(
    page, condition: Callable[[np.ndarray], bool], what: str, timeout_s: float = 30.0
) -> np.ndarray:
    """The first canvas image (h, w, 3) for which ``condition(image)`` holds, polled until
    ``timeout_s`` (AssertionError naming ``what`` then): for a change the test caused."""

    def shown() -> tuple[np.ndarray] | None:
        image = canvas_image(page)
        return (image,) if condition(image) else None

    return wait_until(shown, what, timeout_s, poll_s=0.05, page=page)[0]


def sync_browser(server, page, timeout_ms: float = 30_000) -> None:
    """Return once ``page`` has handled everything the in-process viser ``server`` sent
    before this call: a GUI text sent after it shows up (one websocket, in order). For
    tests that change the scene from Python; follow with ``still_canvas_image`` to see it
    drawn."""
    token = f"sync {uuid.uuid4().hex[:12]}"
    marker = server.gui.add_markdown(token)
    try:
        page.get_by_text(token).first.wait_for(timeout=timeout_ms)
    finally:
        marker.remove()


def summary_text(page) -> str:
    return page.get_by_text("chains ×").first.locator("xpath=../..").inner_text()


def upload(page, button: str, path) -> None:
    """Upload a file through the app's upload button ``button`` (a real file chooser)."""
    with page.expect_file_chooser() as chooser:
        page.get_by_role("button", name=button).click()
    chooser.value.set_files(str(path))


def canvas_image(page) -> np.ndarray:
    """(h, w, 3) uint8 screenshot of the 3D canvas."""
    shot = page.locator("canvas").first.screenshot()
    return np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"))


def still_canvas_image(page, timeout_ms: float = 30_000) -> np.ndarray:
    """The canvas once its scene has stopped changing (two shots 300 ms apart agree in
    ``scene_region``), so a difference taken against it shows what the next action drew,
    not a late frame. Only the scene is judged: the GUI panel and the notifications drawn
    over the canvas (a spinner, a progress bar, a notification closing) may move on."""
    return _still(lambda: canvas_image(page), page, timeout_ms, interval_ms=300, judge=scene_region)


def wait_for_scene(page, timeout_ms: float = 30_000) -> None:
    """Until the scene (``scene_region``, away from the GUI panel) has stopped changing:
    its meshes drawn, the camera at rest. Shots of the region only, 100 ms apart, so this
    costs about half a second on a still scene (a canvas shot takes 0.2-0.5 s here)."""

    def shot() -> np.ndarray:
        box = page.locator("canvas").first.bounding_box()
        h, w = int(box["height"]), int(box["width"])
        top, bottom, left, right = _scene_box(np.empty((h, w, 0)))
        clip = {"x": box["x"] + left, "y": box["y"] + top}
        clip |= {"width": right - left, "height": bottom - top}
        return np.asarray(Image.open(io.BytesIO(page.screenshot(clip=clip))).convert("RGB"))

    _still(shot, page, timeout_ms, interval_ms=100)


def _still(
    shot: Callable[[], np.ndarray],
    page,
    timeout_ms: float,
    interval_ms: float,
    judge: Callable[[np.ndarray], np.ndarray] = lambda image: image,
):
    """The later of the first two ``shot()`` images ``interval_ms`` apart whose ``judge``
    parts agree; the deadline is in wall time (a shot itself takes long on a busy machine)."""
    deadline = time.monotonic() + timeout_ms / 1000
    before = shot()
    while time.monotonic() < deadline:
        page.wait_for_timeout(interval_ms)  # the poll: a few frames of the scene apart
        now = shot()
        if np.abs(judge(now).astype(int) - judge(before).astype(int)).mean() < 0.05:
            return now
        before = now
    raise AssertionError(f"the canvas kept changing for {timeout_ms / 1000:.0f} s")


def _scene_box(image: np.ndarray) -> tuple[int, int, int, int]:
    h, w, _ = image.shape
    return int(h * 0.2), int(h * 0.95), int(w * 0.05), int(w * 0.6)


def scene_region(image: np.ndarray) -> np.ndarray:
    """The part of the canvas away from the GUI panel (right) and notifications (top left)."""
    top, bottom, left, right = _scene_box(image)
    return image[top:bottom, left:right]


def chain_pixel_fraction(image: np.ndarray, tolerance: float = 60.0) -> float:
    """Share of pixels close to one of the chain colours (lighting shades them a little)."""
    px = image.reshape(-1, 3).astype(float)
    d = np.min(np.linalg.norm(px[:, None, :] - CHAIN_COLORS[None], axis=2), axis=1)
    return float(np.mean(d < tolerance))


def chain_pixel(image: np.ndarray, tolerance: float = 40.0) -> tuple[int, int]:
    """Canvas (x, y) of the chain-coloured pixel of the scene region nearest its centre."""
    top, _, left, _ = _scene_box(image)
    px = scene_region(image).astype(float)
    d = np.min(np.linalg.norm(px[:, :, None, :] - CHAIN_COLORS[None, None], axis=3), axis=2)
    ys, xs = np.nonzero(d < tolerance)
    if len(xs) == 0:
        raise AssertionError("no chain-coloured pixel on the canvas")
    cx, cy = xs.mean(), ys.mean()
    k = int(np.argmin((xs - cx) ** 2 + (ys - cy) ** 2))
    return int(xs[k]) + left, int(ys[k]) + top


def number_field(page, label: str):
    """The input of the app's number field ``label`` (app/web/number_field.py: a viser text
    input, whose label viser does not link to it, so ``get_by_label`` cannot find it)."""
    return page.locator(
        f"xpath=//label[normalize-space(.)='{label}']"
        "/ancestor::div[contains(@class, 'mantine-Flex-root')][1]//input"
    )


def set_number(page, label: str, value: str) -> None:
    """Type ``value`` into the number field ``label``; the app commits it once it rests."""
    field = number_field(page, label)
    field.fill(value)
    field.press("Enter")


def choose(page, label: str, option: str, tries: int = 3) -> None:
    """Pick ``option`` in the viser dropdown ``label`` (a Mantine select); return once the
    field shows it.

    On a loaded machine a click can be lost (the list opened late, or a re-render moved it
    under the click): the field then still shows its old value, and the pick is made
    again, as a user would."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    field = page.get_by_label(label, exact=True)
    for attempt in range(tries):
        last = attempt == tries - 1
        field.click()
        try:
            page.get_by_role("option", name=option, exact=True).click(
                timeout=30_000 if last else 10_000
            )
            page.wait_for_function(
                "([e, v]) => e.value === v",
                arg=[field.element_handle(), option],
                timeout=30_000 if last else 5_000,
            )
            return
        except PlaywrightTimeout:
            if last:
                raise
            page.keyboard.press("Escape")
