"""A flat cut-out in a real browser (docs/app.md "Flat models: the visible relief and the
silhouette"): the Summary says that nothing of it shows and offers its silhouette relief;
a silhouette depth raises the display off the wall by that much."""

from __future__ import annotations

import re

import trimesh

from .helpers import number_field, open_app, summary_text, upload, wait_until

EDGE = 10.0  # the app's default particle edge, mm


def _front_mm(text: str) -> float:
    """The front depth of the Summary's "Visible relief" line, mm."""
    found = re.search(r"Visible relief: front ([0-9.]+) mm", text)
    assert found, f"no visible relief in the summary: {text[:300]}"
    return float(found.group(1))


def _warnings(text: str) -> int:
    return int(re.search(r"Warnings: (\d+)", text).group(1))


def test_a_flat_cut_out_warns_and_its_silhouette_stands_out(server, page, tmp_path):
    plate = tmp_path / "cutout.stl"
    plate.write_bytes(trimesh.creation.box(extents=(200.0, 2.0, 260.0)).export(file_type="stl"))
    app = server()
    open_app(page, app.url)
    upload(page, "Upload model", plate)
    page.get_by_text("Nothing of the model shows").first.wait_for(timeout=60_000)
    text = summary_text(page)
    assert "cutout.stl" in text
    assert _front_mm(text) == 15.0  # straight chains: s + l, nothing stands out
    assert "0.0 mm = 0.0 l beyond a straight chain" in text
    assert _warnings(text) >= 1  # the low-relief warning counts
    offer = page.get_by_role("button", name=re.compile(r"Raise its silhouette \(45 mm\)"))
    assert offer.is_visible()
    page.screenshot(path=str(tmp_path / "flat-warning.png"))

    field = number_field(page, "Silhouette depth (mm)")
    field.fill("40")
    field.press("Enter")
    page.get_by_text("silhouette 40 mm").first.wait_for(timeout=60_000)
    text = summary_text(page)
    assert abs(_front_mm(text) - 40.0) <= EDGE
    assert "Nothing of the model shows" not in text
    wait_until(lambda: not offer.is_visible(), "the offer gone once the relief shows", page=page)
    page.screenshot(path=str(tmp_path / "flat-silhouette.png"))  # docs/images keeps one

    # off again, then the Summary's one-click offer raises the suggested silhouette
    field.fill("0")
    field.press("Enter")
    page.get_by_text("Nothing of the model shows").first.wait_for(timeout=60_000)
    offer.click()
    page.get_by_text("silhouette 45 mm").first.wait_for(timeout=60_000)
    assert field.input_value() == "45"
    assert abs(_front_mm(summary_text(page)) - 45.0) <= EDGE


def test_a_silhouette_depth_out_of_range_is_refused(server, page, tmp_path):
    plate = tmp_path / "cutout.stl"
    plate.write_bytes(trimesh.creation.box(extents=(200.0, 2.0, 260.0)).export(file_type="stl"))
    app = server()
    open_app(page, app.url)
    upload(page, "Upload model", plate)
    page.get_by_text("Nothing of the model shows").first.wait_for(timeout=60_000)
    field = number_field(page, "Silhouette depth (mm)")
    field.fill("5000")  # a chain of 160 particles of 10 mm reaches 800 mm
    field.press("Enter")
    page.get_by_text("Silhouette not changed").first.wait_for()
    assert "Nothing of the model shows" in summary_text(page)
    wait_until(lambda: field.input_value() == "0", "the field back on the design's 0", page=page)
