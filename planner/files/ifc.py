"""Reading an IFC building model the way BIM viewers show it (``read_ifc``).

A BIM export holds more than the building one sees: the rooms as volumes (IfcSpace),
the solids cut out of walls for windows and doors (IfcOpeningElement), annotations and
the plot of land with its trees (the IfcSite's body, IfcGeographicElement). Viewers
leave those out by default; so does ``read_ifc`` (DEFAULT_EXCLUDED), and the user may
take any of them in again, leave out more (furniture, say) or show some storeys only
(docs/frames.md "IFC models"). The geometry comes from ifcopenshell's geometry iterator
on the machine's cores, with its hybrid kernel: CGAL for the polyhedral bodies most
exports are made of (an order of magnitude faster than OpenCascade on face sets),
OpenCascade for curved ones and the boolean cuts of openings.

``read_ifc`` takes a path or the file's bytes and plain options and returns arrays and
a report of plain values, so that it can run in a child process of its own.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from chainfold.planner import limits
from chainfold.planner.errors import InputError
from chainfold.planner.files.ifc_cost import check_tessellation, placed_items

__all__ = ["DEFAULT_EXCLUDED", "IfcGeometry", "IfcOptions", "IfcReport", "Progress", "read_ifc"]

#: Classes left out unless asked for: room volumes, the solids of openings (they would fill
#: the holes they cut), annotations, the terrain (the site's own body and its geographic
#: elements).
DEFAULT_EXCLUDED = (
    "IfcSpace",
    "IfcOpeningElement",
    "IfcAnnotation",
    "IfcSite",
    "IfcGeographicElement",
)

# The iterator's kernel: CGAL's simple kernel where it can, OpenCascade where it must.
_KERNEL = "hybrid-cgal-simple-opencascade"

#: progress(fraction 0..1, message)
Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class IfcOptions:
    """Which elements of an IFC model to show.

    include : classes to show although DEFAULT_EXCLUDED leaves them out (or in addition
        to an ``exclude`` of their superclass); exclude : classes to leave out as well
        (subclasses included: "IfcFurnishingElement" leaves out furniture of every kind);
        storeys : names of the IfcBuildingStorey elements to show (empty: every storey,
        and the elements in none); threads : the iterator's threads (None: every core).
    """

    include: tuple[str, ...] = ()
    exclude: tuple[str, ...] = ()
    storeys: tuple[str, ...] = ()
    threads: int | None = None

    def __post_init__(self) -> None:
        for name in ("include", "exclude", "storeys"):
            object.__setattr__(self, name, tuple(str(v) for v in getattr(self, name)))
        both = {c.lower() for c in self.include} & {c.lower() for c in self.exclude}
        if both:
            raise InputError(f"IFC class(es) both included and excluded: {', '.join(sorted(both))}")
        if self.threads is not None and int(self.threads) < 1:
            raise InputError(f"IFC threads must be at least 1, got {self.threads}")

    @property
    def is_default(self) -> bool:
        return not (self.include or self.exclude or self.storeys)

    def to_dict(self) -> dict:
        """The choice as project files and plan sources keep it."""
        return {
            "include": list(self.include),
            "exclude": list(self.exclude),
            "storeys": list(self.storeys),
        }

    @classmethod
    def from_dict(cls, data) -> IfcOptions:
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise InputError("the IFC choice must be an object with include, exclude, storeys")
        lists = {}
        for key in ("include", "exclude", "storeys"):
            value = data.get(key, [])
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                raise InputError(f"the IFC choice's {key!r} must be a list of names")
            lists[key] = tuple(value)
        return cls(**lists)


@dataclass(frozen=True)
class IfcReport:
    """What an IFC file holds and what was shown (plain values, for the app's checklist
    and the plan's source).

    schema : the file's schema ("IFC2X3", "IFC4", ...).
    classes : {class: elements with a body} of every class in the file, by count.
    shown : classes of which elements were drawn; left_out : classes with bodies not drawn.
    storeys : ((name, elevation m, elements with a body in it), ...) by elevation.
    elements : elements drawn; options : the choice that was applied;
    default_left_out : the classes DEFAULT_EXCLUDED leaves out (subclasses included).
    """

    schema: str
    classes: dict[str, int]
    shown: tuple[str, ...]
    left_out: tuple[str, ...]
    storeys: tuple[tuple[str, float, int], ...]
    elements: int
    options: IfcOptions = field(default_factory=IfcOptions)
    default_left_out: tuple[str, ...] = ()

    def choice(self, classes, storeys) -> IfcOptions:
        """The options that show exactly ``classes`` of the file's, from ``storeys`` (names;
        all of them: every storey), as a checklist of the report's classes gives them."""
        classes, storeys = set(classes), set(storeys)
        include = tuple(c for c in self.classes if c in classes and c in self.default_left_out)
        exclude = tuple(
            c for c in self.classes if c not in classes and c not in self.default_left_out
        )
        names = [name for name, _, _ in self.storeys]
        chosen = () if storeys >= set(names) else tuple(n for n in names if n in storeys)
        return IfcOptions(include, exclude, chosen, self.options.threads)

    def to_source(self) -> dict:
        """The plan source's "ifc" record (docs/plan-file.md "Source")."""
        return {
            "schema": self.schema,
            "shown": list(self.shown),
            "left_out": list(self.left_out),
            "storeys": [name for name, _, _ in self.storeys]
            if not self.options.storeys
            else list(self.options.storeys),
            "elements": self.elements,
            **{"choice": self.options.to_dict()},
        }

    def describe(self) -> str:
        """One line: what was shown and what left out."""
        out = ", ".join(f"{c} ({self.classes[c]})" for c in self.left_out) or "nothing"
        storeys = f"; storeys {', '.join(self.options.storeys)}" if self.options.storeys else ""
        return f"IFC {self.schema}: {self.elements} elements shown; left out {out}{storeys}"


