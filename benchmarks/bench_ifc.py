"""Benchmark: ``chainfold plan house.ifc``, the whole process, before and after IFC was read
the way BIM viewers read it (docs/frames.md "IFC models").

    python3 dev.py bench ifc [REPEATS] [big]

The house is the two-storey IFC4 house of tests/support/built_models.py (walls with window
and door openings, slabs, a pitched roof, rooms, a terrain plot with trees, furniture;
about 2.5 MB), written to a temporary folder. Both runs are child processes timed from
outside (best of REPEATS, default 3) on the default display:

- before: the loader as it was, kept here (``old_read_ifc``): every product with a body,
  the room volumes, the opening solids and the terrain included, OpenCascade alone, one
  thread; it is put in place of today's in a child that then runs ``chainfold plan``,
  with the fit as it was too (no chain planned on its seen region);
- after: ``chainfold plan house.ifc`` as it is.

Printed per run: the time, the ratio after / before, the scale of the fit, the chains
that overflow and those planned on their seen region; the target is under 3 s after.
The IFC loading alone (parse and geometry, in this process) is timed the same two ways.
With ``big``, the same house with finer furniture (about 53 MB, 600k triangles) is planned
once more, after only, with the child's peak memory (the targets: a 60 MB IFC under 30 s
and 2 GB).
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import CHILD_ENV, best  # noqa: E402  (benchmarks/timing.py)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # support: the house builder the tests use
from support.built_models import house_ifc  # noqa: E402

from chainfold.planner.files import read_plan  # noqa: E402
from chainfold.planner.files.ifc import read_ifc  # noqa: E402

TARGET_S = 3.0

# The loader before, as it read IFC (planner/files/meshes.py of that time).
OLD_LOADER = """
import numpy as np
def old_read_ifc(data, name, options=None):
    import ifcopenshell, ifcopenshell.geom
    model = ifcopenshell.file.from_string(data.decode("utf-8", errors="replace"))
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    vertices, faces, count = [], [], 0
    iterator = ifcopenshell.geom.iterator(settings, model)
    if iterator.initialize():
        while True:
            shape = iterator.get()
            v = np.asarray(shape.geometry.verts, dtype=np.float64).reshape(-1, 3)
            f = np.asarray(shape.geometry.faces, dtype=np.int64).reshape(-1, 3)
            if len(f):
                faces.append(f + count)
                vertices.append(v)
                count += len(v)
            if not iterator.next():
                break
    return np.vstack(vertices), np.vstack(faces), len(faces), "meters", None
"""

BEFORE = (
    OLD_LOADER
    + """
import sys
from chainfold.planner.display import fit
from chainfold.planner.files import meshes
meshes._read_ifc = old_read_ifc
# the fit before: an overflowing chain stayed overflowing (the search's own result again)
fit.BudgetSearch.run_seen = lambda search, shift: search.run(shifts=(shift,))
from chainfold.app.cli import main
sys.exit(main(["plan", *sys.argv[1:]]))
"""
)


def _run(command: list[str]) -> None:
    done = subprocess.run(command, env=CHILD_ENV, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")


def _figures(plan_path: Path) -> str:
    plan = read_plan(plan_path)
    over = sum(c.status == "overflow" for c in plan.chains)
    seen = sum(c.follows == "seen_region" for c in plan.chains)
    return f"scale {plan.fit.scale:.0%}, {over} overflow(s), {seen} on their seen region"


def main(argv: list[str]) -> int:
    repeats = int(argv[0]) if argv and argv[0].isdigit() else 3
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        house = house_ifc(folder / "house.ifc")
        print(f"house.ifc: {house.stat().st_size / 1e6:.2f} MB")
        chainfold = str(Path(sys.executable).parent / "chainfold")
        runs = {
            "before": [sys.executable, "-c", BEFORE, str(house), "-o", str(folder / "b.json")],
            "after": [chainfold, "plan", str(house), "-o", str(folder / "a.json")],
        }
        times = {}
        for label, command in runs.items():
            times[label], _ = best(lambda command=command: _run(command), repeats)
        for label, out in (("before", "b.json"), ("after", "a.json")):
            ratio = times[label] / times["before"]
            print(
                f"chainfold plan house.ifc, {label:6s}: {times[label]:.2f} s "
                f"({ratio:.2f} x before; {_figures(folder / out)})"
            )
        verdict = "meets" if times["after"] < TARGET_S else "MISSES"
        print(f"target: under {TARGET_S:g} s after; {verdict} it")
        namespace: dict = {}
        exec(OLD_LOADER, namespace)  # noqa: S102 - the baseline kept above
        data = house.read_bytes()
        old, _ = best(lambda: namespace["old_read_ifc"](data, "house.ifc"), repeats)
        new, _ = best(lambda: read_ifc(house), repeats)
        print(f"IFC loading alone: before {old:.2f} s, after {new:.2f} s ({new / old:.2f} x)")
        if "big" in argv:
            big = house_ifc(folder / "big.ifc", detail=1200)
            command = [chainfold, "plan", str(big), "-o", str(folder / "big.json")]
            seconds, _ = best(lambda: _run(command), 1)
            peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1e6  # kB -> GB
            print(
                f"chainfold plan big.ifc ({big.stat().st_size / 1e6:.0f} MB): {seconds:.1f} s, "
                f"peak memory of the largest child {peak:.2f} GB; {_figures(folder / 'big.json')}"
            )
    return 0


if __name__ == "__main__":
    start = time.perf_counter()
    code = main(sys.argv[1:])
    print(f"(benchmark took {time.perf_counter() - start:.0f} s)", file=sys.stderr)
    sys.exit(code)
