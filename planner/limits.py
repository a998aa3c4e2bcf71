"""The work one input may cause, bounded (docs/limits.md).

Every entry point (command-line options, plan, project and profile files, uploads in the
app) asks what the work will cost, in the units below, before doing it, and refuses with
one line naming the limit. The limits sit far above any display that can be built (the
paper's prototype has tens of particles; docs/limits.md gives the reasoning) and far below
what would exhaust a desktop's memory or take minutes.

Each limit can be changed with an environment variable, ``CHAINFOLD_MAX_<KEY>``, read
whenever the limit is checked (so a test or a server can set it at run time).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from chainfold.planner.errors import InputError

__all__ = [
    "ALL_LIMITS",
    "CHAINS",
    "COORDINATE",
    "CURVE_CELLS",
    "CURVE_POINTS",
    "DISPLAY_CELLS",
    "DISPLAY_PARTICLES",
    "IFC_BOOLEAN_TRIANGLES",
    "IFC_ITEMS",
    "IFC_SWEEP_EDGES",
    "IFC_TRIANGLES",
    "JSON_DEPTH",
    "LOAD_MEMORY",
    "LOAD_SECONDS",
    "LimitError",
    "Limit",
    "MODEL_BYTES",
    "PARTICLES",
    "SECTION_PAIRS",
    "TEXT_BYTES",
    "TRIANGLES",
    "UNPACKED_BYTES",
]


class LimitError(InputError):
    """An input whose work would exceed one of the limits (exit status 2, like bad input)."""


@dataclass(frozen=True)
class Limit:
    """One named limit: ``default`` in ``unit``, overridable by ``CHAINFOLD_MAX_<KEY>``."""

    key: str
    unit: str
    default: float
    about: str

    @property
    def env(self) -> str:
        """The environment variable that overrides this limit."""
        return f"CHAINFOLD_MAX_{self.key.upper()}"

    def value(self) -> float:
        """The limit now in force: the environment's value, or the default."""
        text = os.environ.get(self.env)
        if text is None or not text.strip():
            return self.default
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (value > 0 and math.isfinite(value)):  # NaN and inf fail: never switched off
            raise InputError(f"{self.env}={text!r}: a limit must be a positive, finite number")
        return value

    def check(self, amount: float, what: str, verb: str = "needs") -> None:
        """Raise LimitError when ``amount`` (in this limit's unit) exceeds the limit.

        ``what`` names the input ("each chain", "chain 3's curve") and ``verb`` says how it
        relates to the amount ("needs", "is", "holds"); an amount needed that is a float is an
        estimate ("about"). An amount that is not a number (an overflow on the way) counts
        as over the limit.
        """
        limit = self.value()
        if amount <= limit:
            return
        if not math.isfinite(amount):
            needs = "more"
        elif verb != "needs" or isinstance(amount, int) or _kind(amount) in "iu":
            needs = _count(amount)  # a measured value, or an exact count (int, numpy int)
        else:
            needs = f"about {_count(amount)}"
        raise LimitError(
            f"{what} {verb} {needs} {self.unit}: over the limit of {_count(limit)} {self.unit} "
            f"({self.about}; {self.env} changes it)"
        )


def _kind(value) -> str:
    """NumPy's kind letter of a scalar ("i", "u", "f"); "f" for a Python float."""
    return getattr(getattr(value, "dtype", None), "kind", "f")


def _count(value: float) -> str:
    """A count for a message: 1,000,000 or 2.5e+13."""
    if math.isfinite(value) and abs(value) < 1e15:
        return f"{round(value):,}"
    return f"{value:.3g}"


#: Cells the walk may cross for one curve (docs/planning.md "The walk"): about 0.5 s, 150 MB.
CURVE_CELLS = Limit("curve_cells", "lattice cells", 1_000_000, "lattice cells per curve")

#: Cells walked for a whole display, summed over its chains: about 2 s.
DISPLAY_CELLS = Limit("display_cells", "lattice cells", 4_000_000, "lattice cells per display")

#: Particles in one chain, N.
PARTICLES = Limit("particles", "particles", 20_000, "particles per chain")

#: Chains of one display, C.
CHAINS = Limit("chains", "chains", 4_096, "chains per display")

