"""A checked fix in a real browser: too few particles overflow every chain; the Summary
offers a fix only once its dry run is done, worded with its figures, and Apply applies it
(the field, the plan and the overflow count follow)."""

from __future__ import annotations

import re
from pathlib import Path

from .helpers import number_field, open_app, set_number, summary_text

SHOTS = Path(__file__).resolve().parents[3] / "build" / "screenshots"

FIX = r"^Fix: (.+?): overflows (\d+) → (\d+), front miss (\d+) → (\d+) mm \(checked\)$"


def test_an_overflowing_design_gets_a_checked_fix_and_apply_applies_it(server, page):
    app = server()  # the bundled building, 24 chains
    open_app(page, app.url, "24 chains")
    set_number(page, "Particles per chain", "30")
    page.get_by_text(re.compile(r"Overflows: [1-9]")).first.wait_for(timeout=60_000)
    line = page.get_by_text(re.compile(FIX)).first  # Playwright: no named groups
    line.wait_for(timeout=90_000)
    shown = line.inner_text().strip()
    label, before, after, _, _ = re.match(FIX, shown).groups()
    overflows = int(re.search(r"Overflows: (\d+)", summary_text(page)).group(1))
    # the figures are the shown plan's, and the fix removes every overflow
    assert int(before) == overflows > 0 and int(after) == 0
    button = page.get_by_role("button", name=f"Apply: {label}")
    assert button.is_visible()
    # the summary offers no other (unchecked) fix
    lines = [t.strip() for t in summary_text(page).splitlines()]
    assert [t for t in lines if t.startswith("Fix:")] == [shown]
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.get_by_text(re.compile(r"^Warnings: \d+ \(\d+ kinds?\), what to change")).first.click()
    page.get_by_text(re.compile(r"\(checked\)$")).nth(1).wait_for()  # its kind's line too
    page.get_by_text("chains ×").first.scroll_into_view_if_needed()
    page.evaluate(  # the picture without the notifications (they close by themselves)
        "document.querySelectorAll('.mantine-Notification-root')"
        ".forEach(e => { e.style.visibility = 'hidden'; })"
    )
    page.screenshot(path=str(SHOTS / "checked-fix.png"))
    button.click()
    page.get_by_text("Overflows: 0").first.wait_for(timeout=60_000)
    particles = re.search(r"Raise Particles per chain to (\d+)", label)
    if particles:
        field = number_field(page, "Particles per chain")
        assert field.input_value() == particles.group(1)
    assert not page.get_by_role("button", name=f"Apply: {label}").is_visible()
    page.screenshot(path=str(SHOTS / "checked-fix-applied.png"))
