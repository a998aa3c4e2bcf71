"""Benchmark: every hostile input of tests/support/hostile_cases.py, with its outcome.

    python3 dev.py bench hostile

Each case runs ``chainfold`` in a fresh process under a 6 GB address-space cap and a 120 s
limit, as an attacker's or an unlucky user's input would (a crash, a hang, a traceback, a
success that should be a refusal: docs/limits.md). Printed as a Markdown table: family,
case, what must happen, what happened, wall time, peak memory (the kernel's account of the
process and the reader child it waited for) and the last line it wrote; then the count of
cases that met their promise, and the baseline of the same run: ``chainfold plan pyramid``,
a plain run, its time and memory.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from support.hostile_cases import Case, build_cases, run_case  # noqa: E402


def main() -> int:
    with tempfile.TemporaryDirectory() as folder:
        cases = build_cases(Path(folder))
        plain = run_case(Case("baseline", "plain", ["plan", "pyramid", "-o", Path(folder) / "p"]))
        print("| family | case | must | outcome | time (s) | peak (MB) | last line |")
        print("|---|---|---|---|---|---|---|")
        met = 0
        for case in cases:
            outcome = run_case(case)
            met += outcome.meets(case)
            mark = "" if outcome.meets(case) else " **(broken)**"
            line = outcome.line.replace("|", "/")[:140]
            print(
                f"| {case.family} | {case.name} | {case.expect} | {outcome.kind}{mark} | "
                f"{outcome.seconds:.2f} | {outcome.peak_mb:.0f} | {line} |"
            )
    print(f"\n{met} of {len(cases)} cases kept their promise.")
    print(
        f"Baseline, the same run: chainfold plan pyramid {plain.seconds:.2f} s, "
        f"{plain.peak_mb:.0f} MB ({plain.kind})."
    )
    return 0 if met == len(cases) else 1


if __name__ == "__main__":
    sys.exit(main())
