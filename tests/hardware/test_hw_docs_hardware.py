"""docs/hardware.md's computed tables are what the code computes now
(docs/figures/hardware_tables.py regenerates them), its measured tables are laid out as
``bench localize`` writes them, and the page keeps the circuit's rules that other parts
rest on."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "docs" / "figures" / "hardware_tables.py"
BENCH = ROOT / "benchmarks" / "bench_localize.py"
DOC = ROOT / "docs" / "hardware.md"


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _script():
    return _load("hardware_tables", SCRIPT)


def _measured_block(name: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    found = re.search(
        rf"<!-- BEGIN measured:{name} -->\n(.*?)\n<!-- END measured:{name} -->", text, re.DOTALL
    )
    assert found, f"docs/hardware.md has no measured block {name!r}"
    return found.group(1)


def _shape(text: str) -> str:
    """``text`` with every number masked: the layout, not the figures (no timing asserted)."""
    return re.sub(r"\d+(?:\.\d+)?", "#", text)


def _cells(block: str, count: int) -> list[tuple[str, ...]]:
    rows = [line for line in block.splitlines() if line.startswith("| ")][1:]
    return [tuple(c.strip() for c in row.strip("|").split("|")[:count]) for row in rows]


def test_the_localization_table_is_laid_out_as_bench_localize_writes_it():
    """Its header, one row per (controller, N) the bench measures with --firmware, every
    cell in the bench's format (figures in the peak-heat column too), and the firmware's
    time against the Python controller's."""
    bench = _load("bench_localize", BENCH)
    runs = ((296, 592, 36_700.0, 0.045), (171, 416, 22_800.0, 0.049))
    measured = {kind: {} for kind, _ in bench.DOC_ROWS}
    for kind, n in bench.DOC_ROWS:
        measured[kind][n] = runs
    block = _measured_block("localize")
    assert _shape(block) == _shape(bench.localize_table(measured))
    expected = [(bench.CONTROLLERS[kind], str(n)) for kind, n in bench.DOC_ROWS]
    assert _cells(block, 2) == expected


def test_the_fold_time_table_is_laid_out_as_bench_localize_writes_it():
    bench = _load("bench_localize", BENCH)
    speeds = ("measured", "nominal")
    timing = SimpleNamespace(particles=1, switches=2, time_ms=1681.4)
    rows = [bench.fold_row(s, c, timing, 1672.0) for s in speeds for c, _ in bench.FOLD_CASES]
    block = _measured_block("fold-times")
    assert _shape(block) == _shape(bench.FOLD_HEADER + "\n" + "\n".join(rows))
    expected = [(s, str(c), str(n)) for s in speeds for c, n in bench.FOLD_CASES]
    assert _cells(block, 3) == expected


def test_generated_tables_are_current():
    tables = _script()
    text = DOC.read_text(encoding="utf-8")
    for name, make in tables.TABLES.items():
        assert tables.replace_block(text, name, make()) == text, (
            f"docs/hardware.md table {name!r} is stale: run docs/figures/hardware_tables.py"
        )


def test_the_strap_table_reproduces_the_papers_current_and_unlock_time():
    table = _script().strap_current_table()
    assert "| 20 | nominal (48.83 Ohm) | 280.0 | 2.91 | 421 |" in table


def test_the_page_describes_no_select_polarity_circuit():
    text = DOC.read_text(encoding="utf-8")
    for gone in ("BUS POWER S", "BUS POWER F", "steering diode", "sides_per_run", "brownout"):
        assert gone not in text, gone
