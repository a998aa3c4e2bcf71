"""A result that arrives in the background never undoes what the user is doing in a panel,
in a real browser against the app in this process.

What a user types or picks reaches the server a little later (a loaded machine, a slow
network): the page's messages to the server are held back here (``HOLD``) while a plan of
another change is published, so a keystroke or a pick is on its way when the plan lands.
The typed text and the pick stay; once the messages arrive they are applied. An open
dropdown stays open and in place while the checked-fix dry run finishes under it.
"""

from __future__ import annotations

import re
import threading

import pytest

from chainfold.app.web.app import WebApp
from chainfold.app.web.panels.display import changed
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

from .helpers import choose, number_field, open_app, set_number, sync_browser, wait_until

#: Holds the page's messages to the server (viser posts them to its websocket worker)
#: between ``__hold()`` and ``__release()``, then sends them in order.
HOLD = """
(() => {
  const post = Worker.prototype.postMessage;
  let held = null;
  Worker.prototype.postMessage = function (data, ...rest) {
    if (held !== null && data && data.type === "send") { held.push([this, data, rest]); return; }
    return post.call(this, data, ...rest);
  };
  window.__hold = () => { held = []; };
  window.__release = () => {
    const out = held || []; held = null;
    for (const [worker, data, rest] of out) post.call(worker, data, ...rest);
  };
})();
"""


@pytest.fixture(scope="module")
def app():
    if not example_names():
        pytest.skip("no bundled example models")
    app = WebApp(port=0, model=read_example(example_names()[0]), settings=DisplaySettings(chains=8))
    assert app.wait_idle(60)
    yield app
    app.stop()


@pytest.fixture(scope="module")
def page(browser, app):
    page = browser.new_page()
    page.set_default_timeout(30_000)
    page.add_init_script(HOLD)
    open_app(page, app.url, "8 chains")
    yield page
    page.close()


def _publish(app, page, name: str, value) -> None:
    """A plan of another change (``name`` = ``value``) published and handled by the page."""
    app.session.change(lambda design: changed(design, name, value))
    assert app.wait_idle(60)
    sync_browser(app.server, page)


def test_a_plan_landing_while_the_user_types_and_picks_leaves_their_text_and_pick(app, page):
    chains, fill = number_field(page, "Chains"), page.get_by_label("Fill", exact=True)
    page.evaluate("window.__hold()")
    try:
        chains.fill("6")  # typed, still on its way
        choose(page, "Fill", "relief")  # picked, still on its way
        _publish(app, page, "pitch", 25.0)  # another change's plan lands meanwhile
        assert number_field(page, "Pitch (mm)").input_value() == "25"  # it is shown
        assert chains.input_value() == "6", "the typed text was overwritten"
        assert fill.input_value() == "relief", "the pick was undone"
    finally:
        page.evaluate("window.__release()")
    page.get_by_text("6 chains ×").first.wait_for()  # both arrived and were applied
    wait_until(lambda: app.session.design.fill == "relief", "Fill: relief applied", page=page)
    assert app.wait_idle(60)
    assert app.session.design.settings.chains == 6
    assert chains.input_value() == "6" and fill.input_value() == "relief"


def test_an_open_dropdown_stays_in_place_while_the_fix_check_finishes(app, page):
    gate = threading.Event()
    ready = app.ctx.fixes_ready

    def held(result, check):  # the fix check's result waits until the list is open
        if result.design.settings.particles_per_chain == 30:
            gate.wait(60)
        ready(result, check)

    app.ctx.fixes_ready = held
    try:
        set_number(page, "Particles per chain", "30")  # overflows: fixes to check
        page.get_by_text(re.compile(r"chains × 30 particles")).first.wait_for(timeout=60_000)
        page.get_by_text("being checked by a dry run").first.wait_for()
        page.get_by_label("Units", exact=True).click()
        option = page.get_by_role("option", name="m", exact=True)
        option.wait_for()
        before = option.bounding_box()
        gate.set()
        page.get_by_text(re.compile(r"^Fix: .*\(checked\)$")).first.wait_for(timeout=60_000)
        sync_browser(app.server, page)
        after = option.bounding_box()
        assert option.is_visible(), "the list closed"
        assert abs(after["y"] - before["y"]) <= 1 and abs(after["x"] - before["x"]) <= 1
        option.click()
    finally:
        gate.set()
        app.ctx.fixes_ready = ready
    page.get_by_text(re.compile(r"^Size: .* mm \(units: m, chosen here\)")).first.wait_for()
