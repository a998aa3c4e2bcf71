"""Draw the placed-model figures of docs/frames.md and docs/defaults.md with chainfold's own
code: the IFC house and the flat-backed relief the tests build (tests/support/built_models.py),
placed by the defaults, seen from the front with the chain planes, and one chain's plan.

Run: .venv/bin/python docs/figures/make_model_figures.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import shapely

from chainfold.app.svg_figure import chain_svg
from chainfold.planner.display.placement import transform_vertices
from chainfold.planner.display.stages import chain_curves, plan_display
from chainfold.planner.files import load_mesh
from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions
from chainfold.planner.plan_model import DisplaySettings

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests"))
from support.built_models import house_ifc, relief_file  # noqa: E402


def front_svg(loaded, plan, width_px: int = 480) -> str:
    """The placed model seen from the front (its silhouette on the display's X-Z plane),
    the display's outline and every chain's plane; chains on their seen region dashed."""
    settings = plan.display
    placed = transform_vertices(np.asarray(loaded.mesh.vertices), plan.source.transform)
    corners = placed[np.asarray(loaded.mesh.faces)][:, :, [0, 2]]
    triangles = shapely.polygons(corners)
    silhouette = shapely.union_all(triangles[shapely.area(triangles) > 0], grid_size=0.01)
    half = settings.width / 2
    lo = np.array([-half, -settings.height]) - 10
    hi = np.array([half, 0.0]) + 10
    scale = width_px / (hi[0] - lo[0])
    height_px = int(np.ceil((hi[1] - lo[1]) * scale))

    def xy(p) -> str:
        p = np.atleast_2d(p)
        x = (p[:, 0] - lo[0]) * scale
        y = (hi[1] - p[:, 1]) * scale
        return " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(x, y, strict=True))

    bottom = -settings.height
    outline = xy([[-half, 0], [half, 0], [half, bottom], [-half, bottom]])
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width_px}" height="{height_px}">',
        '<rect width="100%" height="100%" fill="white"/>',
        f'<polygon points="{outline}" fill="none" stroke="#888" stroke-width="1"/>',
    ]
    for polygon in shapely.get_parts(silhouette):
        for ring in (polygon.exterior, *polygon.interiors):
            parts.append(
                f'<polygon points="{xy(np.asarray(ring.coords))}" fill="#cfd8e3" '
                'stroke="#567" stroke-width="0.5"/>'
            )
    for chain in plan.chains:
        dash = ' stroke-dasharray="4,3"' if chain.follows == "seen_region" else ""
        colour = "#c0392b" if chain.status == "overflow" else "#2e7d32"
        parts.append(
            f'<polyline points="{xy([[chain.x, 0], [chain.x, -settings.height]])}" '
            f'stroke="{colour}" stroke-width="1"{dash} fill="none"/>'
        )
    parts.append("</svg>")
    return "\n".join(parts)


def chain_figure(loaded, plan, index: int) -> str:
    """One chain's plan over its true section's region (grey)."""
    settings = plan.display
    placed = transform_vertices(np.asarray(loaded.mesh.vertices), plan.source.transform)
    true = chain_curves(placed, np.asarray(loaded.mesh.faces), settings)[index]
    chain = plan.chains[index]
    return chain_svg(chain, settings.edge_length, settings.start_point, region=true.region)


def main() -> None:
    settings = DisplaySettings()
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        house = house_ifc(folder / "house.ifc")
        everything = IfcOptions(include=tuple(c for c in DEFAULT_EXCLUDED if c != "IfcAnnotation"))
        relief = relief_file(folder / "relief.stl")
        cases = {
            "house_default": load_mesh(house, weld=False),
            "house_everything": load_mesh(house, weld=False, ifc=everything),
            "relief_stl": load_mesh(relief, weld=False),
        }
        for name, loaded in cases.items():
            plan = plan_display(loaded, settings)
            (HERE / f"{name}_front.svg").write_text(front_svg(loaded, plan), encoding="utf-8")
            seen = [c.index for c in plan.chains if c.follows == "seen_region"]
            worst = max(plan.chains, key=lambda c: c.curve_particles).index
            index = seen[0] if seen else worst
            (HERE / f"{name}_chain.svg").write_text(
                chain_figure(loaded, plan, index), encoding="utf-8"
            )
            print(f"{name}: chain {index}; {plan.fit.note}")


if __name__ == "__main__":
    main()
