"""What a viewer will see, in a real browser: the Viewer camera's framing by pixels, the model
beside the display at the same scale, and a legend that lists every colour the scene draws.

One in-process app for the module, so a test reads the browser's camera and the plan as the
server knows them. Ground truth: the plan's particles and the model's placed vertices,
projected with the camera the browser reports; pixels of the canvas.
"""

from __future__ import annotations

import numpy as np
import pytest

from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene import palette
from chainfold.app.web.scene.camera import VIEW_FOV, Pose, View, project
from chainfold.planner.display.placement import transform_vertices

from .helpers import (
    chain_pixel_fraction,
    open_app,
    scene_region,
    set_number,
    still_canvas_image,
    sync_browser,
    wait_until,
)

PANEL_PX = 400
#: Left out of the pixel checks: the status window (bottom left), the notifications (top
#: left, where headless Chromium warns of software WebGL) and the axes widget.
WINDOWS = ((slice(-260, None), slice(0, 420)), (slice(0, 160), slice(0, 320)))


@pytest.fixture(scope="module")
def app_page(browser):
    from chainfold.app.web.app import WebApp
    from chainfold.planner.files.models import example_names, read_example
    from chainfold.planner.plan_model import DisplaySettings

    if "head.ply" not in example_names():
        pytest.skip("the bundled head example is missing")
    settings = DisplaySettings(chains=16, particles_per_chain=160, height=300.0)
    app = WebApp(port=0, model=read_example("head.ply"), settings=settings)
    page = browser.new_page()
    try:
        assert app.wait_idle(60)
        open_app(page, app.url, "16 chains")
        yield app, page
    finally:
        page.close()
        app.stop()


def _near(image: np.ndarray, rgb, tolerance: float) -> np.ndarray:
    """(h, w) bool: pixels whose colour, scaled to the swatch's brightness, is near ``rgb``
    (the lights shade a colour brighter or darker, they do not change its hue)."""
    px = image.astype(float)
    target = np.asarray(rgb, float)
    scale = (px.sum(axis=2, keepdims=True) + 1) / (target.sum() + 1)
    return np.linalg.norm(px / scale - target, axis=2) < tolerance


def _model_pixels(image: np.ndarray) -> np.ndarray:
    """(h, w) bool: the model's blue-grey, lit: bluer than the neutral greys of the wall and
    the rail's top, brighter than the rail's shaded front."""
    px = image.astype(int)
    bluish = px[..., 2] - px[..., 0] >= 4
    lit = (px.min(axis=2) > 150) & (px.min(axis=2) < 215)
    return _near(image, palette.color("model"), 12.0) & bluish & lit


