"""More of the app in a real browser, on one shared server: picking a chain by clicking it,
the fold animation (play, scrub), dragging the model's scale gizmo (with undo), and
importing a plan file through the GUI.

The tests run in file order on the same page; the import comes last because it
replaces the design.
"""

from __future__ import annotations

import contextlib
import re

import numpy as np
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.files import write_plan
from chainfold.planner.plan_model import DisplaySettings

from .conftest import Server
from .helpers import (
    canvas_image,
    canvas_when,
    chain_pixel,
    chain_pixel_fraction,
    number_field,
    open_app,
    scene_region,
    still_canvas_image,
    wait_until,
)


@pytest.fixture(scope="module")
def app():
    server = Server("--chains", "8")
    yield server
    server.stop()


@pytest.fixture(scope="module")
def page(browser, app):
    page = browser.new_page()
    page.set_default_timeout(30_000)
    open_app(page, app.url, "8 chains")
    yield page
    page.close()


def _expand(page, folder: str) -> None:
    page.get_by_text(folder, exact=True).click()
    page.wait_for_timeout(300)  # Mantine's folder opens in a 200 ms transition (no end event)


def _run_label(page) -> tuple[int, int]:
    text = page.get_by_text(re.compile(r"^Run \d+ of \d+")).first.inner_text()
    done, total = re.match(r"Run (\d+) of (\d+)", text).groups()
    return int(done), int(total)


def _difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a.astype(int) - b.astype(int)).mean())


def test_clicking_a_chain_selects_it_in_the_inspector(app, page):
    _expand(page, "Chain inspector")
    page.get_by_text("Pick a chain here or click one in the scene.").wait_for()
    before = scene_region(canvas_image(page))
    x, y = chain_pixel(canvas_image(page))
    box = page.locator("canvas").first.bounding_box()
    page.mouse.click(box["x"] + x, box["y"] + y)
    heading = page.get_by_text(re.compile(r"^Chain \d+ at x = -?\d+\.\d mm — (ok|overflow)"))
    heading.first.wait_for()
    index = int(re.match(r"Chain (\d+)", heading.first.inner_text()).group(1))
    assert 0 <= index < 8
    for figure in ("Particles:", "Error:", "Curve particles L / R:"):
        assert page.get_by_text(figure).first.is_visible()
    assert page.get_by_label("Chain", exact=True).input_value() == str(index)
    # The selected chain is outlined (yellow) with its lattice: the scene changed.
    canvas_when(
        page,
        lambda image: _difference(scene_region(image), before) > 0.2,
        "the selected chain outlined in the scene",
    )


def test_fold_animation_plays_and_scrubs(app, page):
    _expand(page, "Fold animation")
    done, total = _run_label(page)
    assert done == total > 0  # a new plan shows folded: the animation's end
    folded = scene_region(canvas_image(page))
    step = (
        page.get_by_text("Step", exact=True)
        .locator("xpath=ancestor::div[.//*[@role='slider']][1]")
        .get_by_role("slider")
    )
    step.focus()
    step.press("Home")  # scrub to the start: every chain straight
    page.get_by_text(f"Run 0 of {total}").first.wait_for()
    canvas_when(
        page,
        lambda image: _difference(scene_region(image), folded) > 1.0,
        "the chains drawn straight",
    )
    straight = scene_region(still_canvas_image(page))
    assert _difference(straight, folded) > 1.0
    assert chain_pixel_fraction(straight) > 0.002  # the straight chains are drawn
    page.get_by_role("button", name="Play", exact=True).click()
    playing = wait_until(lambda: _run_label(page)[0], "the animation playing", page=page)
    assert 0 < playing < total
    # particles swing as the runs go by
    canvas_when(
        page,
        lambda image: _difference(scene_region(image), straight) > 0.2,
        "particles moving",
    )
    page.get_by_role("button", name="Pause", exact=True).click()
    page.wait_for_timeout(500)  # the page shows no sign of a pause: time for it to arrive
    held = _run_label(page)[0]
    page.wait_for_timeout(700)  # real time: a playing animation would move on meanwhile
    assert _run_label(page)[0] == held  # paused
    step.press("End")  # scrub to the end: folded again
    page.get_by_text(f"Run {total} of {total}").first.wait_for()


