"""Checked number fields: the text a user typed, parsed on the server, a refusal said aloud.

viser's number input parses in the browser and sends only what it could read: "3OO"
arrives as 3 and "abc" as nothing (the field goes blank while the old number stays in
force), so the server can neither refuse a typo nor restore the field. A ``NumberField``
is a text field read on the server instead:

- the text is committed once it has rested for ``SETTLE_S`` (viser reports no Enter and
  no blur; a keystroke in any client restarts the wait), so typing "300" commits 300,
  not 3, 30 and 300, and "3OO" is refused whole instead of its "3" being taken; the
  start of a number ("", "-", "1e") waits ``PARTIAL_SETTLE_S``, since whoever emptied
  the field is still choosing the new number;
- ``parse_number`` reads it: a finite decimal number ("3e2" and " 300 " are 300), a
  whole number for counts, within the field's own bounds; anything else is refused
  with the reason, in viser's notification style to the client that typed it
  (``Height (mm): "3OO" is not a number; kept 300``), and every client's field shows
  the last good value again;
- the field does not echo keystrokes to the other clients (viser does for its own
  inputs, so two people typing in one field at once typed into each other's text);
  every client is shown the committed value (``show``), and a client that connects
  later gets that value, never a half-typed text. ``show`` defers while a text is
  waiting to be committed, so nobody's typing is overwritten mid-word, and sends
  nothing when every client was shown that number already: a plan published while
  someone types (their keystroke still on its way to the server, which cannot know of
  it) leaves their text alone. A commit always sends, since the client that typed
  holds a text no other client has.

Range checks of the design (``DisplaySettings``, planner/ranges.py) stay with the panel
that applies the number: the field only reads it. docs/app.md "Number fields".
"""

from __future__ import annotations

import math
import os
import re
import threading
from collections.abc import Callable

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.shared_fields import keep_local, show

__all__ = [
    "NumberField",
    "NumberRefused",
    "PARTIAL_SETTLE_S",
    "SETTLE_S",
    "is_partial",
    "add_number_field",
    "format_number",
    "parse_number",
]

#: How long a typed text rests before it is committed (s): longer than the pause
#: between two keystrokes of one number, short enough to feel like Enter.
#: CHAINFOLD_FIELD_SETTLE_S changes it (the browser tests raise it on a busy machine, where
#: the pause between two scripted edits can exceed it).
SETTLE_S = float(os.environ.get("CHAINFOLD_FIELD_SETTLE_S", "0.6"))
#: How long a text that is the start of a number ("", "-", ".", "1e") rests before it is
#: refused: someone who emptied the field is still choosing the new number.
PARTIAL_SETTLE_S = 3.0

# A decimal number as people type it: sign, digits with at most one point, an exponent.
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
# The start of one, not yet a number.
_PARTIAL = re.compile(r"[+-]?\.?|[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?")


class NumberRefused(ValueError):
    """A text that is not an acceptable number; ``str`` says why ("is not a number")."""


def parse_number(
    text: str, *, whole: bool = False, low: float | None = None, high: float | None = None
) -> float | int:
    """The number ``text`` states, or NumberRefused saying why it is not one.

    Whitespace around it is ignored; "-0" is 0; a whole number ("12", "1.2e1") is an int
    when ``whole``; ``low`` and ``high`` bound it (inclusive).

    >>> parse_number(" 3e2 ")
    300.0
    >>> parse_number("3OO")
    Traceback (most recent call last):
    ...
    chainfold.app.web.number_field.NumberRefused: is not a number
    """
    stripped = text.strip()
    if not stripped:
        raise NumberRefused("is empty")
    if re.fullmatch(r"[+-]?\d+,\d+", stripped):
        point = stripped.replace(",", ".")
        raise NumberRefused(f"is not a number (a decimal point, not a comma: {point})")
    if not _NUMBER.fullmatch(stripped):
        raise NumberRefused("is not a number")
    number = float(stripped) + 0.0  # + 0.0 turns -0.0 into 0.0
    if not math.isfinite(number):
        raise NumberRefused("is too large")
    if whole:
        if not number.is_integer():
            raise NumberRefused("is not a whole number")
        number = int(number)
    if low is not None and number < low:
        raise NumberRefused(f"is below {format_number(low)}")
    if high is not None and number > high:
        raise NumberRefused(f"is above {format_number(high)}")
    return number


def is_partial(text: str) -> bool:
    """Whether ``text`` is the start of a number that is not one yet ("", "-", ".", "1e").

    >>> [is_partial(t) for t in ("", " - ", "1e", "1e-", "12", "3OO")]
    [True, True, True, True, False, False]
    """
    return _PARTIAL.fullmatch(text.strip()) is not None


