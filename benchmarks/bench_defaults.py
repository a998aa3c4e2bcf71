"""Figures: every real model planned before (fit to size, the paper's walk) and after (the
defaults: fit to the particle budget, the default planner), as a Markdown table.

    python3 dev.py bench defaults [OUT.md]

For every real model in $CHAINFOLD_MESHES (README.md "Testing"; skipped with a message
when it is unset) on the default display (24
chains x 160 particles, l = 10 mm, H = 300 mm) it prints, and writes to OUT.md
(default docs/defaults.md), per model and setting: chains that overflow; the
worst front miss, the worst miss where the section is at least a particle thick and
the worst curve-particle centroid outside the region, all in l over every chain
(docs/plan-file.md "Fidelity"); the particles every chain folds (K*) of N; the scale
chosen against the fit to size; whether the statics find the plan feasible
(planner.mechanics.analysis, the default hardware profile; not timed); and the planning
time (place, section, plan; the model
already loaded). The last row sums the overflows and gives the time ratio after /
before, measured in the same run.

Then the models built by the tests (tests/support/built_models.py), which need no folder:
the two-storey IFC house as a BIM viewer shows it (the default choice of elements,
docs/frames.md "IFC models") and with everything its export holds (plot, rooms, opening
solids, trees: what chainfold read before), and a facade relief with a flat back as a
Z-up STL and as a Y-up OBJ (docs/frames.md "Up and front").
"""

from __future__ import annotations

import logging
import sys
import tempfile
import time
from pathlib import Path

from chainfold.assets import real_models_absent_reason, real_models_dir
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.stages import plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.mechanics.analysis import analyze_plan
from chainfold.planner.plan_model import DisplaySettings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # support: the models the tests build
MESHES = real_models_dir() or Path("absent-real-models")
OUT = ROOT / "docs" / "defaults.md"

#: The pictures of the built models (docs/figures/make_model_figures.py draws them).
_FIGURES = (
    ("house (default elements)", "house_default", "the house at 70 %", "chain 7 of the house"),
    (
        "house (everything the export holds)",
        "house_everything",
        "the whole export at 48 %",
        "chain 7 on its seen region",
    ),
    ("relief (Z-up STL)", "relief_stl", "the relief at full size", "chain 6 of the relief"),
)
PICTURES = (
    "\nThe built models as the defaults place them, seen from the front with the chain planes "
    "(green;\ndashed: planned on the seen region), and one chain's plan over its true section "
    "(grey), drawn by\ndocs/figures/make_model_figures.py:\n\n"
    + "| "
    + " | ".join(title for title, _, _, _ in _FIGURES)
    + " |\n"
    + "|---|---|---|\n"
    + "| "
    + " | ".join(f"![{a}](figures/{n}_front.svg)" for _, n, a, _ in _FIGURES)
    + " |\n"
    + "| "
    + " | ".join(f"![{b}](figures/{n}_chain.svg)" for _, n, _, b in _FIGURES)
    + " |\n"
)

#: (label, placement, planner) of the two settings compared.
SETTINGS = (
    ("before: fit size, paper", Placement(fit="size"), "paper"),
    ("after: defaults", Placement(), None),
)


def _worst(plan, key: str) -> float | None:
    figures = [getattr(c.fidelity, key) for c in plan.chains if c.fidelity is not None]
    values = [v for v in figures if v is not None]
    return max(values) / plan.edge_length if values else None


