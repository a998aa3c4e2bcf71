"""A first-time user's hour in a real browser: progress on long device steps, the
emergency stop always in sight, a readable 3D view, guidance and the stale-state fixes.

Screenshots go to the test's tmp_path; the best are kept in docs/images by hand.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest

from .helpers import (
    canvas_image,
    canvas_when,
    choose,
    number_field,
    open_app,
    scene_region,
    set_number,
    still_canvas_image,
    summary_text,
    wait_for_scene,
    wait_until,
)


def _changed(page, before: np.ndarray, what: str) -> None:
    """Until the scene differs from ``before`` (a canvas image), then is still."""
    canvas_when(
        page,
        lambda image: np.abs(scene_region(image).astype(int) - scene_region(before)).mean() > 1,
        what,
    )
    wait_for_scene(page)


def _in_view_and_on_top(page, locator) -> bool:
    """The element lies inside the viewport and nothing covers its centre."""
    box = locator.bounding_box()
    size = page.viewport_size
    if box is None:
        return False
    inside = (
        box["x"] >= 0
        and box["y"] >= 0
        and box["x"] + box["width"] <= size["width"]
        and box["y"] + box["height"] <= size["height"]
    )
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    on_top = locator.evaluate(
        "(el, p) => { const hit = document.elementFromPoint(p[0], p[1]);"
        " return hit !== null && (el === hit || el.contains(hit)); }",
        [cx, cy],
    )
    return inside and on_top


def test_localize_shows_moving_progress_and_the_stop_stays_in_view(server, page, tmp_path):
    app = server("--chains", "2")
    open_app(page, app.url, "2 chains")
    set_number(page, "Particles per chain", "30")
    page.get_by_text("2 chains × 30 particles").first.wait_for()
    wait_for_scene(page)
    before = canvas_image(page)
    set_number(page, "Height (mm)", "100")
    _changed(page, before, "the display re-planned 100 mm high")
    stop = page.get_by_role("button", name="Emergency stop")
    assert _in_view_and_on_top(page, stop)
    assert stop.is_disabled()  # nothing to stop before a device is connected
    page.get_by_text("Device", exact=True).click()
    # 10 simulated ms per real ms: localize is paced over 3-4 s here (33 s at 1, the
    # paper's real timing), some 15 samples of its moving line; the point is that it moves
    choose(page, "Virtual speed", "10")
    page.get_by_role("button", name="Connect", exact=True).click()
    page.get_by_text(re.compile(r"Device:.*· idle")).first.wait_for()
    page.get_by_role("button", name="Discover", exact=True).click()
    page.get_by_text("Discovered: 62 switches on 2 buses").first.wait_for(timeout=60_000)
    for width, height in ((1400, 900), (1280, 720)):
        page.set_viewport_size({"width": width, "height": height})
        wait_until(
            lambda: _in_view_and_on_top(page, stop), f"the stop in view at {width} x {height}"
        )
        assert stop.is_enabled()
        page.screenshot(path=str(tmp_path / f"discovered-{width}.png"))
    page.set_viewport_size({"width": 1400, "height": 900})
    page.get_by_role("button", name="Localize", exact=True).click()
    line = page.get_by_text(re.compile(r"^Localizing: \d+ of 172 probes")).first
    seen = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if page.get_by_text(re.compile("^Localized: ")).count():
            break
        texts = line.all_inner_texts()  # no wait: the line may be gone by now
        if texts:
            seen.append(texts[0])
            if len(seen) == 3:
                page.screenshot(path=str(tmp_path / "localizing.png"))
        page.wait_for_timeout(200)  # the poll: samples of the line as localizing goes on
    counts = [int(re.match(r"Localizing: (\d+)", t).group(1)) for t in seen]
    assert len(set(counts)) >= 3 and counts == sorted(counts), seen
    assert any("left" in t for t in seen), seen
    page.get_by_text(re.compile("^Localized: ")).first.wait_for(timeout=60_000)
    assert app.alive


def _occupied_box(image: np.ndarray, free_width: int) -> tuple[float, float]:
    """(width share, height share) of the free canvas (left of the control panel) that the
    drawn display occupies: the bounding box of pixels that differ from the background."""
    free = image[:, :free_width].astype(int)
    background = np.array([255, 255, 255])
    ink = np.abs(free - background).sum(axis=2) > 40
    ink[-90:, :90] = False  # the axes widget
    ink &= ~_window_mask(free.shape)
    ys, xs = np.nonzero(ink)
    if len(xs) == 0:
        return 0.0, 0.0
    return (xs.max() - xs.min()) / free_width, (ys.max() - ys.min()) / free.shape[0]


def _window_mask(shape) -> np.ndarray:
    """The status window's corner (bottom left) and the notifications' (top left, where
    headless Chromium warns of software WebGL), left out of the occupied area."""
    mask = np.zeros(shape[:2], dtype=bool)
    mask[-260:, :420] = True
    mask[:160, :320] = True
    return mask


def test_the_camera_frames_the_display_after_a_load_and_on_the_view_buttons(
    server, page, mesh, tmp_path
):
    app = server()
    open_app(page, app.url, "24 chains")
    free = page.viewport_size["width"] - 400
    start = still_canvas_image(page)
    page.screenshot(path=str(tmp_path / "start.png"))
    w0, h0 = _occupied_box(start, free)
    # The display fills the view: 0.60 x 0.83 of the free canvas here, 0.39 x 0.51 before.
    assert max(w0, h0) > 0.75, (w0, h0)
    assert page.get_by_text("L fold: particle on the curve").first.is_visible()
    # A taller display hangs lower: the camera follows it.
    field = number_field(page, "Height (mm)")
    field.fill("400")
    field.press("Enter")
    page.get_by_text("24 chains × 160 particles").first.wait_for()
    _changed(page, start, "the taller display drawn")
    tall = still_canvas_image(page)
    w1, h1 = _occupied_box(tall, free)
    page.screenshot(path=str(tmp_path / "tall.png"))
    assert 0.75 < h1 < 0.98, (w1, h1)  # whole and large, not cut at the bottom
    page.get_by_role("button", name="Front", exact=True).click()  # the camera moves (or not)
    page.screenshot(path=str(tmp_path / "front.png"))
    w2, h2 = _occupied_box(still_canvas_image(page), free)
    assert max(w2, h2) > 0.75, (w2, h2)
    page.get_by_role("button", name="Side", exact=True).click()
    page.screenshot(path=str(tmp_path / "side.png"))
    w3, h3 = _occupied_box(still_canvas_image(page), free)
    assert h3 > 0.75 and w3 < w2, (w3, h3, w2)  # from the side the display is narrow


def test_the_fold_animation_stays_in_sight_and_its_labels_stay_true(browser, tmp_path):
    """In-process server, so the test reads the browser's camera as the server knows it."""
    from chainfold.app.web.app import WebApp
    from chainfold.planner.files.models import example_names, read_example
    from chainfold.planner.plan_model import DisplaySettings

    settings = DisplaySettings(chains=6, particles_per_chain=120, height=200.0)
    app = WebApp(port=0, model=read_example(example_names()[0]), settings=settings)
    page = browser.new_page()
    try:
        assert app.wait_idle(60)
        open_app(page, app.url, "6 chains")
        page.get_by_text("Fold animation", exact=True).click()
        runs = app.animation._timeline.runs
        page.get_by_text(f"Run {runs} of {runs} — the folded plan").first.wait_for()
        client = next(iter(app.server.get_clients().values()))
        framed_z = float(client.camera.look_at[2])
        step = (
            page.get_by_text("Step", exact=True)
            .locator("xpath=ancestor::div[.//*[@role='slider']][1]")
            .get_by_role("slider")
        )
        step.focus()
        step.press("Home")
        page.get_by_text(f"Run 0 of {runs}").first.wait_for()
        page.get_by_role("button", name="Play", exact=True).click()
        # The first runs fold the bottom particles, a chain's length (1.2 m) below the rail:
        # the camera went down there.
        follow_z = wait_until(
            lambda: (z := float(client.camera.look_at[2])) < -settings.height and z,
            "the camera following the first runs down",
            page=page,
        )
        assert follow_z < -settings.height < framed_z, (follow_z, framed_z)
        values = []
        for _ in range(4):
            values.append(step.get_attribute("aria-valuenow"))
            page.wait_for_timeout(250)  # real time: samples of the slider as it plays
        assert all(float(v) == int(float(v)) for v in values), values  # whole runs only
        page.screenshot(path=str(tmp_path / "animation.png"))
        page.get_by_role("button", name="Show folded plan").click()
        page.get_by_text(f"Run {runs} of {runs} — the folded plan").first.wait_for()
        wait_until(
            lambda: abs(float(client.camera.look_at[2]) - framed_z) <= 1.0,
            "the camera back at the framed plan",
            page=page,
        )
        assert step.get_attribute("aria-valuenow") == str(runs)
    finally:
        page.close()
        app.stop()