def _gizmo_handle(page, without: np.ndarray, timeout_ms: float = 15_000) -> list[tuple[int, int]]:
    """Canvas (x, y) points on the scale handle, best first: the middle of what the gizmo
    added to ``without`` (away from the GUI panel and notifications), then points on its
    upper part (the arrow head, the widest target), once it is drawn and still."""
    waited = 0.0
    while True:
        shown = still_canvas_image(page)
        changed = np.abs(shown.astype(int) - without.astype(int)).sum(axis=2) > 60
        h, w = changed.shape
        changed[: int(h * 0.2)] = False
        changed[:, int(w * 0.65) :] = False
        ys, xs = np.nonzero(changed)
        if len(xs) > 50:
            points = [(int(np.median(xs)), int(np.median(ys)))]
            for q in (0.15, 0.3):
                row = int(np.quantile(ys, q))
                near = np.abs(ys - row) <= 2
                points.append((int(np.median(xs[near])), row))
            return points
        assert waited < timeout_ms, "no gizmo handle on the canvas"
        page.wait_for_timeout(500)  # the poll (the handle is looked for on a still canvas)
        waited += 500


def _drag_up(page, x: int, y: int, pixels: int = 60) -> None:
    box = page.locator("canvas").first.bounding_box()
    page.mouse.move(box["x"] + x, box["y"] + y)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(box["x"] + x, box["y"] + y - pixels * k / 10)
        page.wait_for_timeout(40)  # real time: a hand's pace, which the drag previews follow
    page.mouse.up()


def _choose_gizmo(page, name: str) -> None:
    page.get_by_label("Gizmo", exact=True).click()
    page.get_by_role("option", name=name, exact=True).click()


def _handle_points(page) -> tuple[list[tuple[int, int]], np.ndarray]:
    """The scale handle's points for the camera as it is now (the gizmo's pixels against
    the still canvas without it), and the canvas with it drawn."""
    _choose_gizmo(page, "off")
    without = still_canvas_image(page)
    _choose_gizmo(page, "scale")
    points = _gizmo_handle(page, without)
    return points, still_canvas_image(page)


def test_dragging_the_scale_gizmo_rescales_the_model_and_undo_restores_it(app, page):
    # The animation test before this one leaves the scene settling: the handle is found
    # against a still canvas, or its position is taken from moving particles.
    scale = number_field(page, "Scale")
    # a drag that missed the thin handle turns the camera instead, and the handle moves
    # on the canvas: every try finds it anew (and takes the next of its points); on a
    # loaded machine a drag can also be lost whole
    for attempt in range(6):
        points, shown = _handle_points(page)
        _drag_up(page, *points[attempt % len(points)])
        with contextlib.suppress(PlaywrightTimeout):
            page.wait_for_function(
                "e => parseFloat(e.value) > 1.1", arg=scale.element_handle(), timeout=8_000
            )
            break
    page.wait_for_function(
        "e => parseFloat(e.value) > 1.1", arg=scale.element_handle(), timeout=20_000
    )
    canvas_when(
        page,
        lambda image: _difference(scene_region(image), scene_region(shown)) > 1.0,
        "the model drawn rescaled",
    )
    page.get_by_role("button", name="Undo").click()
    page.wait_for_function("e => e.value === '1'", arg=scale.element_handle(), timeout=20_000)
    _choose_gizmo(page, "off")


def test_import_a_plan_file_through_the_gui(app, page, tmp_path):
    settings = DisplaySettings(chains=5, particles_per_chain=40, height=120.0)
    design = Design(model=None, placement=Placement(), settings=settings)
    plan = MeshPipeline().compute(design).plan
    path = tmp_path / "five.plan.json"
    write_plan(plan, path)
    _expand(page, "Files")
    with page.expect_file_chooser() as chooser:
        page.get_by_role("button", name="Import plan").click()
    chooser.value.set_files(str(path))
    page.get_by_text("Imported five.plan.json").first.wait_for()
    page.get_by_text("5 chains × 40 particles").first.wait_for()
    # The summary names the plan file (not "no model (straight wall curves)"), the plan's
    # curves are not counted as edits, and the Example choice does not claim a model.
    page.get_by_text("five.plan.json (imported plan, no model)").first.wait_for()
    assert page.get_by_text("Edits: 0 (on the 5 curves of the imported plan)").first.is_visible()
    assert page.get_by_label("Example", exact=True).input_value() == "(no model)"
    assert number_field(page, "Chains").input_value() == "5"
    assert app.alive