def _l(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def measure(loaded, placement: Placement, planner: str | None) -> tuple[dict, float]:
    settings = DisplaySettings()
    options = {} if planner is None else {"planner": planner}
    start = time.perf_counter()
    plan = plan_display(loaded, settings, placement=placement, **options)
    seconds = time.perf_counter() - start
    statics = "-"
    if plan.folded_per_chain > 0:
        statics = "yes" if analyze_plan(plan).feasible else "no"
    row = {
        "statics": statics,
        "overflows": sum(c.status == "overflow" for c in plan.chains),
        "seen": sum(c.follows == "seen_region" for c in plan.chains),
        "front": _worst(plan, "front_miss_mm"),
        "thick": _worst(plan, "thick_miss_mm"),
        "outside": _worst(plan, "outside_mm"),
        "k_star": plan.folded_per_chain,
        "n": settings.particles_per_chain,
        "scale": plan.fit.scale if plan.fit is not None else 1.0,
        "binding": plan.fit.binding if plan.fit is not None else None,
        "planner": plan.extra.get("planner", planner or "?"),
    }
    return row, seconds


def built_models(folder: Path) -> list[tuple[str, object]]:
    """(label, LoadedMesh) of the models the tests build, written to ``folder``."""
    from support.built_models import house_ifc, relief_file

    from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions

    models = []
    try:
        house = house_ifc(folder / "house.ifc")
    except ImportError:
        print("no IFC house: ifcopenshell is not installed", file=sys.stderr)
    else:
        everything = IfcOptions(include=tuple(c for c in DEFAULT_EXCLUDED if c != "IfcAnnotation"))
        models.append(("house.ifc (built; default elements)", load_mesh(house, weld=False)))
        models.append(
            (
                "house.ifc (built; plot, rooms, openings, trees too)",
                load_mesh(house, weld=False, ifc=everything),
            )
        )
    for name, up in (("relief.stl", "+z"), ("relief.obj", "+y")):
        path = relief_file(folder / name, up=up)
        models.append((f"{name} (built; {up} up, flat back)", load_mesh(path, weld=False)))
    return models


def main(argv: list[str]) -> int:
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)
    out = Path(argv[0]) if argv else OUT
    names = []
    if MESHES.is_dir():
        names = sorted(p.name for p in MESHES.iterdir() if p.suffix.lower() != ".md")
    else:
        print(real_models_absent_reason(), file=sys.stderr)
    folder = Path(tempfile.mkdtemp(prefix="chainfold-defaults-"))
    models = [(name, lambda name=name: load_mesh(MESHES / name)) for name in names]
    models += [(label, lambda m=m: m) for label, m in built_models(folder)]
    lines = [
        "| model | setting | overflows | seen region | front miss (l) | thick miss (l) "
        "| outside (l) | K* of N | scale vs size fit | binds | statics feasible | time (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    totals = {label: [0, 0.0] for label, _, _ in SETTINGS}
    for name, load in models:
        loaded = load()
        for label, placement, planner in SETTINGS:
            row, seconds = measure(loaded, placement, planner)
            totals[label][0] += row["overflows"]
            totals[label][1] += seconds
            line = (
                f"| {name} | {label} ({row['planner']}) | {row['overflows']} | {row['seen']} | "
                f"{_l(row['front'])} | {_l(row['thick'])} | {_l(row['outside'])} | "
                f"{row['k_star']} of {row['n']} | {row['scale']:.2f} | {row['binding']} | "
                f"{row['statics']} | {seconds:.2f} |"
            )
            lines.append(line)
            print(line, flush=True)
    (before, b), (after, a) = totals.items()
    ratio = a[1] / b[1] if b[1] > 0 else float("nan")
    summary = (
        f"| all {len(models)} models | {before}: {b[0]} overflows, {b[1]:.1f} s; "
        f"{after}: {a[0]} overflows, {a[1]:.1f} s | | | | | | | | | | {ratio:.2f} x |"
    )
    lines.append(summary)
    print(summary)
    text = (
        "# The real models before and after the defaults\n\n"
        "Made by `python3 dev.py bench defaults` (benchmarks/bench_defaults.py) on the default "
        "display, 24 chains × 160 particles, l = 10 mm, H = 300 mm. *before*: the fit to the "
        "display's size and the seed paper's walk; *after*: the defaults (the fit to the "
        'particle budget, docs/frames.md "Fit", and the default planner). Misses and the '
        "outside distance are the worst over every chain, in units of l (docs/plan-file.md "
        '"Fidelity"); *scale* is the chosen scale against the fit to size; *time* is '
        "placing, sectioning and planning on a shared 2-core machine (the model loaded); "
        '"statics feasible" is planner.mechanics.analysis with the default hardware profile; '
        "*seen region*: chains whose full outline overflows even at half size, planned on "
        'what is seen from the front (docs/frames.md "Fit"). The last four rows are models '
        "the tests build (tests/support/built_models.py): an IFC house as BIM viewers show it "
        "and with everything its export holds, and a flat-backed facade relief as a Z-up STL "
        "and a Y-up OBJ. [fidelity.md](fidelity.md) compares the two planners at one "
        "placement.\n\n" + "\n".join(lines) + "\n" + PICTURES
    )
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
