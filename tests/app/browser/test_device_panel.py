"""The device panel in a real browser: connect to the virtual chain, push the plan, watch it fold.

The display is made small through the GUI (2 chains of 30 particles, 100 mm high)
so the virtual chain, at speed max, localizes and folds it in about a second.
"""

from __future__ import annotations

import re

import numpy as np

from chainfold.app.web.scene.device_view import DEVICE_COLORS

from .helpers import (
    canvas_image,
    canvas_when,
    choose,
    open_app,
    scene_region,
    set_number,
    wait_for_scene,
)


def _device_pixel_fraction(image: np.ndarray, tolerance: float = 45.0) -> float:
    """Share of pixels in the known-state colours of folded particles (purple, teal)."""
    colors = np.array([DEVICE_COLORS["L"], DEVICE_COLORS["R"]], dtype=float)
    px = image.reshape(-1, 3).astype(float)
    d = np.min(np.linalg.norm(px[:, None, :] - colors[None], axis=2), axis=1)
    return float(np.mean(d < tolerance))


def test_push_the_plan_to_the_virtual_chain(server, page, tmp_path):
    app = server("--chains", "2")
    open_app(page, app.url, "2 chains")
    set_number(page, "Particles per chain", "30")
    page.get_by_text("2 chains × 30 particles").first.wait_for()
    wait_for_scene(page)
    tall = scene_region(canvas_image(page))
    set_number(page, "Height (mm)", "100")
    canvas_when(
        page,
        lambda image: np.abs(scene_region(image).astype(int) - tall.astype(int)).mean() > 1,
        "the display re-planned 100 mm high",
    )
    wait_for_scene(page)
    page.get_by_text("Device", exact=True).click()
    port = page.get_by_label("Port", exact=True)
    assert port.input_value() == "virtual chain (2 x 30 particles)"
    choose(page, "Virtual speed", "max")
    before = _device_pixel_fraction(scene_region(canvas_image(page)))
    page.get_by_role("button", name="Connect", exact=True).click()
    page.get_by_text("Connected: chainfold-sim").first.wait_for()
    page.get_by_role("button", name="Push plan").click()
    page.get_by_text(re.compile("^Folded: .* runs, done in ")).first.wait_for(timeout=60_000)
    page.get_by_text("Matches the plan.").first.wait_for()
    assert page.get_by_text("Device state: 2 chains × 30 particles").first.is_visible()
    assert page.get_by_role("button", name="Push plan").is_enabled()
    shown = canvas_when(
        page,
        lambda image: _device_pixel_fraction(scene_region(image)) > 0.0005,
        "the device's folded chains drawn",
    )
    page.screenshot(path=str(tmp_path / "device.png"))
    after = _device_pixel_fraction(scene_region(shown))
    # The known copies of the chains, folded, appear beside the planned ones.
    assert before < 0.0005 < after, (before, after)
    assert app.alive