@dataclass(frozen=True)
class IfcGeometry:
    """vertices (n, 3) float m (world coordinates), faces (m, 3) int, and the report."""

    vertices: np.ndarray
    faces: np.ndarray
    report: IfcReport


def read_ifc(
    source: str | os.PathLike | bytes,
    options: IfcOptions | None = None,
    *,
    name: str = "model.ifc",
    progress: Progress | None = None,
) -> IfcGeometry:
    """The shown elements of an IFC model as one triangle soup in metres, and the report.

    ``source``: a path or the file's bytes. ``progress(fraction, message)`` hears what the
    file holds (``IfcReport.describe``, fraction 0) before the geometry is made, then each
    element made. Raises InputError (one line naming ``name``) for a file ifcopenshell
    cannot read, an unknown class or storey, or a choice that leaves nothing to show.
    """
    options = options or IfcOptions()
    try:
        import ifcopenshell
        import ifcopenshell.geom
    except ImportError:
        raise InputError(
            f"{name}: reading IFC needs the optional extra: pip install 'chainfold[ifc]'"
        ) from None
    try:
        if isinstance(source, bytes | bytearray | memoryview):
            model = ifcopenshell.file.from_string(bytes(source).decode("utf-8", errors="replace"))
        else:
            model = ifcopenshell.open(str(Path(source)))
        products = [p for p in model.by_type("IfcProduct") if p.Representation is not None]
    except Exception as error:  # ifcopenshell raises RuntimeError and others
        raise InputError(f"{name}: not a readable IFC file ({_short(error)})") from None
    include = _classes(model, options.include, name)
    exclude = _classes(model, options.exclude, name)
    left = [c for c in DEFAULT_EXCLUDED if not _named(c, include)] + list(exclude)
    storey_of = _StoreyOf()
    elevation = _elevation(model)
    storeys = sorted(model.by_type("IfcBuildingStorey"), key=elevation)
    counts: dict[str, int] = {}
    per_storey: dict[int, int] = {}
    sample: dict[str, object] = {}  # one element of each class
    for product in products:
        counts[product.is_a()] = counts.get(product.is_a(), 0) + 1
        sample.setdefault(product.is_a(), product)
        storey = storey_of(product)
        if storey is not None:
            per_storey[storey.id()] = per_storey.get(storey.id(), 0) + 1
    chosen_storeys = _storeys(storeys, options.storeys, name)
    shown = []
    for product in products:
        if any(product.is_a(c) for c in left) and not any(product.is_a(c) for c in include):
            continue
        if chosen_storeys is not None:
            storey = storey_of(product)
            if storey is None or storey.id() not in chosen_storeys:
                continue
        shown.append(product)
    by_count = sorted(counts, key=lambda c: (-counts[c], c))
    shown_classes = [c for c in by_count if c in {p.is_a() for p in shown}]
    report = IfcReport(
        schema=str(model.schema),
        classes={c: counts[c] for c in by_count},
        shown=tuple(shown_classes),
        left_out=tuple(c for c in by_count if c not in shown_classes),
        storeys=tuple(
            (str(s.Name or s.GlobalId), elevation(s), per_storey.get(s.id(), 0)) for s in storeys
        ),
        elements=len(shown),
        options=options,
        default_left_out=tuple(
            c for c in by_count if any(sample[c].is_a(d) for d in DEFAULT_EXCLUDED)
        ),
    )
    if not shown:
        raise InputError(f"{name}: nothing left to show ({report.describe()})")
    # before any tessellation: the items placed, then what tessellating them costs
    limits.IFC_ITEMS.check(placed_items(shown), name, verb="places")
    check_tessellation(shown, _unit_scale(model), name)
    if progress is not None:  # what the file holds, before the geometry takes its time
        progress(0.0, report.describe())
    vertices, faces = _geometry(ifcopenshell, model, shown, options, progress, name)
    if not faces:
        raise InputError(f"{name}: the IFC model holds no geometry ({report.describe()})")
    return IfcGeometry(np.vstack(vertices), np.vstack(faces), report)


