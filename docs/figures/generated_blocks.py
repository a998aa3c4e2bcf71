"""Marked blocks of a docs page: ``<!-- BEGIN generated:NAME -->`` ... ``END`` markers
whose body a table script writes (hardware_tables.py, mechanics_tables.py), ``measured:NAME``
ones a benchmark writes (benchmarks/bench_localize.py), and the command line both table
scripts share (``--check`` exits 1 when a block is stale)."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path


def replace_block(
    text: str, name: str, body: str, page: str = "the page", kind: str = "generated"
) -> str:
    """``text`` with the block ``KIND:NAME`` replaced by ``body``: ``generated`` (computed
    by a table script) or ``measured`` (written by a benchmark, benchmarks/bench_localize.py)."""
    tag = re.escape(f"{kind}:{name}")
    pattern = re.compile(rf"(<!-- BEGIN {tag} -->\n).*?(<!-- END {tag} -->)", re.DOTALL)
    if not pattern.search(text):
        raise SystemExit(f"{page} has no {kind} block {name!r}")
    return pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)


def run(doc: Path, tables: dict[str, Callable[[], str]], description: str, argv=None) -> int:
    """Rewrite (or with --check, compare) every generated block of ``doc``; --only picks."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--check", action="store_true", help="exit 1 if a table is stale")
    parser.add_argument("--only", nargs="+", choices=list(tables), default=list(tables))
    args = parser.parse_args(argv)
    page = f"docs/{doc.name}"
    text = doc.read_text(encoding="utf-8")
    new = text
    for name in args.only:
        new = replace_block(new, name, tables[name](), page)
    if args.check:
        if new != text:
            print(f"{page}: generated tables are stale; run this script", file=sys.stderr)
            return 1
        return 0
    doc.write_text(new, encoding="utf-8")
    return 0