def test_guidance_warnings_in_plain_words_units_and_a_caution_before_slow_settings(
    server, page, mesh, tmp_path
):
    app = server()
    open_app(page, app.url, "24 chains")
    from .helpers import upload

    upload(page, "Upload model", mesh("bunny.ply"))
    page.get_by_text("Loaded bunny.ply").first.wait_for(timeout=60_000)  # not "Loading"
    page.wait_for_function("() => document.body.innerText.includes('Size: 0.156')", timeout=60_000)
    warnings = re.compile(r"^Warnings: \d+ \(\d+ kinds?\), what to change")
    page.get_by_text(warnings).first.wait_for(timeout=60_000)
    # The Example choice no longer claims the old example.
    assert page.get_by_label("Example", exact=True).input_value() == "(uploaded: bunny.ply)"
    size = page.get_by_text(re.compile(r"^Size: .* mm \(units: mm, assumed")).first
    size.wait_for()
    before = size.inner_text()
    folder = page.get_by_text(re.compile(r"^Warnings: \d+ \(\d+ kinds?\), what to change"))
    folder.first.click()
    plain = re.compile(r"cannot show a feature thinner than a particle|float free of the wall")
    page.get_by_text(plain).first.wait_for()
    assert page.get_by_text(re.compile(r"Change: ")).first.is_visible()
    # Units: this PLY states none and is in metres; the size line says so; choosing m fixes it.
    assert before.endswith("Tiny: if the file is in metres, choose Units: m"), before
    choose(page, "Units", "m")
    page.get_by_text(re.compile(r"^Size: .* mm \(units: m, chosen here\)")).first.wait_for()
    first_mm = lambda text: float(re.match(r"Size: ([\d.]+)", text).group(1))  # noqa: E731
    after = page.get_by_text(re.compile(r"^Size: ")).first.inner_text()
    assert first_mm(after) == pytest.approx(1000 * first_mm(before), rel=0.02), (before, after)
    # A slow setting is asked about first; keeping the settings changes nothing.
    field = number_field(page, "Chains")
    field.fill("500")
    field.press("Enter")
    # asked once the text has rested, while the plan in metres may still be re-planning
    # and its fixes checked: on a loaded machine that took more than the 30 s default
    page.get_by_text("This will take a while").first.wait_for(timeout=90_000)
    # the dialog's text comes in a message after its title's: once it showed more than 30 s
    # after the title, in a run of this folder at a load of 2-3
    caution = re.compile(r"^500 chains × 160 particles = 80,000 particles")
    page.get_by_text(caution).first.wait_for(timeout=90_000)
    keep = page.get_by_role("button", name="Keep the current settings")
    keep.wait_for()
    page.screenshot(path=str(tmp_path / "caution.png"))
    keep.click()
    chains = number_field(page, "Chains")
    wait_until(lambda: chains.input_value() == "24", "the Chains field back at 24", page=page)
    assert page.get_by_text("24 chains × 160 particles").first.is_visible()
    assert app.alive


