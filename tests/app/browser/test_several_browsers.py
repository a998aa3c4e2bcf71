"""Several browsers on one server: every client's fields show the state the plan was made
from, and a new client sees no stale upload notification (docs/app.md "Several browsers")."""

from __future__ import annotations

import re
import time
from pathlib import Path

from .helpers import number_field, open_app, open_apps, summary_text, upload

ASSETS = Path(__file__).resolve().parents[3] / "assets" / "examples"


def _shown_chains(page) -> int | None:
    match = re.search(r"(\d+) chains ×", summary_text(page))
    return int(match.group(1)) if match else None


def _settled(pages, timeout: float = 30.0) -> tuple[list[str], list[int | None]]:
    """Wait until every page's Chains field and summary agree (or the timeout passes)."""
    deadline = time.monotonic() + timeout
    while True:
        fields = [number_field(p, "Chains").input_value() for p in pages]
        shown = [_shown_chains(p) for p in pages]
        agreed = len(set(fields)) == 1 and len(set(shown)) == 1 and fields[0] == str(shown[0])
        if agreed or time.monotonic() > deadline:
            return fields, shown
        pages[0].wait_for_timeout(250)


def test_two_browsers_changing_chains_at_once_agree_with_the_plan(server, browser):
    app = server("--chains", "8")
    pages = [browser.new_page(), browser.new_page()]
    try:
        for page in pages:
            page.set_default_timeout(30_000)
        open_apps(pages, app.url, "8 chains", scene=False)  # fields and summaries only
        for trial, values in enumerate([("33", "11"), ("7", "19"), ("14", "9"), ("5", "27")]):
            fields = [number_field(p, "Chains") for p in pages]
            for field, value in zip(fields, values, strict=True):
                field.fill(value)
            for field in fields:  # both changes reach the server within milliseconds
                field.press("Enter")
            got_fields, got_shown = _settled(pages)
            # (which value wins is the server's order of arrival; a field being typed into while
            # the other browser's value arrives may even combine them: any is fine, as long as
            # every client shows the one the plan was made from)
            assert got_shown[0] is not None, (trial, got_shown)
            assert got_fields == [str(got_shown[0])] * 2, (trial, got_fields, got_shown)
            assert got_shown == [got_shown[0]] * 2
            # and it stays so
            pages[0].wait_for_timeout(1500)  # real time: nothing flips back meanwhile
            assert _settled(pages, timeout=0)[0] == got_fields
        assert app.alive
    finally:
        for page in pages:
            page.close()


def _shows_upload(page) -> bool:
    """Whether ``page`` shows the uploaded model's plan: its summary names pyramid.stl (the
    summary only, as helpers.summary_text reads it: a notification naming the file does
    not count). No wait: False while there is no summary yet."""
    line = page.get_by_text("chains ×").first
    if not line.count():
        return False
    return "pyramid.stl" in line.locator("xpath=../..").inner_text(timeout=5_000)


def test_a_new_browser_sees_no_stale_upload_notification(server, browser):
    app = server("--chains", "4")
    first = browser.new_page()
    late = browser.new_page()
    try:
        first.set_default_timeout(30_000)
        late.set_default_timeout(30_000)
        open_app(first, app.url, scene=False)
        upload(first, "Upload model", ASSETS / "pyramid.stl")
        first.get_by_text("Loaded pyramid.stl").first.wait_for()
        first.wait_for_timeout(3000)  # past the grace period of the upload's acknowledgements
        late.goto(app.url)
        # A replayed notification comes with the messages a new client is sent first, in
        # order: the upload's acknowledgements before the uploaded model's plan. So watch
        # until the late page shows that plan, and a second more for the notification to
        # be drawn (it shows at once).
        stale = []
        deadline, loaded = time.monotonic() + 30.0, False
        while time.monotonic() < deadline:
            stale += late.get_by_text(re.compile("Uploading")).all_inner_texts()
            if not loaded and _shows_upload(late):
                deadline, loaded = time.monotonic() + 1.0, True
            late.wait_for_timeout(100)  # the poll of a real-time window
        assert loaded, "the late browser never showed the uploaded model's plan"
        assert stale == []
        assert number_field(late, "Chains").input_value() == "4"
    finally:
        first.close()
        late.close()