def _geometry(ifcopenshell, model, shown: list, options: IfcOptions, progress, name: str):
    """Per-element world-coordinate vertex (metres) and face arrays of ``shown``."""
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("no-normals", True)
    threads = options.threads or os.cpu_count() or 1
    try:
        iterator = ifcopenshell.geom.iterator(
            settings, model, threads, include=shown, geometry_library=_KERNEL
        )
        vertices, faces, count, done = [], [], 0, 0
        if iterator.initialize():
            while True:
                shape = iterator.get()
                v = np.asarray(shape.geometry.verts, dtype=np.float64).reshape(-1, 3)
                f = np.asarray(shape.geometry.faces, dtype=np.int64).reshape(-1, 3)
                if len(f):
                    faces.append(f + count)
                    vertices.append(v)
                    count += len(v)
                done += 1
                if progress is not None:
                    progress(min(done / len(shown), 1.0), f"{done} of {len(shown)} elements")
                if not iterator.next():
                    break
    except InputError:
        raise
    except Exception as error:
        raise InputError(f"{name}: not a readable IFC file ({_short(error)})") from None
    return vertices, faces


def _classes(model, names: Sequence[str], name: str) -> list[str]:
    """The schema's spelling of each class name; InputError for one the schema lacks."""
    import ifcopenshell.ifcopenshell_wrapper as wrapper

    schema = wrapper.schema_by_name(model.schema)
    out = []
    for given in names:
        try:
            declaration = schema.declaration_by_name(given)
        except Exception:
            raise InputError(
                f"{name}: {given!r} is not an IFC class of the file's schema {model.schema}"
            ) from None
        out.append(declaration.name())
    return out


def _named(cls: str, names: Sequence[str]) -> bool:
    return cls.lower() in {n.lower() for n in names}


def _storeys(storeys: list, chosen: Sequence[str], name: str) -> set[int] | None:
    """Ids of the chosen storeys (by name or GlobalId), None for every storey."""
    if not chosen:
        return None
    by_name = {}
    for storey in storeys:
        for key in (storey.Name, storey.GlobalId):
            if key:
                by_name.setdefault(str(key), storey.id())
    missing = [s for s in chosen if s not in by_name]
    if missing:
        known = ", ".join(repr(str(s.Name or s.GlobalId)) for s in storeys) or "none"
        raise InputError(f"{name}: no storey {missing[0]!r}; its storeys are {known}")
    return {by_name[s] for s in chosen}


def _unit_scale(model) -> float:
    """Metres per unit of the file's lengths (1 when its units cannot be read)."""
    import ifcopenshell.util.unit

    try:
        scale = float(ifcopenshell.util.unit.calculate_unit_scale(model))
    except Exception:  # a file with broken units: its lengths are taken as metres
        return 1.0
    return scale if scale > 0 and scale < float("inf") else 1.0


def _elevation(model) -> Callable:
    """storey -> its elevation in metres (0 when the file gives none)."""
    scale = _unit_scale(model)
    return lambda storey: round(float(storey.Elevation or 0.0) * scale, 6)


class _StoreyOf:
    """The IfcBuildingStorey an element belongs to, or None: through its spatial container,
    the whole it is a part of (a roof's panes, a storey's spaces), the element an opening
    cuts, or the opening a window fills; memoized."""

    def __init__(self) -> None:
        self.memo: dict[int, object] = {}

    def __call__(self, element, depth: int = 0):
        key = element.id()
        if key in self.memo:
            return self.memo[key]
        found = None
        if element.is_a("IfcBuildingStorey"):
            found = element
        elif depth < 32:
            for parent in self._parents(element):
                found = self(parent, depth + 1)
                if found is not None:
                    break
        self.memo[key] = found
        return found

    @staticmethod
    def _parents(element):
        for rel in getattr(element, "ContainedInStructure", None) or ():
            yield rel.RelatingStructure
        for rel in getattr(element, "Decomposes", None) or ():
            yield rel.RelatingObject
        for rel in getattr(element, "VoidsElements", None) or ():
            yield rel.RelatingBuildingElement
        for rel in getattr(element, "FillsVoids", None) or ():
            yield rel.RelatingOpeningElement


def _short(error: BaseException) -> str:
    text = " ".join(str(error).split()) or type(error).__name__
    return text if len(text) <= 120 else text[:117] + "..."