def test_keyboard_undo_redo_labels_and_tooltips(server, page):
    app = server("--chains", "6")
    open_app(page, app.url, "6 chains")
    undo = page.get_by_role("button", name=re.compile(r"^Undo"))
    assert undo.is_disabled()
    field = number_field(page, "Chains")
    field.fill("4")
    field.press("Enter")
    page.get_by_text("4 chains × 160 particles").first.wait_for()
    page.get_by_role("button", name="Undo: Chains 6 → 4").wait_for()
    # The keys act outside text fields (a field keeps its own Ctrl+Z): leave the field first.
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("Control+z")
    page.get_by_text("6 chains × 160 particles").first.wait_for()
    assert number_field(page, "Chains").input_value() == "6"
    page.get_by_role("button", name="Redo: Chains 6 → 4").wait_for()
    page.keyboard.press("Control+Shift+z")
    page.get_by_text("4 chains × 160 particles").first.wait_for()
    page.keyboard.press("Control+z")
    page.get_by_text("6 chains × 160 particles").first.wait_for()
    page.keyboard.press("Control+y")
    page.get_by_text("4 chains × 160 particles").first.wait_for()
    assert page.get_by_role("button", name=re.compile(r"^Redo")).is_disabled()
    # A field's hint shows on hover.
    number_field(page, "Particle mass (g)").hover()
    page.get_by_text("Weight of one particle").first.wait_for()
    assert app.alive


