"""The legend of the 3D view: every colour the scene uses and what it means.

The rows are the scene's own colour table (``scene.palette.PALETTE``), the one the scene
draws with, so the legend cannot drift from what is drawn. ``legend_html`` is pure (tested
without a browser); the View panel shows it.
"""

from __future__ import annotations

from html import escape

from chainfold.app.web.scene import palette

__all__ = ["ALERT_COLOR", "legend_html", "legend_colors"]

#: Outlines and labels of chains that overflow or cannot fold in the plan's order.
ALERT_COLOR = palette.color("alert")


def _swatch(color: tuple[int, int, int], style: str) -> str:
    rgb = "rgb({},{},{})".format(*color)
    if style == "line":
        box = f"display:inline-block;width:18px;height:0;border-top:3px solid {rgb};"
        return f'<span style="{box}vertical-align:middle"></span>'
    box = f"display:inline-block;width:14px;height:14px;background:{rgb};border-radius:3px;"
    return f'<span style="{box}vertical-align:middle;margin:0 2px"></span>'


def legend_html(entries=palette.PALETTE) -> str:
    """One line per role: its swatches (L and R shades side by side) and its meaning."""
    rows = "".join(
        '<div style="margin:2px 0">'
        + "".join(_swatch(c, entry.style) for c in entry.colors)
        + f" {escape(entry.meaning)}</div>"
        for entry in entries
    )
    return f'<div class="chainfold-legend" style="font-size:0.8em;line-height:1.35">{rows}</div>'


def legend_colors(entries=palette.PALETTE) -> set[tuple[int, int, int]]:
    """Every colour the legend shows a swatch of."""
    return {c for entry in entries for c in entry.colors}