def format_number(value: float | int) -> str:
    """The text a field shows for ``value``: "300" for 300.0, "16.5", "1e-05".

    >>> format_number(300.0), format_number(16.5), format_number(-0.0)
    ('300', '16.5', '0')
    """
    number = float(value) + 0.0
    if number.is_integer() and abs(number) < 1e15:
        return str(int(number))
    return repr(number)


class NumberField:
    """A text field that holds a checked number; ``value`` is the last good one.

    ``notify(client, title, body)`` shows a refusal to the client that typed it.
    ``on_update(func)`` registers ``func(event)`` for a committed number (``event.client``
    typed it, ``event.target`` is this field), run on a timer thread, one commit at a time.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        label: str,
        value: float,
        *,
        notify: Callable[[viser.ClientHandle | None, str, str], object],
        whole: bool = False,
        low: float | None = None,
        high: float | None = None,
        hint: str | None = None,
        settle_s: float = SETTLE_S,
    ) -> None:
        self.whole, self.low, self.high = whole, low, high
        self._notify = notify
        self._settle_s = settle_s
        self._value = self._coerce(value)
        self._sent = self._value  # the number every client was shown last
        self._lock = threading.Lock()  # the value, the pending text and the sent number
        self._commit_lock = threading.Lock()  # one commit at a time
        self._pending: tuple[int, str, viser.ClientHandle | None, int | None] | None = None
        self._seq = 0
        self._callbacks: list[Callable] = []
        self.handle = gui.add_text(label, format_number(self._value), hint=hint)
        keep_local(self.handle)
        self.handle.on_update(self._typed)

    # -- what panels use ----------------------------------------------------------
    @property
    def value(self) -> float | int:
        with self._lock:
            return self._value

    @property
    def label(self) -> str:
        return self.handle.label

    @property
    def hint(self) -> str | None:
        return self.handle.hint

    def on_update(self, func: Callable) -> Callable:
        self._callbacks.append(func)
        return func

    def show(self, value: float) -> None:
        """Make ``value`` the field's number and show it to every client (after the text
        being typed is committed, when there is one; not again when they were shown it)."""
        with self._lock:
            self._value = self._coerce(value)
            if self._pending is not None:
                return  # its commit shows the value then
            if self._value != self._sent:
                self._send_locked()

    # -- typing and committing ------------------------------------------------------
    async def _typed(self, event: viser.GuiEvent) -> None:
        """On viser's event loop, right as the text arrives: remember it and its sender."""
        if event.client is None:  # the server showing a value
            return
        text = str(self.handle.value)
        with self._lock:
            self._seq += 1
            self._pending = (self._seq, text, event.client, event.client_id)
            seq = self._seq
        rest = max(self._settle_s, PARTIAL_SETTLE_S) if is_partial(text) else self._settle_s
        timer = threading.Timer(rest, self._settled, args=(seq,))
        timer.daemon = True
        timer.start()

    def _settled(self, seq: int) -> None:
        with self._commit_lock:
            with self._lock:
                if self._pending is None or self._pending[0] != seq:
                    return  # a newer text is waiting (or this one was committed)
                _, text, client, client_id = self._pending
                self._pending = None
                kept = self._value
            try:
                number = parse_number(text, whole=self.whole, low=self.low, high=self.high)
            except NumberRefused as why:
                self._notify(
                    client,
                    f'{self.label}: "{text.strip()}" {why}; kept {format_number(kept)}',
                    "The field shows the last good value again.",
                )
            else:
                with self._lock:
                    self._value = number
                event = viser.GuiEvent(client=client, client_id=client_id, target=self)
                try:
                    for func in self._callbacks:
                        func(event)
                except Exception as error:  # on a timer thread: said, never a traceback
                    with self._lock:
                        self._value = kept
                    self._notify(
                        client,
                        f"{self.label}: {format_number(number)} was not applied; kept "
                        f"{format_number(kept)}",
                        str(error) or type(error).__name__,
                    )
            with self._lock:
                if self._pending is None:
                    self._send_locked()

    def _coerce(self, value: float) -> float | int:
        return int(round(value)) if self.whole else float(value)

    def _send_locked(self) -> None:
        show(self.handle, format_number(self._value))
        self._sent = self._value


def add_number_field(ctx: AppContext, label: str, value: float, **options) -> NumberField:
    """A NumberField in the current GUI container whose refusals are AppContext
    notifications (red, like every refusal of the app)."""
    return NumberField(
        ctx.server.gui,
        label,
        value,
        notify=lambda client, title, body: ctx.notify(client, title, body, Tone.ERROR),
        **options,
    )
