"""Benchmark: planning a 20,000-point curve, chainfold's planner against plain walks.

Run with ``python3 dev.py bench planner``. Two pure-Python references are kept
here on purpose, both with loop erasure by a dict:

- the baseline, the straightforward per-segment walk: from the current triangle,
  intersect the segment with the triangle's three edges in (u, v), leave through
  the first edge hit, repeat;
- a tighter per-segment walk that enumerates each segment's crossings with the
  three line families from the floors of its end points and sorts them.

The curve is generic (no lattice vertex hits), where both references are exact,
and the benchmark asserts all three give the same plan. Figures are triangles
per second and ratios, measured in the same run.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from chainfold.planner import plan_curve

EDGE = 10.0
POINTS = 20_000
REPEATS = 7


def make_curve(seed: int = 7) -> np.ndarray:
    """A long wavy descent of POINTS points from S0 = (10, 0) that does not cross itself.

    Like a display profile (a face, a facade) but long: the depth wanders in waves
    of several wavelengths and amplitudes, with a little noise on every point.
    """
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, POINTS)
    v = -t * 3000.0 * EDGE
    u = (
        EDGE
        + 20 * EDGE * (1 - np.cos(2 * np.pi * t * 150))
        + 6 * EDGE * (1 - np.cos(2 * np.pi * t * 1100))
        + rng.uniform(0, 0.05 * EDGE, POINTS)
    )
    u[0] = EDGE
    return np.column_stack([u, v])


def straightforward_plan(points: np.ndarray, l: float) -> list[str]:
    """The straightforward walk: leave each triangle through the first of its edges hit."""
    h = l * math.sqrt(3) / 2
    bu, bv = points[0][0] - l / 2, points[0][1]

    def vertex(i, j):
        return (bu + l * (i + j / 2), bv - h * j)

    def corners(cell):
        a, b, c = cell
        if c == a + b:  # pointing down
            return {0: ((a, b), (a, b + 1)), 1: ((a, b), (a + 1, b)), 2: ((a + 1, b), (a, b + 1))}
        return {
            0: ((a + 1, b), (a + 1, b + 1)),
            1: ((a, b + 1), (a + 1, b + 1)),
            2: ((a + 1, b), (a, b + 1)),
        }

    def neighbour(cell, f):
        a, b, c = cell
        down = c == a + b
        step = (1 if f == 2 else -1) if down else (-1 if f == 2 else 1)
        out = [a, b, c]
        out[f] += step
        return tuple(out)

    cell = (0, 0, 0)
    held, entry, where = [cell], [1], {cell: 0}
    for p, q in zip(points[:-1], points[1:], strict=True):
        t_now, skip = 0.0, None  # the line just crossed cannot be crossed again by this segment
        while True:
            best = None
            for f, (e0, e1) in corners(cell).items():
                if f == skip:
                    continue
                (x0, y0), (x1, y1) = vertex(*e0), vertex(*e1)
                dx, dy = q[0] - p[0], q[1] - p[1]
                ex, ey = x1 - x0, y1 - y0
                den = dx * ey - dy * ex
                if den == 0:
                    continue
                t = ((x0 - p[0]) * ey - (y0 - p[1]) * ex) / den
                s = ((x0 - p[0]) * dy - (y0 - p[1]) * dx) / den
                if t_now < t <= 1.0 and 0.0 <= s <= 1.0 and (best is None or t < best[0]):
                    best = (t, f)
            if best is None:
                break
            t_now, f = best
            cell, skip = neighbour(cell, f), f
            _enter(cell, f, held, entry, where)
    return [_fold(held[m], entry[m], entry[m + 1]) for m in range(len(held) - 1)]


def enumerating_plan(points: np.ndarray, l: float) -> list[str]:
    """Per-segment crossing enumeration (generic curves only: no vertex or edge hits)."""
    h = l * math.sqrt(3) / 2
    bu, bv = points[0][0] - l / 2, points[0][1]

    def coords(p):
        j = -(p[1] - bv) / h
        i = (p[0] - bu) / l - j / 2
        return (i, j, i + j)

    cell = [0, 0, 0]
    held = [(0, 0, 0)]
    entry = [1]
    where = {(0, 0, 0): 0}
    prev = coords(points[0])
    for p in points[1:]:
        cur = coords(p)
        events = []
        for f in range(3):
            a, b = prev[f], cur[f]
            if b > a:
                for n in range(math.floor(a) + 1, math.floor(b) + 1):
                    events.append(((n - a) / (b - a), f, n))
            elif b < a:
                for n in range(math.floor(a), math.floor(b), -1):
                    events.append(((n - a) / (b - a), f, n - 1))
        events.sort()
        for _, f, new_floor in events:
            cell[f] = new_floor
            _enter(tuple(cell), f, held, entry, where)
        prev = cur
    return [_fold(held[m], entry[m], entry[m + 1]) for m in range(len(held) - 1)]


def _enter(cell, family: int, held: list, entry: list, where: dict) -> None:
    """The walk enters ``cell`` across a line of ``family``: hold it, or erase the loop."""
    q = where.get(cell)
    if q is None:
        where[cell] = len(held)
        held.append(cell)
        entry.append(family)
        return
    for dropped in held[q + 1 :]:
        del where[dropped]
    del held[q + 1 :]
    del entry[q + 1 :]


def _fold(cell, entry_family: int, exit_family: int) -> str:
    """'L' or 'R' from the cell's orientation and its entry and exit families."""
    down = cell[2] == cell[0] + cell[1]
    # Corner shared by entry and exit edge; left end of the entry edge (derived by hand
    # from the lattice geometry, independently of planner.lattice.grid's LEFT_RIGHT table).
    opposite = {0: 1, 1: 2, 2: 0} if down else {0: 1, 1: 0, 2: 2}
    corner = 3 - opposite[entry_family] - opposite[exit_family]
    left_end = {True: {0: 0, 1: 1, 2: 2}, False: {0: 2, 1: 1, 2: 0}}[down][entry_family]
    return "L" if corner == left_end else "R"


def best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> int:
    curve = make_curve()
    fast = plan_curve(curve, EDGE)
    for name, reference in (("baseline", straightforward_plan), ("enumerating", enumerating_plan)):
        if list(fast.folds) != reference(curve, EDGE):
            print(f"MISMATCH: the planner and the {name} walk disagree", file=sys.stderr)
            return 1
    count = len(fast.folds)
    if count < 50_000:
        print(f"curve gave only {count} triangles (< 50,000)", file=sys.stderr)
        return 1
    t_fast = best_time(lambda: plan_curve(curve, EDGE), REPEATS)
    t_base = best_time(lambda: straightforward_plan(curve, EDGE), REPEATS)
    t_enum = best_time(lambda: enumerating_plan(curve, EDGE), REPEATS)
    print(f"curve: {len(curve)} points, {count} triangles planned (identical plans)")
    rows = [
        ("chainfold planner", t_fast),
        ("baseline: straightforward walk", t_base),
        ("crossing enumeration (Python)", t_enum),
    ]
    for name, t in rows:
        print(f"{name:32s}: {t * 1e3:8.1f} ms {count / t:12,.0f} triangles/s")
    print(f"speed-up over the baseline      : {t_base / t_fast:6.1f}x (best of {REPEATS})")
    print(f"speed-up over the enumeration   : {t_enum / t_fast:6.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
