"""Benchmark: how faithfully every real model plans, with the paper's walk and the strip planner.

    python3 dev.py bench fidelity        (or .venv/bin/python benchmarks/bench_fidelity.py)

For every real model ($CHAINFOLD_MESHES, README.md "Testing"), placed by default (fit to the
display's size) on the
default display (24 chains x 160 particles, l = 10 mm, H = 300 mm), both planners plan the
same chain curves. Printed per model and planner, as a Markdown table (docs/fidelity.md):
overflows; over the chains that fit, the worst front miss, thick-feature miss and
centroid outside the region in l (docs/plan-file.md "Fidelity"); K*; whether the statics
(planner.mechanics.analysis) find the plan feasible; and the planning time, with the
strip planner's ratio to the paper's in the same run. A second table plans with N = 1000
particles, so that no chain overflows and the planner is measured on every chain.
"""

from __future__ import annotations

import logging
import sys
import time
from pathlib import Path

from chainfold.assets import real_models_absent_reason, real_models_dir
from chainfold.planner.display.chain_plans import plan_chains
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import chain_curves, place_model
from chainfold.planner.files import load_mesh
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.plan_model import DisplaySettings

MESHES = real_models_dir() or Path("absent-real-models")
FIGURES = ("front_miss_mm", "thick_miss_mm", "outside_mm")


def worst(chains, key: str, l: float) -> str:
    """The largest figure over ``chains`` in l, with its chain, or '-' without chains."""
    values = [(getattr(c.fidelity, key) or 0.0, c.index) for c in chains if c.fidelity is not None]
    if not values:
        return "-"
    value, index = max(values)
    return f"{value / l:.2f} (c{index})"


def row(name: str, curves, settings: DisplaySettings, planner: str, statics: bool):
    """(Markdown table row, planning seconds) of one model and planner."""
    start = time.perf_counter()
    plan = plan_chains(curves, settings, planner=planner)
    seconds = time.perf_counter() - start
    l = settings.edge_length
    fits = [c for c in plan.chains if c.fits]
    feasible = "-"
    if statics and fits:
        feasible = "yes" if analyze_plan(plan).feasible else "no"
    cells = [
        name,
        planner,
        str(len(plan.chains) - len(fits)),
        *(worst(fits, key, l) for key in FIGURES),
        str(plan.folded_per_chain),
        feasible,
        f"{seconds * 1000:.0f}",
    ]
    return "| " + " | ".join(cells) + " |", seconds


def table(names, particles: int, statics: bool) -> None:
    settings = DisplaySettings(particles_per_chain=particles)
    print(f"\n{settings.chains} chains x {particles} particles, l = {settings.edge_length:g} mm\n")
    print(
        "| model | planner | overflows | front miss (l) | thick miss (l) | outside (l) "
        "| K* | statics feasible | plan ms |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        loaded = load_mesh(MESHES / name)
        placed = place_model(loaded, Placement(fit="size"), settings)
        curves = chain_curves(placed.vertices, placed.faces, settings)
        times = {}
        for planner in ("paper", "strip"):
            text, times[planner] = row(name, curves, settings, planner, statics)
            print(text)
        sys.stderr.write(f"{name}: strip / paper time {times['strip'] / times['paper']:.2f}\n")


def main() -> int:
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)
    if not MESHES.is_dir():
        print(real_models_absent_reason())
        return 0
    names = sorted(p.name for p in MESHES.iterdir() if p.suffix.lower() != ".md")
    table(names, 160, statics=True)
    table(names, 1000, statics=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
