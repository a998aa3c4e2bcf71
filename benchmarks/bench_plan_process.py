"""Benchmark: the whole ``chainfold plan`` process on a 1.3M-face binary STL, and each stage.

    python3 dev.py bench plan_process [REPEATS]

The model is trimesh's icosphere at subdivision 8 (1,310,720 faces) scaled to
260 x 120 x 280 mm and moved into the display (in front of the wall, below the
rail), written as a binary STL to a temporary folder. It is planned as
``chainfold plan MODEL --transform identity --chains 64 --pitch 4 --edge 4
--particles 600 -o OUT`` with the paper's walk; the target is under 2 s for the
whole process (the ``chainfold`` console script of this venv, timed from outside).

Baseline, measured in the same run: the path before this benchmark existed,
kept here. Its loader merged every vertex with trimesh (``process=True``) after a
``np.cross`` area test, and its plan writer rounded every particle on its own and
wrote the JSON with one ``json.dumps`` per value, recursively (kept in
tests/planner/files/old_plan_writer.py, the reference of the text layout). The whole-process
baseline is a child Python doing that around today's section, curves and
planning; the chains of both plans must be equal, which is checked. The stages
are then timed in this process (best of REPEATS): load, place, section, regions
and curves, planning, writing, each beside its baseline where one exists. The
new and old writers must produce the same text; the benchmark checks that.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh
from timing import CHILD_ENV, best  # noqa: E402  (benchmarks/timing.py)

from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.display.placement import transform_vertices
from chainfold.planner.display.sections import chain_curves
from chainfold.planner.display.slicing import section_segments
from chainfold.planner.files import dumps_plan, load_mesh, plan_to_dict
from chainfold.planner.files.isolated import load_mesh_isolated
from chainfold.planner.plan_model import DisplaySettings

TARGET_S = 2.0
SETTINGS = DisplaySettings(chains=64, pitch=4.0, edge_length=4.0, particles_per_chain=600)
CLI_ARGS = ["--transform", "identity", "--chains", "64", "--pitch", "4", "--edge", "4"]
CLI_ARGS += ["--particles", "600", "--planner", "paper"]  # the target is the paper's walk
BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[1]
# the old writer, kept as the tests' reference
sys.path.insert(0, str(ROOT / "tests" / "planner" / "files"))
from old_plan_writer import old_dumps  # noqa: E402


def write_model(path: Path) -> int:
    """The 1.3M-face ellipsoid as a binary STL at ``path``; returns its face count."""
    mesh = trimesh.creation.icosphere(subdivisions=8)
    mesh.apply_scale([130.0, 60.0, 140.0])
    mesh.apply_translation([0.0, 70.0, -150.0])  # y 10..130 mm, z -290..-10 mm
    mesh.export(path, file_type="stl")
    return len(mesh.faces)


# -- the baseline: the old loader and the old writer ----------------------------------------


def old_load(path: Path) -> trimesh.Trimesh:
    """The loader before: trimesh's reader, np.cross areas, trimesh's merge (process=True)."""
    data = path.read_bytes()
    hashlib.sha256(data).hexdigest()
    raw = trimesh.load(io.BytesIO(data), file_type="stl", process=False, resolver=None, force=None)
    vertices = np.asarray(raw.vertices, dtype=np.float64)
    faces = np.asarray(raw.faces, dtype=np.int64)
    corners = vertices[faces]
    area = np.linalg.norm(
        np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
    )
    return trimesh.Trimesh(vertices, faces[area > 0], process=True, validate=False)


def old_plan_to_dict(plan) -> dict:
    """plan_to_dict before: every particle's vertices rounded by its own numpy call."""
    data = plan_to_dict(plan)
    for chain, out in zip(plan.chains, data["chains"], strict=True):
        for vertices, particle in zip(chain.vertices, out["particles"], strict=True):
            particle["vertices"] = (np.round(np.asarray(vertices, float), 6) + 0.0).tolist()
    return data


def old_process(model: str, out: str) -> None:
    """The whole old path in one process (run as a child by ``time_baseline_process``)."""
    from chainfold.planner.display.stages import plan_display

    mesh = old_load(Path(model))
    plan = plan_display(mesh, SETTINGS, transform=np.eye(4), planner="paper")
    Path(out).write_text(old_dumps(old_plan_to_dict(plan)) + "\n")


# -- timing ----------------------------------------------------------------------------------


def best_process(command: list[str], repeats: int) -> tuple[float, float]:
    """(smallest wall time over ``repeats`` runs of a child, the CPU time of that run), in s."""
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        cpu = run_process(command)
        runs.append((time.perf_counter() - start, cpu))
    return min(runs)


