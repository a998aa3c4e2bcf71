"""Warnings that carry their kind and figures, not only their words.

The planner's warnings (a chain's ``warnings``, the display's ``extra["warnings"]``) and the
fold analysis's ``problems`` are texts: the plan file stores them, the command line prints
them. A reader that acts on them (the app words each kind with what to change,
app/web/panels/guidance.py) needs to know which kind a text is and its figures without
parsing the wording; a ``Notice`` is that text, made from a template and the figures, and
keeps both.

A ``Notice`` is a ``str`` (the text), so every reader of warnings stays as it is, and
carries ``code`` (the kind, one of CODES) and ``fields`` (the figures). A warning read back
from a plan file is plain text: its kind is not stored (docs/plan-file.md).

>>> n = Notice("overflow", "chain {chain}: needs {k} particles", chain=3, k=170)
>>> n, n.code, n.fields["k"]
('chain 3: needs 170 particles', 'overflow', 170)
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["CODES", "Notice", "code_of"]

#: Every kind of notice the planner and the analysis make, and where.
CODES = {
    # planner/display/regions.py
    "bridged": "pieces of a slice not touching the wall were joined to it (fill bridge)",
    "dropped": "pieces of a slice not touching the wall were left out (fill solid)",
    # planner/display/chain_plans.py
    "standoff": "the bracket's standoff is less than l/2",
    "overflow": "a chain's curve needs more particles than the chain has",
    "strip_fallback": "the strip planner failed on a region; the paper's walk planned it",
    # planner/display/stages.py
    "seen_region": "a chain whose full outline overflows follows what is seen from the front",
    # planner/display/relief.py
    "low_relief": "a display from a model stands out less than two particle edges",
    # planner/display/fidelity.py
    "miss_thin": "a chain misses its section at a feature thinner than a particle",
    "miss_erased": "a chain misses its section where the walk erased a feature",
    "miss": "a chain misses its section (feature too thin for the lattice or erased)",
    # planner/mechanics/analysis.py
    "not_folded": "a chain that does not fit is not folded",
    "thread_force": "a run's straps unlock against more thread force than they can",
    "thread_strength": "a run's swing pulls the thread beyond its strength",
    "power_time": "a run needs the straps' power on longer than the device allows",
    "motor_load": "the motor's load peaks above the profile's limit",
    "supply": "a run's straps draw more current than the supply delivers",
}


class Notice(str):
    """A warning's text, with its kind ``code`` and its figures ``fields``.

    ``Notice(code, template, **fields)`` is ``template.format(**fields)``; the fields are
    the figures the text shows, unrounded (mm, N, A, ms, counts, chain indices).
    """

    code: str
    fields: MappingProxyType

    def __new__(cls, code: str, template: str, **fields) -> Notice:
        if code not in CODES:
            raise ValueError(f"unknown notice code {code!r}")
        self = super().__new__(cls, template.format(**fields))
        self.code = code
        self.fields = MappingProxyType(dict(fields))
        return self

    def __reduce__(self):  # copy and pickle keep the code and the figures
        return (_rebuild, (self.code, str(self), dict(self.fields)))


def _rebuild(code: str, text: str, fields: dict) -> Notice:
    notice = str.__new__(Notice, text)
    notice.code = code
    notice.fields = MappingProxyType(fields)
    return notice


def code_of(text: str) -> str | None:
    """The kind of a warning: its code for a Notice, None for plain text."""
    return getattr(text, "code", None)