def _free(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``mask`` on the canvas part left of the control panel, the windows left out."""
    mask = mask[:, : image.shape[1] - PANEL_PX].copy()
    for rows, cols in WINDOWS:
        mask[rows, cols] = False
    return mask


def _bbox(mask: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(mask)
    assert len(xs), "nothing of that colour on the canvas"
    return int(xs.min()), int(xs.max()), int(ys.min()), int(ys.max())


def _click_view(page, name: str) -> np.ndarray:
    page.get_by_role("button", name=name, exact=True).click()
    page.mouse.move(700, 20)  # no tooltip over the panel in the screenshots
    page.wait_for_timeout(300)
    return still_canvas_image(page)


def _client_pose(app):
    client = next(iter(app.server.get_clients().values()))
    camera = client.camera
    pose = Pose(tuple(camera.position), tuple(camera.look_at), tuple(camera.up_direction))
    return pose, float(camera.fov), float(camera.aspect)


def test_the_viewer_camera_frames_the_whole_display_shaded_with_the_model_hidden(
    app_page, tmp_path
):
    app, page = app_page
    fit = _click_view(page, "Fit")
    assert chain_pixel_fraction(scene_region(fit)) > 0.01  # the planning scene: particles
    image = _click_view(page, "Viewer")
    page.screenshot(path=str(tmp_path / "viewer-camera.png"))
    pose, fov, aspect = _client_pose(app)
    assert fov == pytest.approx(VIEW_FOV[View.VIEWER], rel=1e-3)
    assert pose.position[2] == pytest.approx(pose.look_at[2])  # level, at eye height
    surface = _free(image, _near(image, palette.color("surface"), 40.0))
    left, right, top, bottom = _bbox(surface)
    h, w = surface.shape
    # whole: the display's pixels touch no edge of the free canvas; large: a sensible part
    assert left > 5 and right < w - 6 and top > 5 and bottom < h - 6, (left, right, top, bottom)
    assert (bottom - top) / h > 0.6 or (right - left) / w > 0.6, (left, right, top, bottom)
    # where the plan's particles project, the surface is drawn (the display, not the model)
    plan = app.session.result.plan
    corners = np.concatenate(
        [geo.to_display(c.x, np.concatenate(geo.chain_quads(c, False)[0])) for c in plan.chains]
    )
    ndc, _ = project(corners, pose, fov, aspect)
    x = (ndc[:, 0] + 1) / 2 * image.shape[1]
    y = (1 - ndc[:, 1]) / 2 * image.shape[0]
    assert x.min() >= left - 3 and x.max() <= right + 3 and y.min() >= top - 3, (x.min(), y.min())
    # the model and the particles' colours are hidden
    assert chain_pixel_fraction(scene_region(image)) < 0.002
    model = _free(image, _model_pixels(image))
    assert model.mean() < 0.002


def test_the_model_beside_the_display_at_the_same_scale(app_page, tmp_path):
    app, page = app_page
    _click_view(page, "Viewer")
    page.get_by_label("Model beside", exact=True).check()
    page.mouse.move(700, 20)
    page.wait_for_timeout(300)
    image = still_canvas_image(page)
    page.screenshot(path=str(tmp_path / "viewer-beside.png"))
    surface = _free(image, _near(image, palette.color("surface"), 40.0))
    model = _free(image, _model_pixels(image))
    s_left, s_right, s_top, s_bottom = _bbox(surface)
    m_left, m_right, m_top, m_bottom = _bbox(model)
    h, w = surface.shape
    assert m_right < s_left  # on the viewer's left of the display, apart
    assert m_left > 5 and s_right < w - 6 and min(m_top, s_top) > 5  # both framed whole
    # the same scale: the model's pixel height is its mm height in the camera's pixels
    pose, fov, aspect = _client_pose(app)
    result = app.session.result
    mesh = result.design.model.loaded.mesh
    placed = transform_vertices(mesh.vertices, result.placed.transform)
    ndc, _ = project(placed, pose, fov, aspect)
    expected = (ndc[:, 1].max() - ndc[:, 1].min()) / 2 * image.shape[0]
    assert abs((m_bottom - m_top) - expected) < 0.03 * expected + 3, (m_bottom - m_top, expected)
    page.get_by_label("Model beside", exact=True).uncheck()


def test_the_legend_lists_every_colour_drawn_and_an_overflow_is_drawn_in_its_colour(
    app_page, tmp_path
):
    app, page = app_page
    _click_view(page, "Fit")
    set_number(page, "Particles per chain", "45")  # too few for the head: overflows
    wait_until(lambda: app.session.result.design.settings.particles_per_chain == 45, "the re-plan")
    assert app.wait_idle(60)
    sync_browser(app.server, page)
    page.wait_for_timeout(300)
    plan = app.session.result.plan
    over = [c for c in plan.chains if c.status == "overflow"]
    assert over, "the test display does not overflow"
    _click_view(page, "Fit")
    image = still_canvas_image(page)
    page.screenshot(path=str(tmp_path / "overflow.png"))
    swatches = page.locator(".chainfold-legend span").evaluate_all(
        "els => els.map(e => { const s = getComputedStyle(e);"
        " return e.style.background ? s.backgroundColor : s.borderTopColor; })"
    )
    shown = {tuple(int(v) for v in s[s.index("(") + 1 : s.index(")")].split(",")) for s in swatches}
    # the scene's colour table, and every colour its chains are drawn in now
    drawn = {c for entry in palette.PALETTE for c in entry.colors}
    for chain in plan.chains:
        quads, keep = geo.chain_quads(chain, include_spare=app.view.options.spare)
        colors = geo.chain_colors(chain, keep, app.view.options.color_by, plan.edge_length)
        drawn |= {tuple(int(v) for v in c) for c in colors}
    assert drawn <= shown, sorted(drawn - shown)
    # pixels where an overflowing chain's curve particles project are its colour
    pose, fov, aspect = _client_pose(app)
    overflow = geo.MISS_COLORS["overflow"]
    hits = total = 0
    for chain in over:
        quads, keep = geo.chain_quads(chain, include_spare=False)
        curve = [n for n, k in enumerate(keep) if chain.roles[k] == "curve"]
        centres = geo.to_display(chain.x, quads[curve].mean(axis=1))
        ndc, _ = project(centres, pose, fov, aspect)
        px = np.round((ndc[:, 0] + 1) / 2 * image.shape[1]).astype(int)
        py = np.round((1 - ndc[:, 1]) / 2 * image.shape[0]).astype(int)
        inside = (px >= 0) & (px < image.shape[1] - PANEL_PX) & (py >= 0) & (py < image.shape[0])
        for x, y in zip(px[inside], py[inside], strict=True):
            patch = image[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2].reshape(-1, 3).astype(int)
            total += 1
            # charcoal, shaded: dark and grey (no hue), never the fold colours' orange or blue
            dark = (patch.max(axis=1) < 140) & (np.ptp(patch, axis=1) < 30)
            hits += bool(dark.any())
    assert total > 20 and hits / total > 0.6, (hits, total)
    assert any(c in shown for c in overflow.values())
