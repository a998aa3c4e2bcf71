"""Checked number fields (app/web/number_field.py): what a typed text reads as, and what the
field does with it on a real viser server (no browser): commit after the text rests, refuse
with a notification naming the field and the text, keep and show the last good value."""

from __future__ import annotations

import asyncio
import threading
import time
from types import SimpleNamespace

import pytest

from chainfold.app.web.number_field import (
    PARTIAL_SETTLE_S,
    NumberField,
    NumberRefused,
    format_number,
    is_partial,
    parse_number,
)


@pytest.mark.parametrize(
    "text, number",
    [(" 300 ", 300.0), ("3e2", 300.0), ("-0", 0.0), ("+2.5", 2.5), (".5", 0.5), ("7.", 7.0)],
)
def test_numbers_people_type_are_read(text, number):
    got = parse_number(text)
    assert got == number and isinstance(got, float)
    assert str(got) != "-0.0"


@pytest.mark.parametrize(
    "text, why",
    [
        ("3OO", "is not a number"),
        ("abc", "is not a number"),
        ("", "is empty"),
        ("   ", "is empty"),
        ("1,5", "is not a number (a decimal point, not a comma: 1.5)"),
        ("inf", "is not a number"),
        ("nan", "is not a number"),
        ("-infinity", "is not a number"),
        ("1_000", "is not a number"),
        ("0x10", "is not a number"),
        ("1e999", "is too large"),
        ("3 00", "is not a number"),
    ],
)
def test_what_is_not_a_number_is_refused_with_the_reason(text, why):
    with pytest.raises(NumberRefused) as refused:
        parse_number(text)
    assert str(refused.value) == why


def test_counts_are_whole_numbers_within_the_field_s_bounds():
    assert parse_number("12", whole=True) == 12 and isinstance(parse_number("12", whole=True), int)
    assert parse_number("1.2e1", whole=True) == 12
    assert parse_number("30.0", whole=True, low=1, high=512) == 30
    for text, why in [
        ("12.5", "is not a whole number"),
        ("0", "is below 1"),
        ("513", "is above 512"),
        ("-3", "is below 1"),
    ]:
        with pytest.raises(NumberRefused, match=why):
            parse_number(text, whole=True, low=1, high=512)
    assert parse_number("100", low=0.01, high=100.0) == 100.0
    with pytest.raises(NumberRefused, match="is below 0.01"):
        parse_number("0.001", low=0.01, high=100.0)


def test_a_field_shows_numbers_without_noise():
    assert [format_number(v) for v in (300.0, 16.5, 0.1, -0.0, 12, 1e-5, 2e20)] == [
        "300",
        "16.5",
        "0.1",
        "0",
        "12",
        "1e-05",
        "2e+20",
    ]


class _Client:
    client_id = 7


def _field(server, notes, **options):
    return NumberField(
        server.gui,
        "Height (mm)",
        300.0,
        notify=lambda client, title, body: notes.append((client, title)),
        settle_s=0.05,
        **options,
    )


def _type(field, *texts, client=None):
    """What viser does when a client types: set the server's text, then run the callbacks."""
    client = client or _Client()
    for text in texts:
        field.handle._impl.value = text
        asyncio.run(field._typed(SimpleNamespace(client=client, client_id=client.client_id)))


def _wait(condition, timeout=5.0):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.01)


def test_a_typo_is_refused_the_last_good_value_kept_and_shown(server):
    notes, commits = [], []
    field = _field(server, notes)
    field.on_update(lambda event: commits.append(event.target.value))
    client = _Client()
    _type(field, "3", "3O", "3OO", client=client)  # one keystroke after another
    _wait(lambda: notes)
    assert notes == [(client, 'Height (mm): "3OO" is not a number; kept 300')]
    assert commits == [] and field.value == 300.0
    _wait(lambda: field.handle.value == "300")  # every client is sent the last good value


def test_a_number_is_committed_once_its_text_rests(server):
    notes, commits = [], []
    field = _field(server, notes)
    field.on_update(lambda event: commits.append((event.client.client_id, event.target.value)))
    _type(field, "2", "25", "250")
    _wait(lambda: commits)
    time.sleep(0.15)
    assert commits == [(7, 250.0)] and notes == []  # not 2, 25 and 250
    assert field.value == 250.0 and field.handle.value == "250"
    _type(field, " 3e2 ")
    _wait(lambda: len(commits) == 2)
    assert commits[-1] == (7, 300.0)
    _wait(lambda: field.handle.value == "300")  # shown as it was understood


