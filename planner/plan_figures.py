"""The figures a plan carries about itself: per chain its fidelity, for the display how the
model was fitted and how far it stands out from the wall.

Frozen holders beside the plan's data (planner.plan_model), computed elsewhere
(planner.display.fidelity, .fit, .relief). They are typed on the plan objects and become
JSON objects only in the plan file: ``as_dict`` gives the file's object, ``from_dict`` reads
it back (docs/plan-file.md "Fidelity", "Visible relief", and its table's ``source`` row for
the fit). A figure the file rounds (to 1e-6 mm) is rounded by ``as_dict``, so a plan read
back writes the same text.

>>> f = ChainFidelity(front_miss_mm=1.5, curve_miss_mm=2.0, thick_miss_mm=None, outside_mm=0.0)
>>> ChainFidelity.from_dict(f.as_dict()) == f, f.shown_miss_mm
(True, 2.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chainfold.planner.errors import InputError

__all__ = [
    "DECIMALS",
    "FIT_KEYS",
    "LOW_RELIEF_EDGES",
    "ChainFidelity",
    "PlanFit",
    "Relief",
    "finite_number",
]

#: The plan file rounds lengths to this many decimals of a mm (a micrometre's thousandth,
#: far below any tolerance of the lattice).
DECIMALS = 6
#: Depths closer than this (mm) are the same: the plan file's rounding of a vertex.
_SAME_MM = 1e-6
#: A display standing out less than this many particle edges beyond a straight chain
#: shows nothing a viewer would call a relief (planner.display.relief's warning).
LOW_RELIEF_EDGES = 2.0
#: The keys of the plan file's "source" that record the fit, in the order written.
FIT_KEYS = ("fit", "fit_scale", "fit_binding", "fit_note", "fit_shift_mm", "fit_seen_chains")


def _round(value: float | None) -> float | None:
    return None if value is None else round(float(value), DECIMALS)


def finite_number(value, where: str) -> float:
    """A finite number read from a plan file (not a bool); InputError names ``where``
    otherwise (the plan file's reader's rule for every number)."""
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if not ok:
        raise InputError(f"{where} must be a finite number")
    return float(value)


def _optional(value, where: str) -> float | None:
    return None if value is None else finite_number(value, where)


@dataclass(frozen=True)
class ChainFidelity:
    """How faithfully one chain shows its true section, mm (docs/plan-file.md "Fidelity"):
    its front miss, curve miss (= the chain's error_mm), thick-feature miss and curve
    particles' largest distance outside the region; None where not measured (thick and
    outside need a region).

    ``worst_point`` (2,) float, where the curve miss is largest, and ``worst_thick``,
    whether the section is a particle thick there, locate the miss for the chain's warning
    (planner.display.fidelity.fidelity_warning); the plan file does not hold them, so they
    are None after a read and take no part in equality.
    """

    front_miss_mm: float | None
    curve_miss_mm: float | None
    thick_miss_mm: float | None = None
    outside_mm: float | None = None
    worst_point: np.ndarray | None = field(default=None, compare=False)
    worst_thick: bool | None = field(default=None, compare=False)

    @property
    def worst_mm(self) -> float:
        """The larger of the front and whole-curve miss (0 when neither was measured)."""
        figures = (self.front_miss_mm, self.curve_miss_mm)
        return max((v for v in figures if v is not None), default=0.0)

    @property
    def shown_miss_mm(self) -> float | None:
        """The miss a viewer judges a chain by: the larger of its front miss and its miss
        where the section is a particle thick (else its whole curve's); None when neither is
        recorded (the figure the app colours chains by, planner.display.fidelity.chain_miss_mm)."""
        body = self.thick_miss_mm if self.thick_miss_mm is not None else self.curve_miss_mm
        values = [float(v) for v in (self.front_miss_mm, body) if v is not None]
        return max(values) if values else None

    def as_dict(self) -> dict:
        """The plan file's per-chain "fidelity" object, figures rounded to 1e-6 mm."""
        return {
            "front_miss_mm": _round(self.front_miss_mm),
            "curve_miss_mm": _round(self.curve_miss_mm),
            "thick_miss_mm": _round(self.thick_miss_mm),
            "outside_mm": _round(self.outside_mm),
        }

    @classmethod
    def from_dict(cls, data, where: str = "fidelity") -> ChainFidelity | None:
        """The figures of a plan file's "fidelity" object (None for null); a figure the file
        leaves out (an older file) is None, keys this version does not know are ignored;
        InputError names the first figure that is not a number or null."""
        if data is None:
            return None
        if not isinstance(data, dict):
            raise InputError(f"{where} must be a JSON object")
        figures = {
            key: _optional(data.get(key), f"{where}.{key}")
            for key in ("front_miss_mm", "curve_miss_mm", "thick_miss_mm", "outside_mm")
        }
        return cls(**figures)


@dataclass(frozen=True)
class PlanFit:
    """How the model was scaled and what binds, as the plan records it (docs/frames.md
    "Fit"; the plan file's "source" keys FIT_KEYS).

    mode : "budget", "size" or "none" (Placement.fit); scale : the scale against the fit to
    width and height; binding : "width", "height" or "particles" (None for mode "none");
    note : what binds and by how much, in words (planner.display.fit.FitReport.describe);
    shift_mm : how far the model was moved across from the centre; seen_chains : the chains
    planned on their seen region. The budget search knows more (its FitReport); this is
    what a plan read back still says.
    """

    mode: str
    scale: float = 1.0
    binding: str | None = None
    note: str = ""
    shift_mm: float = 0.0
    seen_chains: tuple[int, ...] = ()

    def as_dict(self) -> dict:
        """The plan file's fit keys of "source", in the order FIT_KEYS."""
        return {
            "fit": self.mode,
            "fit_scale": round(float(self.scale), DECIMALS),
            "fit_binding": self.binding,
            "fit_note": self.note,
            "fit_shift_mm": round(float(self.shift_mm), DECIMALS),
            "fit_seen_chains": [int(j) for j in self.seen_chains],
        }

    @classmethod
    def from_dict(cls, source: dict, where: str = "source") -> PlanFit | None:
        """The fit a plan file's "source" object records (None without a "fit" key); a key
        an older file lacks takes its default; InputError names the first bad one."""
        if "fit" not in source:
            return None
        mode, binding, note = source["fit"], source.get("fit_binding"), source.get("fit_note", "")
        if not isinstance(mode, str):
            raise InputError(f"{where}.fit must be a string")
        if binding is not None and not isinstance(binding, str):
            raise InputError(f"{where}.fit_binding must be a string or null")
        if not isinstance(note, str):
            raise InputError(f"{where}.fit_note must be a string")
        seen = source.get("fit_seen_chains", [])
        ok = isinstance(seen, list) and all(
            isinstance(j, int) and not isinstance(j, bool) and j >= 0 for j in seen
        )
        if not ok:
            raise InputError(f"{where}.fit_seen_chains must be a list of chain indices")
        return cls(
            mode=mode,
            scale=finite_number(source.get("fit_scale", 1.0), f"{where}.fit_scale"),
            binding=binding,
            note=note,
            shift_mm=finite_number(source.get("fit_shift_mm", 0.0), f"{where}.fit_shift_mm"),
            seen_chains=tuple(int(j) for j in seen),
        )


@dataclass(frozen=True)
class Relief:
    """The visible relief of a display plan, mm (docs/plan-file.md "Visible relief").

    front_mm : the largest depth of the display's front from the wall (0 without particles);
    typical_mm : its 90th percentile over the display's face (every chain, heights every
        l / 8 from the rail to -H, where the chain reaches), background included;
    straight_mm : the front of a chain hanging straight, s + l;
    edge_mm : the particle edge l;
    model_mm : (width X, depth Y, height Z) of the model's placed bounding box, None
        without a model; silhouette_mm : the silhouette relief's depth when the display
        was planned on the model's raised outline (planner.display.silhouette), else None,
        and silhouette_placed_mm : how deep it came out as placed (the fit scales it).
    """

    front_mm: float
    typical_mm: float
    straight_mm: float
    edge_mm: float
    model_mm: tuple[float, float, float] | None = None
    silhouette_mm: float | None = None
    silhouette_placed_mm: float | None = None

    @property
    def stands_out_mm(self) -> float:
        """How far the front stands out beyond a straight chain (0 for a flat display; a
        difference below the plan file's micrometre rounding is none)."""
        out = self.front_mm - self.straight_mm
        return out if out > _SAME_MM else 0.0

    @property
    def low(self) -> bool:
        """Whether it stands out less than LOW_RELIEF_EDGES particle edges."""
        return self.stands_out_mm < LOW_RELIEF_EDGES * self.edge_mm

    def as_dict(self) -> dict:
        """The plan file's top-level "relief" object."""
        out = {
            "front_mm": round(self.front_mm, DECIMALS),
            "typical_mm": round(self.typical_mm, DECIMALS),
            "straight_mm": round(self.straight_mm, DECIMALS),
            "stands_out_mm": round(self.stands_out_mm, DECIMALS),
        }
        if self.model_mm is not None:
            width, depth, height = self.model_mm
            out["model_mm"] = {
                "width": round(width, DECIMALS),
                "depth": round(depth, DECIMALS),
                "height": round(height, DECIMALS),
            }
        if self.silhouette_mm is not None:
            out["silhouette_mm"] = self.silhouette_mm
        if self.silhouette_placed_mm is not None:
            out["silhouette_placed_mm"] = round(self.silhouette_placed_mm, DECIMALS)
        return out

    @classmethod
    def from_dict(cls, data, edge_mm: float) -> Relief | None:
        """The relief a plan file recorded, None when it holds none (an older plan) or not a
        well-formed one (its readers then measure it from the particles,
        planner.display.relief.plan_relief). ``stands_out_mm`` is derived, not read."""
        if not isinstance(data, dict):
            return None
        try:
            model = data.get("model_mm")
            return cls(
                front_mm=finite_number(data["front_mm"], "relief.front_mm"),
                typical_mm=finite_number(data["typical_mm"], "relief.typical_mm"),
                straight_mm=finite_number(data["straight_mm"], "relief.straight_mm"),
                edge_mm=float(edge_mm),
                model_mm=None
                if model is None
                else tuple(
                    finite_number(model[k], f"relief.model_mm.{k}")
                    for k in ("width", "depth", "height")
                ),
                silhouette_mm=_optional(data.get("silhouette_mm"), "relief.silhouette_mm"),
                silhouette_placed_mm=_optional(
                    data.get("silhouette_placed_mm"), "relief.silhouette_placed_mm"
                ),
            )
        except (KeyError, TypeError, InputError):
            return None