def run_process(command: list[str]) -> float:
    """Run a child to its end; returns the CPU time (user + system) it took, in s."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(command, capture_output=True, text=True, env=CHILD_ENV)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime


def main() -> int:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "ellipsoid.stl"
        faces = write_model(model)
        out_new, out_old = Path(folder) / "new.json", Path(folder) / "old.json"
        print(f"model: icosphere(8) as binary STL, {faces:,} faces, {model.stat().st_size:,} bytes")
        print(f"chainfold plan MODEL {' '.join(CLI_ARGS)} -o OUT (best of {repeats})\n")
        command = [str(BIN / "chainfold"), "plan", str(model), *CLI_ARGS, "-o", str(out_new)]
        new_s, new_cpu = best_process(command, repeats)
        old_command = [sys.executable, __file__, "--old-process", str(model), str(out_old)]
        old_s, old_cpu = best_process(old_command, max(1, repeats - 1))
        same = (
            json.loads(out_new.read_text())["chains"] == json.loads(out_old.read_text())["chains"]
        )
        verdict = "meets" if new_s < TARGET_S else "misses"
        print(
            f"whole process          {new_s:7.2f} s   baseline {old_s:6.2f} s   "
            f"{old_s / new_s:5.1f} x faster; {verdict} the {TARGET_S:g} s target"
        )
        print(
            f"  its CPU time         {new_cpu:7.2f} s   baseline {old_cpu:6.2f} s   "
            f"{old_cpu / new_cpu:5.1f} x less (load average {os.getloadavg()[0]:.1f} "
            f"on {os.cpu_count()} cores: a busy machine stretches the wall time)"
        )
        print(f"  chains of the plan identical to the baseline's: {same}")
        default = [a for a in command if a not in ("--planner", "paper")]
        strip_s, strip_cpu = best_process(default, repeats)
        print(
            f"  with the default planner (strip): {strip_s:.2f} s, CPU {strip_cpu:.2f} s "
            "(no target of its own here; the fitted default path has its own benchmark, fit)\n"
        )
        breakdown(command)
        stages(model, repeats)
    return 0


#: Where the whole process's time goes: (label, the function whose cumulative time it is).
PARTS = (
    ("imports (some inside the parts below)", "<frozen importlib._bootstrap>", "_find_and_load"),
    ("read the model (in its child)", "isolated.py", "load_mesh_isolated"),
    ("place, section, plan", "stages.py", "plan_design"),
    ("the summary's statics rows", "verdict.py", "plan_verdicts"),
    ("write the plan file", "plan_file.py", "write_plan"),
)


def breakdown(command: list[str]) -> None:
    """The whole process once more under cProfile (in a child, as a user runs it): what its
    wall time is made of. The profiler's own cost stretches each part a little."""
    import pstats

    with tempfile.TemporaryDirectory() as folder:
        stats_path = Path(folder) / "plan.prof"
        code = (
            "import cProfile, sys; from chainfold.app.cli import main; "
            f"cProfile.run('main(sys.argv[1:])', {str(stats_path)!r})"
        )
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", code, *command[1:]], capture_output=True, env=CHILD_ENV
        )
        wall = time.perf_counter() - start
        stats = pstats.Stats(str(stats_path)).stats
    total = max(cumulative for _, _, _, cumulative, _ in stats.values())
    print(f"where the whole process goes (one run under cProfile: {wall:.2f} s wall)")
    accounted = 0.0
    for label, file_part, function in PARTS:
        # pstats counts a recursive function's outermost calls only: imports do not nest
        seconds = sum(
            row[3]
            for (file, _, name), row in stats.items()
            if name == function and file_part in file
        )
        accounted += seconds
        print(f"  {label:38s} {seconds:6.3f} s")
    print(f"  {'the rest (start-up, exit, argument checks)':30s} {max(wall - accounted, 0):6.3f} s")
    print(f"  (profiled main: {total:.3f} s)\n")


def stages(model: Path, repeats: int) -> None:
    """Every stage of the command in this process, beside the old code where it differs."""
    load_s, loaded = best(lambda: load_mesh(model, weld=False), repeats)
    old_load_s, _ = best(lambda: old_load(model), max(1, repeats - 1))
    weld_s, welded = best(lambda: load_mesh(model), 1)
    child_s, _ = best(lambda: load_mesh_isolated(model, weld=False), repeats)
    place_s, vertices = best(lambda: transform_vertices(loaded.mesh.vertices, np.eye(4)), repeats)
    faces = loaded.mesh.faces
    xs = SETTINGS.chain_x()
    section_s, sections = best(lambda: section_segments(vertices, faces, xs), repeats)
    curves_s, curves = best(lambda: chain_curves(vertices, faces, SETTINGS), repeats)
    plan_s, plan = best(lambda: plan_chains(curves, SETTINGS, planner="paper"), repeats)
    write_s, text = best(lambda: dumps_plan(plan_to_dict(plan)), repeats)
    old_write_s, old_text = best(lambda: old_dumps(old_plan_to_dict(plan)) + "\n", 1)
    if text != old_text:
        raise SystemExit("the new plan writer's text differs from the old writer's")
    crossings = sum(len(s) for s in sections)
    rows = [
        ("load (no weld)", load_s, old_load_s, "old: trimesh process=True"),
        ("  load with weld", weld_s, old_load_s, f"{len(welded.mesh.vertices):,} vertices"),
        (
            "  load in a child",
            child_s,
            None,
            f"what chainfold plan does: +{child_s - load_s:.3f} s (target: at most +0.3 s)",
        ),
        ("place", place_s, None, f"{len(vertices):,} vertices"),
        ("section", section_s, None, f"{crossings:,} crossings"),
        ("regions and curves", curves_s - section_s, None, "chain_curves less the section"),
        ("planning", plan_s, None, f"{sum(c.curve_particles or 0 for c in plan.chains):,} folds"),
        (
            "write (to text)",
            write_s,
            old_write_s,
            f"old: recursive json.dumps, {len(text):,} chars",
        ),
    ]
    total = load_s + place_s + curves_s + plan_s + write_s
    for name, seconds, baseline, note in rows:
        ratio = f"{baseline / seconds:5.1f} x faster" if baseline else " " * 14
        print(f"{name:22s} {seconds:7.3f} s   {ratio}   {note}")
    print(f"{'sum of stages':22s} {total:7.3f} s   (the rest of the process: start-up, imports)")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--old-process":
        old_process(sys.argv[2], sys.argv[3])
        sys.exit(0)
    sys.exit(main())