def test_a_long_re_plan_shows_its_stage_and_an_eta(server, page, tmp_path):
    # 500 x 600 particles, over the display limit unless raised, at a 1 mm pitch so that
    # every chain crosses the model (chains of one shape are planned once): a re-plan of
    # several seconds even on a fast machine (3.2 s in-process on the development machine)
    app = server(env={"CHAINFOLD_MAX_DISPLAY_PARTICLES": "300000"})
    open_app(page, app.url, "24 chains")
    set_number(page, "Pitch (mm)", "1")
    set_number(page, "Particles per chain", "600")
    page.get_by_text("24 chains × 600 particles").first.wait_for(timeout=60_000)
    set_number(page, "Chains", "500")  # the field allows 512: asked first, then seconds
    page.get_by_role("button", name="Plan it").click(timeout=90_000)
    line = page.get_by_text(re.compile(r"^Re-planning: .*, \d+ % — ")).first
    line.wait_for(timeout=30_000)
    first = line.inner_text()
    assert first.endswith("(the plan shown is the previous one)"), first
    assert "24 chains × 600 particles" in summary_text(page)  # the old plan stays meanwhile
    page.screenshot(path=str(tmp_path / "replan.png"))
    seen = {first}
    for _ in range(800):  # until the summary shows the new plan (at most 240 s)
        if "500 chains × 600 particles" in summary_text(page):
            break
        seen.update(page.get_by_text(re.compile(r"^Re-planning: ")).all_inner_texts())
        page.wait_for_timeout(300)  # the poll: samples of the line as the re-plan goes on
    assert "500 chains × 600 particles" in summary_text(page)
    # The share or the time moves, unless the line only came up near the end (a fast
    # machine: the re-plan took not much longer than the line's delay).
    late = re.search(r", (9\d|100) % — ", first) is not None
    assert len(seen) >= 2 or late, seen
    replanning = page.get_by_text(re.compile(r"^Re-planning: "))
    wait_until(lambda: replanning.count() == 0, "the re-planning line gone", page=page)
    assert app.alive
