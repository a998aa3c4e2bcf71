"""Fields and tabs in a real browser: two tabs editing Chains at once end in step with the
plan and the undo history (every order of three edits), a number field refuses "3OO" with a
notification and keeps its last good value, and clicking a chain opens the Chain inspector.

One server and two pages for the module; every wait is on a condition.
"""

from __future__ import annotations

import itertools
import re
import time
from pathlib import Path

import pytest

from .conftest import Server
from .helpers import canvas_image, chain_pixel, number_field, summary_text

ROOT = Path(__file__).resolve().parents[3]
MODEL = ROOT / "assets" / "examples" / "pyramid.stl"  # small: a re-plan is quick
SHOTS = ROOT / "build" / "screenshots"


@pytest.fixture(scope="module")
def app():
    # a typed number commits after 1.5 s here: scripted edits on a busy machine can be
    # further apart than the 0.6 s a person's keystrokes are (then they are one after the
    # other, and a commit can reach a tab between its own two steps)
    server = Server("--chains", "8", str(MODEL), env={"CHAINFOLD_FIELD_SETTLE_S": "1.5"})
    yield server
    server.stop()


def _open(page, url: str) -> None:
    page.set_default_timeout(30_000)
    page.goto(url)
    page.get_by_text("chains ×").first.wait_for(timeout=120_000)


@pytest.fixture(scope="module")
def pages(browser, app):
    pages = [browser.new_page(), browser.new_page()]
    for page in pages:
        _open(page, app.url)
    yield pages
    for page in pages:
        page.close()


#: What ``_state`` reads, in one round trip to the page (three locator reads per tab and
#: poll took seconds on a loaded machine): the input of the label "Chains" (as
#: helpers.number_field finds it), the first "N chains ×" (the summary's), the Undo button.
_STATE_JS = """() => {
  const label = [...document.querySelectorAll("label")]
    .find(l => l.textContent.trim() === "Chains");
  const flex = label && label.closest("div[class*='mantine-Flex-root']");
  const input = flex && flex.querySelector("input");
  const count = document.body.innerText.match(/(\\d+) chains ×/);
  const undo = [...document.querySelectorAll("button")]
    .find(b => b.innerText.trim().startsWith("Undo"));
  return [input ? input.value : null, count ? Number(count[1]) : null,
          undo ? undo.innerText : ""];
}"""


def _state(page) -> tuple[str, int | None, str]:
    """(the Chains field's text, the summary's chain count, the Undo button's label)."""
    field, count, undo = page.evaluate(_STATE_JS)
    return field, count, undo


def _agreed(pages, timeout: float = 60.0) -> list[tuple]:
    """Every page's state once they agree with each other and with the plan: the field shows
    the summary's chain count, and Undo names that count as where the last change went."""
    deadline = time.monotonic() + timeout
    while True:
        states = [_state(p) for p in pages]
        field, shown, undo = states[0]
        ok = (
            len(set(states)) == 1
            and shown is not None
            and field == str(shown)
            and re.search(rf"→ {shown}\b", undo) is not None
        )
        if ok or time.monotonic() > deadline:
            return states
        pages[0].wait_for_timeout(100)


#: Every order of the three edits (one per tab and one more): each sequence of three tabs
#: in which both occur, 2**3 - 2 = 6 of them, so no order is left to chance.
ORDERS = [o for o in itertools.product((0, 1), repeat=3) if len(set(o)) == 2]
#: How each edit is made, one pattern per order: "fill" (the text at once) or "type"
#: (emptied, then typed key by key). The first four rows are a covering array: every two
#: of the three edits meet in each of fill/fill, fill/type, type/fill and type/type.
MODES = [
    ("type", "fill", "fill"),
    ("fill", "fill", "type"),  # a, b, a as seed 14 of the seeded test that found the race
    ("fill", "type", "fill"),
    ("type", "type", "type"),
    ("fill", "type", "type"),
    ("type", "type", "fill"),
]
#: The typed values, 3-20 each once (one and two digits mixed): every edit changes the
#: count in force (8 at the start), and a count left from an earlier order can never pass
#: for one the tabs typed. The second row is seed 14's (on the code before the fix it
#: ended on 110 chains, a mix of two texts: docs/app.md "Browser tests").
VALUES = [(12, 5, 17), (19, 10, 11), (8, 3, 15), (6, 13, 4), (20, 7, 16), (9, 18, 14)]
#: The orders after which a newly opened tab must show the same (one ends in typed text,
#: one in a fill; a fresh tab costs a few seconds).
FRESH_AFTER = (1, 5)


def _edit(page, mode: str, value: int) -> None:
    """A tab's edit of Chains: filled at once, or emptied (a key that empties the field:
    Backspace over the text) and typed key by key, 30 ms apart (a quick typist)."""
    field = number_field(page, "Chains")
    if mode == "fill":
        field.fill(str(value))
    else:
        field.fill("")
        field.press_sequentially(str(value), delay=30)