def test_a_count_field_refuses_fractions_and_values_out_of_its_bounds(server):
    notes = []
    field = NumberField(
        server.gui,
        "Chains",
        16,
        notify=lambda client, title, body: notes.append(title),
        whole=True,
        low=1,
        high=512,
        settle_s=0.02,
    )
    for count, text in enumerate(("2.5", "0", "600"), start=1):
        _type(field, text)
        _wait(lambda count=count: len(notes) == count)
        # the refusal is said, then the last good value shown: typing before that would
        # race the server's own setting of the text this stand-in for viser reads
        _wait(lambda: field.handle.value == "16")
    assert notes == [
        'Chains: "2.5" is not a whole number; kept 16',
        'Chains: "0" is below 1; kept 16',
        'Chains: "600" is above 512; kept 16',
    ]
    assert field.value == 16 and isinstance(field.value, int)


def test_showing_waits_for_the_text_being_typed(server):
    notes, commits = [], []
    field = NumberField(
        server.gui,
        "Pitch (mm)",
        20.0,
        notify=lambda *a: notes.append(a),
        settle_s=0.3,
    )
    field.on_update(lambda event: commits.append(event.target.value))
    _type(field, "2")
    field.show(30.0)  # another change arrives while someone types: their text stays
    assert field.handle.value == "2" and field.value == 30.0
    _wait(lambda: commits)
    assert commits == [2.0] and field.handle.value == "2"
    field.show(25.0)  # nothing typed: shown at once
    assert field.handle.value == "25" and field.value == 25.0


def test_a_number_every_client_was_shown_is_not_sent_again(server):
    """A plan published while someone types shows the fields again: their keystroke, which
    viser holds but the field has not handled yet (still on its way), is left alone."""
    field = _field(server, [])
    field.handle._impl.value = "1"  # what viser does first when a keystroke arrives
    field.show(300.0)  # the number every client was shown: nothing is sent
    assert field.handle.value == "1"
    field.show(250.0)  # a new number is
    assert field.handle.value == "250" and field.value == 250.0


def test_keystrokes_are_not_echoed_to_other_clients_and_commits_run_one_at_a_time(server):
    field = _field(server, [])
    assert field.handle._impl.sync_cb is None
    running, overlaps = [0], []
    lock = threading.Lock()

    def slow(event):
        with lock:
            running[0] += 1
            overlaps.append(running[0])
        time.sleep(0.05)
        with lock:
            running[0] -= 1

    field.on_update(slow)
    for k in range(5):
        _type(field, str(10 + k))
        time.sleep(0.06)  # each text rests long enough to commit
    _wait(lambda: field.value == 14.0 and running[0] == 0)
    assert max(overlaps) == 1
    assert field.value == 14.0


def test_an_emptied_field_waits_longer_for_the_new_number(server):
    assert [is_partial(t) for t in ("", "-", "2.", ".", "1e", "1e+", "2", "abc", "1,")] == [
        True,
        True,
        False,  # "2." is a number (2)
        True,
        True,
        True,
        False,
        False,
        False,
    ]
    notes, commits = [], []
    field = _field(server, notes)  # SETTLE 0.05 s; an emptied field waits PARTIAL_SETTLE_S
    field.on_update(lambda event: commits.append(event.target.value))
    _type(field, "")
    time.sleep(0.3)
    assert notes == [] and commits == []  # still choosing
    _type(field, "4", "42")
    _wait(lambda: commits)
    assert commits == [42.0] and notes == []
    _type(field, "")
    _wait(lambda: notes, timeout=PARTIAL_SETTLE_S + 5)
    assert notes[0][1] == 'Height (mm): "" is empty; kept 42'
    assert field.value == 42.0


def test_a_change_its_panel_could_not_apply_is_said_and_the_value_kept(server):
    """The callbacks run on a timer thread: an error there is a notification, and the field
    shows its last good value again, never a traceback with the typed text left."""
    notes = []
    field = _field(server, notes)

    def fails(event):
        raise RuntimeError("the planner is gone")

    field.on_update(fails)
    client = _Client()
    _type(field, "250", client=client)
    _wait(lambda: notes)
    assert notes == [(client, "Height (mm): 250 was not applied; kept 300")]
    assert field.value == 300.0
    _wait(lambda: field.handle.value == "300")
