"""Draw the planner figures of docs/planning.md with chainfold's own code.

Run: .venv/bin/python docs/figures/make_figures.py
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
from shapely.geometry import box

from chainfold.app.svg_figure import chain_svg
from chainfold.planner.display.chain_plans import ChainCurve, plan_chains
from chainfold.planner.display.regions import boundary_curve
from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.display.strips import strip_curve
from chainfold.planner.plan_model import DisplaySettings

HERE = Path(__file__).resolve().parent
L = 10.0
H = L * np.sqrt(3) / 2

FIGURES = {
    # the walk's first worked case (docs/planning.md "The walk"): a straight drop of 2.5 h
    # plans R, L, L, R
    "drop_2_5h": [[10, 0], [10, -2.5 * H]],
    # a curve that passes exactly through lattice vertices and turns on one
    "vertex_hit": [[10, 0], [10, -H], [25, -3 * H], [25, -5 * H]],
    # the paper's X case: the curve dips across an edge and comes back across it
    "x_case": [[10, 0], [10, -0.8 * H], [11, -1.2 * H], [12, -0.8 * H], [14, -2.6 * H]],
    # a profile like the paper's head figure
    "profile": [
        [10, 0],
        [12, -15],
        [22, -25],
        [30, -38],
        [24, -48],
        [32, -60],
        [20, -75],
        [16, -95],
    ],
}


#: One chain's display (l = 10, s = 5: the wall band is u <= 10) for the strip planner's figures.
STRIP_SETTINGS = DisplaySettings(chains=1, edge_length=L, height=110.0, particles_per_chain=120)
BAND = box(-20, -110, 10, 0)

#: Regions R of docs/planning.md "The strip planner", in (u, v) mm.
STRIP_FIGURES = {
    # a house under a roof sheet 2 mm (0.2 l) thick reaching 30 mm past its front, inside
    # lattice row 4 (v -4 h .. -5 h): the paper's walk goes out and back in one row
    "roof": BAND.union(box(0, -95, 40, -40)).union(box(0, -40, 70, -38)),
    # a body joined to the wall band only by a sliver 0.3 mm thick, as a scan's open
    # piece leaves one: the paper's walk runs out and back along it and erases the body
    "sliver": BAND.union(box(35, -85, 75, -35)).union(box(10, -60.3, 35, -60)),
    # a comb of sheets 3 mm thick, 18 mm apart (just over 2 h), 60 mm out from the wall, as
    # the truss bridge's and the radio tower's bars: grown by a whole particle each, they
    # would close the gaps between them; grown to the next lattice row, they keep them
    "comb": BAND.union(box(0, -28, 60, -25))
    .union(box(0, -46, 60, -43))
    .union(box(0, -64, 60, -61))
    .union(box(0, -82, 60, -79)),
}


def strip_figure(name: str, region) -> None:
    """The paper's walk and the strip planner on one region, side by side as two SVGs."""
    curve = boundary_curve(region, STRIP_SETTINGS)
    item = ChainCurve(0, 0.0, curve, (), region)
    for planner in ("paper", "strip"):
        chain = plan_chains([item], STRIP_SETTINGS, planner=planner).chains[0]
        used = sum(1 for f in chain.folds if f != "S")
        chain = replace(
            chain,
            folds=chain.folds[:used],
            roles=chain.roles[:used],
            vertices=chain.vertices[:used],
        )
        walked = strip_curve(curve, region, STRIP_SETTINGS) if planner == "strip" else None
        svg = chain_svg(
            chain, L, STRIP_SETTINGS.start_point, width_px=320, region=region, walked=walked
        )
        (HERE / f"strip_{name}_{planner}.svg").write_text(svg)
        f = chain.fidelity
        print(
            f"strip_{name}_{planner}: front miss {f.front_miss_mm:.1f} mm, "
            f"outside {f.outside_mm:.1f} mm"
        )


def main() -> None:
    for name, points in FIGURES.items():
        plan, curve = single_chain_plan(np.array(points, dtype=float), L)
        svg = chain_svg(plan.chains[0], L, curve.start, width_px=320)
        (HERE / f"{name}.svg").write_text(svg)
        print(name, "".join(curve.folds))
    for name, region in STRIP_FIGURES.items():
        strip_figure(name, region)


if __name__ == "__main__":
    main()