# 6 orders, each waiting for its commit (1.5 s) and its plan in both tabs, and two fresh
# tabs: 35-40 s alone, more under -n 3 on 2 cores at a load of 8-12
@pytest.mark.timeout(300)
def test_two_tabs_editing_chains_at_once_end_in_step_with_the_plan(browser, app, pages):
    assert sorted(v for case in VALUES for v in case) == list(range(3, 21))
    a, b = pages
    for case, (order, modes, typed) in enumerate(zip(ORDERS, MODES, VALUES, strict=True)):
        # the three edits right after each other (well within the time a text rests before
        # it is committed: the edits are concurrent)
        values = {}
        for tab, mode, value in zip(order, modes, typed, strict=True):
            _edit(pages[tab], mode, value)
            values[tab] = value  # each tab's last value
        states = _agreed(pages)
        if case in FRESH_AFTER:  # a tab opened now shows the same
            fresh = browser.new_page()
            try:
                _open(fresh, app.url)
                states = _agreed([a, b, fresh])
            finally:
                fresh.close()
        field, shown, undo = states[0]
        what = (order, modes, typed, states)
        assert len(set(states)) == 1 and field == str(shown), what
        assert re.search(rf"→ {shown}\b", undo), what
        # the last change won: one of the values a tab typed, never a mix of the two texts
        assert shown in values.values(), what
    # the history is the one the tabs showed: Undo in one tab goes back in all of them
    before = int(re.search(r"Undo: Chains (\d+) →", _state(b)[2]).group(1))
    b.get_by_role("button", name=re.compile(r"^Undo")).first.click()
    deadline = time.monotonic() + 30
    while _state(a)[:2] != (str(before), before) and time.monotonic() < deadline:
        a.wait_for_timeout(100)
    assert [s[:2] for s in (_state(a), _state(b))] == [(str(before), before)] * 2
    assert app.alive


def _summary_line(page) -> str:
    return re.search(r"\d+ chains × \d+ particles", summary_text(page)).group(0)


def _still(page, locator, timeout: float = 10.0) -> None:
    """Wait until ``locator``'s box stops moving (a notification sliding in)."""
    deadline = time.monotonic() + timeout
    before = locator.bounding_box()
    while time.monotonic() < deadline:
        page.wait_for_timeout(100)
        now = locator.bounding_box()
        if now == before and now is not None and now["y"] >= 0:
            return
        before = now


def test_a_typo_in_height_is_refused_and_the_field_keeps_its_value(app, pages):
    page = pages[0]
    webgl = page.get_by_text("Software WebGL rendering detected")  # Chromium without a GPU
    if webgl.count():
        webgl.locator("xpath=../..").get_by_role("button").first.click()
        webgl.first.wait_for(state="detached")
    field = number_field(page, "Height (mm)")
    kept = field.input_value()
    before = _summary_line(page)
    field.click()
    field.press("Control+A")
    for key in "3OO":
        field.press(key)
    note = page.get_by_text(f'Height (mm): "3OO" is not a number; kept {kept}')
    note.first.wait_for()
    deadline = time.monotonic() + 10
    while field.input_value() != kept and time.monotonic() < deadline:
        page.wait_for_timeout(50)
    assert field.input_value() == kept
    assert number_field(pages[1], "Height (mm)").input_value() == kept
    SHOTS.mkdir(parents=True, exist_ok=True)
    _still(page, note.first)  # the notification has slid in: the picture for docs/app.md
    page.screenshot(path=str(SHOTS / "number-refused.png"))
    # "abc" does not blank the field either, and nothing was re-planned
    field.fill("abc")
    page.get_by_text(f'Height (mm): "abc" is not a number; kept {kept}').first.wait_for()
    deadline = time.monotonic() + 10
    while field.input_value() != kept and time.monotonic() < deadline:
        page.wait_for_timeout(50)
    assert field.input_value() == kept and _summary_line(page) == before
    # a whole number for Chains
    number_field(page, "Chains").fill("7.5")
    whole = re.compile(r'^Chains: "7\.5" is not a whole number; kept \d+$')
    page.get_by_text(whole).first.wait_for()


def test_clicking_a_chain_opens_the_chain_inspector(app, pages):
    page = pages[0]
    heading = page.get_by_text(re.compile(r"^Chain \d+ at x = -?\d+\.\d mm — "))
    pick = page.get_by_text("Pick a chain here or click one in the scene.")
    assert pick.count() == 1 and not pick.first.is_visible()  # folded at the start
    image = canvas_image(page)
    x, y = chain_pixel(image)
    box = page.locator("canvas").first.bounding_box()
    page.mouse.click(box["x"] + x, box["y"] + y)
    heading.first.wait_for()  # opened, with the chain's figures
    index = int(re.match(r"Chain (\d+)", heading.first.inner_text()).group(1))
    assert page.get_by_label("Chain", exact=True).input_value() == str(index)
    page.screenshot(path=str(SHOTS / "inspector-opened.png"))
    # folded by hand, a click on the chain already selected opens it again
    page.get_by_text("Chain inspector", exact=True).click()
    heading.first.wait_for(state="hidden")
    page.mouse.click(box["x"] + x, box["y"] + y)
    heading.first.wait_for()
    assert page.get_by_label("Chain", exact=True).input_value() == str(index)
