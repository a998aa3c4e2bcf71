"""The plan writer before the C-encoder one: recursive, one ``json.dumps`` per value.

Kept as the reference for the text layout (tests/planner/files/test_plan_text.py) and as the
baseline of ``python3 dev.py bench plan_process``: objects indented one space per level,
arrays of numbers on one line, everything else one item a line.
"""

from __future__ import annotations

import json


def old_dumps(value, depth: int = 0) -> str:
    """The JSON text of ``value`` at nesting ``depth`` (no final newline)."""
    pad, inner = " " * depth, " " * (depth + 1)
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(k)}: {old_dumps(v, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and not _is_numeric(value):
        items = [f"{inner}{old_dumps(v, depth + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value, ensure_ascii=False, separators=(", ", ": "))


def _is_numeric(value) -> bool:
    if isinstance(value, list):
        return all(_is_numeric(v) for v in value)
    return isinstance(value, int | float) and not isinstance(value, bool)