#: Particles of a whole display, C x N: planning and writing cost about 40 us and 4 kB each.
DISPLAY_PARTICLES = Limit(
    "display_particles", "particles", 100_000, "chains x particles per display"
)

#: Points of all curves of one plan file (a display's slices rarely need more than a few
#: thousand per chain).
CURVE_POINTS = Limit("curve_points", "points", 2_000_000, "curve points per plan file")

#: The largest length or coordinate, in mm (model files: in their own units). Larger values
#: overflow on the way (a squared 1e300 is infinite) long before they could mean a display.
COORDINATE = Limit("coordinate", "mm", 1e9, "largest coordinate or length")

#: Triangles of one model, after reading it and before cleaning it (about 300 B each).
TRIANGLES = Limit("triangles", "triangles", 5_000_000, "triangles per model")

#: Bytes of a model file as stored (the default of ``chainfold plan --max-mb``).
MODEL_BYTES = Limit("model_bytes", "bytes", 200e6, "bytes per model file")

#: Bytes a compressed model (a 3MF zip archive) unpacks to, checked before unpacking.
UNPACKED_BYTES = Limit("unpacked_bytes", "bytes", 400e6, "decompressed bytes per model")

#: Pairs of a face and a chain plane it reaches, when a model is sliced (about 250 bytes
#: each while the section is made): a fan of slivers across the display reaches every plane.
SECTION_PAIRS = Limit("section_pairs", "crossings", 8_000_000, "face-plane crossings per section")

#: Representation items an IFC model places once its mapped items are expanded, before the
#: geometry iterator tessellates them (a house exports a few thousand; each item costs
#: milliseconds to seconds of tessellation).
IFC_ITEMS = Limit("ifc_items", "items", 200_000, "IFC representation items per model")

#: Triangles an IFC model's tessellation makes, estimated from its structure before the
#: geometry iterator starts (planner/files/ifc_cost.py): a circle's segments grow with its
#: radius, shared profiles and maps multiply; the model is refused past TRIANGLES anyway.
IFC_TRIANGLES = Limit(
    "ifc_triangles", "triangles", 5_000_000, "IFC triangles, estimated before tessellation"
)

#: Edges of the paths an IFC model's swept solids follow (swept disks, pipes, rebars): the
#: OpenCascade kernel builds each in 6-10 ms on a 2-core machine, so 2,000 take 12-20 s.
IFC_SWEEP_EDGES = Limit("ifc_sweep_edges", "path edges", 2_000, "IFC swept path edges")

#: Operand triangles of an IFC model's boolean operations (boolean results and openings):
#: the boolean kernel works through about 400,000 a second (5,000,000: about 12 s on a
#: 2-core machine); a chain of k cuts grows with k^2.
IFC_BOOLEAN_TRIANGLES = Limit(
    "ifc_boolean_triangles", "operand triangles", 5_000_000, "IFC boolean operand triangles"
)

#: Memory a model reader may take in its child process, on top of what it starts with
#: (planner/files/isolated.py), and the wall-clock time it may take.
LOAD_MEMORY = Limit("load_memory", "bytes", 3e9, "memory to read a model")
LOAD_SECONDS = Limit("load_seconds", "s", 60.0, "seconds to read a model")

#: Bytes of a text file: plan, curve, profile, project, transform, device profile (a project
#: embedding a model at the model limit, base64-encoded, is about 267 MB).
TEXT_BYTES = Limit("text_bytes", "bytes", 300e6, "bytes per text file")

#: Nesting depth of a JSON file (a plan file nests 6 levels deep).
JSON_DEPTH = Limit("json_depth", "levels", 64, "JSON nesting depth")

ALL_LIMITS = (
    CURVE_CELLS,
    CURVE_POINTS,
    DISPLAY_CELLS,
    PARTICLES,
    CHAINS,
    DISPLAY_PARTICLES,
    COORDINATE,
    TRIANGLES,
    SECTION_PAIRS,
    IFC_ITEMS,
    IFC_TRIANGLES,
    IFC_SWEEP_EDGES,
    IFC_BOOLEAN_TRIANGLES,
    MODEL_BYTES,
    UNPACKED_BYTES,
    LOAD_MEMORY,
    LOAD_SECONDS,
    TEXT_BYTES,
    JSON_DEPTH,
)
