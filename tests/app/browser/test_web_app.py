"""The web app in a real browser: upload, bad upload, display settings, brush + undo, export,
and a look at the canvas itself."""

from __future__ import annotations

import json

import numpy as np

from .helpers import (
    canvas_image,
    canvas_when,
    chain_pixel,
    chain_pixel_fraction,
    number_field,
    open_app,
    scene_region,
    still_canvas_image,
    upload,
)


def test_canvas_shows_the_display(server, page):
    app = server()  # no mesh: a bundled example
    open_app(page, app.url)
    image = scene_region(canvas_image(page))
    # The chains' particles are drawn in their L / R colours; an empty scene has none.
    assert chain_pixel_fraction(image) > 0.005
    # And the picture is not one flat colour.
    assert image.reshape(-1, 3).std(axis=0).max() > 20


def test_upload_model_changes_summary(server, page, mesh):
    app = server()
    open_app(page, app.url)
    upload(page, "Upload model", mesh("face_illusion_vase.stl"))
    page.get_by_text("face_illusion_vase.stl").first.wait_for(timeout=60_000)
    assert page.get_by_text("24 chains").first.is_visible()


def test_bad_upload_notifies_and_keeps_the_plan(server, page, mesh, tmp_path):
    app = server(str(mesh("bunny.ply")))
    open_app(page, app.url, "bunny.ply")
    before = scene_region(canvas_image(page))
    broken = tmp_path / "broken.stl"
    broken.write_bytes(b"solid nothing\nthis is not an STL facet\n" * 3)
    upload(page, "Upload model", broken)
    page.get_by_text("Could not load broken.stl").first.wait_for()
    page.wait_for_timeout(1000)  # real time: a plan wrongly replaced would show meanwhile
    assert app.alive
    assert page.get_by_text("bunny.ply").first.is_visible()
    after = scene_region(canvas_image(page))
    assert chain_pixel_fraction(after) > 0.005
    assert np.abs(after.astype(int) - before.astype(int)).mean() < 5  # same plan on screen


def test_chain_count_updates_summary_and_scene(server, page):
    app = server()
    open_app(page, app.url, "24 chains")
    before = scene_region(canvas_image(page))
    field = number_field(page, "Chains")
    field.fill("12")
    field.press("Enter")
    page.get_by_text("12 chains").first.wait_for()
    differs = lambda image: np.abs(image.astype(int) - before.astype(int)).mean() > 1  # noqa: E731
    canvas_when(page, lambda image: differs(scene_region(image)), "the scene redrawn")
    after = scene_region(still_canvas_image(page))
    assert chain_pixel_fraction(after) > 0.002
    assert differs(after)  # the scene changed


def test_brush_stroke_by_clicking_the_scene_then_undo(server, page):
    app = server()
    open_app(page, app.url)
    page.get_by_label("Brush", exact=True).check()
    number_field(page, "Brush strength (mm)").fill("40")
    image = canvas_image(page)
    x, y = chain_pixel(image)
    box = page.locator("canvas").first.bounding_box()
    page.mouse.click(box["x"] + x, box["y"] + y)
    page.get_by_text("Edits: 1").first.wait_for()
    page.get_by_role("button", name="Undo").click()
    page.get_by_text("Edits: 0").first.wait_for()
    page.get_by_role("button", name="Redo").click()
    page.get_by_text("Edits: 1").first.wait_for()


def test_export_plan_matches_the_contract(server, page):
    app = server("--chains", "8")
    open_app(page, app.url, "8 chains")
    page.get_by_text("Files", exact=True).click()
    with page.expect_download() as download:
        page.get_by_role("button", name="Export plan").click()
    path = download.value.path()
    plan = json.loads(path.read_text(encoding="utf-8"))
    assert plan["format"] == "chainfold-plan" and plan["version"] == 1 and plan["units"] == "mm"
    display = plan["display"]
    assert display["chains"] == 8 == len(plan["chains"])
    for key in ("pitch", "particles_per_chain", "height", "standoff", "particle_mass_g"):
        assert key in display
    pitch = display["pitch"]
    for j, chain in enumerate(plan["chains"]):
        assert chain["index"] == j
        assert abs(chain["x"] - (j - 3.5) * pitch) < 1e-6
        assert chain["status"] in ("ok", "overflow")
        assert len(chain["particles"]) == display["particles_per_chain"]
        for particle in chain["particles"]:
            assert particle["fold"] in ("L", "R", "S")
            assert particle["role"] in ("curve", "tail", "spare")
            assert len(particle["vertices"]) == (4 if particle["fold"] == "S" else 3)
        assert chain["error_mm"] >= 0
        assert chain["curve"][0] == [display["standoff"] + plan["edge_length"] / 2, 0]
