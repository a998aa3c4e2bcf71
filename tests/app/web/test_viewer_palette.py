"""The scene's colours: every colour drawn is in the legend, and the particle colours stay
apart, also for colour-blind viewers.

Colour-vision deficiency is simulated with the full-severity matrices of Machado, Oliveira
and Fernandes, "A Physiologically-based Model for Simulation of Color Vision Deficiency"
(IEEE TVCG 2009), on linear RGB; distances are CIE76 Delta E in CIE Lab (D65).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from chainfold.app.web.scene import geometry as geo
from chainfold.app.web.scene import palette
from chainfold.app.web.scene import view as scene_view
from chainfold.app.web.scene.brush import BRUSH_COLOR
from chainfold.app.web.scene.device_view import DEVICE_COLORS
from chainfold.app.web.scene.legend import ALERT_COLOR, legend_colors, legend_html

from .synthetic import synthetic_plan

CVD = {
    "normal": np.eye(3),
    "protan": np.array(
        [
            [0.152286, 1.052583, -0.204868],
            [0.114503, 0.786281, 0.099216],
            [-0.003882, -0.048116, 1.051998],
        ]
    ),
    "deutan": np.array(
        [
            [0.367322, 0.860646, -0.227968],
            [0.280085, 0.672501, 0.047413],
            [-0.011820, 0.042940, 0.968881],
        ]
    ),
    "tritan": np.array(
        [
            [1.255528, -0.076749, -0.178779],
            [-0.078411, 0.930809, 0.147602],
            [0.004733, 0.691367, 0.303900],
        ]
    ),
}
#: The smallest Delta E between particle colours of different roles, under every vision.
MIN_DELTA_E = 14.0


def _lab(rgb, vision: str) -> np.ndarray:
    c = np.asarray(rgb, float) / 255
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    linear = np.clip(CVD[vision] @ linear, 0, 1)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    t = xyz @ linear / np.array([0.9505, 1.0, 1.089])
    f = np.where(t > 0.008856, np.cbrt(t), 7.787 * t + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def delta_e(a, b, vision: str = "normal") -> float:
    return float(np.linalg.norm(_lab(a, vision) - _lab(b, vision)))


def _drawn_particle_colors() -> set[tuple[int, int, int]]:
    """Every colour chain_colors gives a particle, over every grade, role and fold."""
    plan = synthetic_plan()
    chain = plan.chains[0]
    out = set()
    for grade in ("close", "off", "far", "overflow"):
        for role, fold in itertools.product(("curve", "tail", "spare"), "LRS"):
            if (role, fold) not in geo.PARTICLE_COLORS:
                continue
            fake = _as(chain, role, fold, grade, plan.edge_length)
            colors = geo.chain_colors(fake, [0], "miss", plan.edge_length)
            out |= {tuple(int(v) for v in c) for c in colors}
            colors = geo.chain_colors(fake, [0], "fold", plan.edge_length)
            out |= {tuple(int(v) for v in c) for c in colors}
    return out


def _as(chain, role, fold, grade, l):
    """One-particle copy of ``chain`` with ``role``/``fold`` that misses its section by
    ``grade`` (its error_mm: the figure planner.display.fidelity.chain_miss_mm falls back to)."""
    miss = {"close": 0.0, "off": 1.5 * l, "far": 3 * l, "overflow": 0.0}[grade]
    return replace(
        chain,
        folds=(fold,),
        roles=(role,),
        vertices=(chain.vertices[0],),
        error_mm=miss,
        status="overflow" if grade == "overflow" else "ok",
        fidelity=None,
    )


def test_every_colour_the_scene_draws_is_in_the_legend():
    shown = legend_colors()
    drawn = _drawn_particle_colors()
    assert {c for grade in geo.MISS_COLORS.values() for c in grade.values()} <= drawn
    drawn |= set(DEVICE_COLORS.values()) | {ALERT_COLOR, BRUSH_COLOR}
    drawn |= {getattr(scene_view, name) for name in dir(scene_view) if name.endswith("_COLOR")}
    assert drawn <= shown, sorted(drawn - shown)
    html = legend_html()
    for c in shown:
        assert "rgb({},{},{})".format(*c) in html


def test_the_miss_grades_are_drawn_and_named():
    plan = synthetic_plan()
    l = plan.edge_length
    for grade in ("off", "far", "overflow"):
        fake = _as(plan.chains[0], "curve", "L", grade, l)
        assert geo.miss_grade(fake, l) == grade
        assert tuple(geo.chain_colors(fake, [0], "miss", l)[0]) == geo.MISS_COLORS[grade]["L"]
    text = legend_html()
    for word in ("Off", "Far off", "Overflow", "Device state", "Viewer camera", "Rungs"):
        assert word in text


def test_particle_colours_of_different_roles_stay_apart_for_colour_blind_viewers():
    fills = {
        entry.name: entry.colors
        for entry in palette.PALETTE
        if entry.style == "fill" and entry.name not in ("wall", "rail", "model", "surface")
    }
    worst = min(
        (delta_e(a, b, vision), name_a, name_b, vision)
        for (name_a, ca), (name_b, cb) in itertools.combinations(fills.items(), 2)
        for a in ca
        for b in cb
        for vision in CVD
    )
    assert worst[0] >= MIN_DELTA_E, worst


def test_overflow_is_far_from_the_device_state_colour():
    # the overflow R purple (130, 40, 160) was 10 Delta E from the device's L (128, 64, 170)
    for over in geo.MISS_COLORS["overflow"].values():
        for vision in CVD:
            assert delta_e(over, DEVICE_COLORS["L"], vision) >= 20, vision
    assert delta_e((130, 40, 160), (128, 64, 170)) < MIN_DELTA_E  # the old pair


def test_the_viewer_surface_stands_out_of_the_wall():
    assert delta_e(palette.color("surface"), palette.color("wall")) > 30
    assert delta_e(palette.color("surface"), palette.color("model")) > 30
