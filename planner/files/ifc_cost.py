"""What an IFC model's tessellation will cost, counted from its entity graph before the
geometry iterator starts (docs/limits.md "Model readers").

A small IFC file can describe an unbounded amount of geometry: a circle's segments grow with
its radius (OpenCascade and CGAL both tessellate a circle to a chord deviation, so a circle
of 1,000 km becomes some 100,000 segments), a profile or a
map is shared by any number of solids, a swept solid multiplies its path by its profile,
and a chain of boolean operations re-does the whole accumulated solid at every step. So
``tessellation_cost`` walks the representation items of the elements to be drawn, memoised
per entity (linear in the file; an explicit stack, so a chain 100,000 deep needs no
recursion) and returns:

- ``triangles``: the triangles the tessellation makes, estimated per kind of item (an
  extrusion of a profile of n segments makes 4 n, a swept disk 4 n m along m path
  segments, a boolean both operands; explicit geometry, which the file lists face by face
  and its size bounds: a triangulated face set its triangles, a polygonal one twice its
  points, a B-rep twice its faces);
- ``sweep_edges``: the edges of the paths swept solids follow (OpenCascade builds one pipe
  per edge, 6-10 ms each on a 2-core machine, whatever the triangles);
- ``boolean_triangles``: the operand triangles of every boolean operation (a boolean result
  and an element's openings), the work of the boolean kernel; a chain of k cuts re-cuts
  the accumulated solid every step, so it grows with k squared.

Each is checked against its limit in ``check_tessellation`` (limits.IFC_TRIANGLES,
IFC_SWEEP_EDGES, IFC_BOOLEAN_TRIANGLES). Counts are capped at ``CAP`` on the way (a
boolean of a result with itself, repeated, doubles at every level).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from chainfold.planner import limits

__all__ = [
    "ANGULAR_DEFLECTION",
    "LINEAR_DEFLECTION",
    "TessellationCost",
    "check_tessellation",
    "circle_segments",
    "placed_items",
    "tessellation_cost",
]

#: The geometry iterator's mesher settings (ifcopenshell's defaults, which planner/files/ifc.py
#: keeps): the largest chord deviation in metres and the largest angle per segment in radians.
LINEAR_DEFLECTION = 0.001
ANGULAR_DEFLECTION = 0.5

#: Counts are capped here on the way: far above every limit, small enough for any float.
CAP = 10**18

#: Triangles of an item of a kind not counted below (a box).
OTHER_ITEM = 12
#: Segments of a curve or profile of a kind not counted below.
OTHER_CURVE = 16


@dataclass(frozen=True)
class TessellationCost:
    """Estimated work of tessellating some IFC elements (the module doc)."""

    triangles: int = 0
    sweep_edges: int = 0
    boolean_triangles: int = 0


@dataclass(frozen=True)
class _Cost:
    """One entity's cost: a solid's triangles, sweep edges and boolean work; a curve's or
    profile's segments (its tessellation), edges (its pieces) and extent (m)."""

    triangles: int = 0
    sweep: int = 0
    boolean: int = 0
    segments: int = 0
    edges: int = 0
    extent: float = 0.0


_NONE = _Cost()


def circle_segments(radius_m: float) -> int:
    """Segments of a full circle of ``radius_m`` metres as OpenCascade meshes it: a chord
    deviation of at most half LINEAR_DEFLECTION and an angle of at most half
    ANGULAR_DEFLECTION per segment. CGAL, the other kernel of the iterator, meshes to the
    whole deflections, which gives fewer (1/sqrt 2 as many for a large circle); counting
    OpenCascade's bounds both. (Both checked against ifcopenshell's iterator: a radius of
    1,000 m gives 3,142 segments in OpenCascade, 2,222 in CGAL.)

    >>> circle_segments(0.01), circle_segments(0.5), circle_segments(1000.0), circle_segments(1e6)
    (26, 71, 3142, 99346)
    """
    deflection, angle = LINEAR_DEFLECTION / 2, ANGULAR_DEFLECTION / 2
    least = math.ceil(2 * math.pi / angle)
    r = abs(float(radius_m))
    if math.isnan(r) or r == math.inf:
        return CAP
    if r <= deflection / 2:
        return least
    # the angle a chord of sagitta d subtends: 2 acos(1 - d/r) = 4 asin(sqrt(d / 2r))
    half = 2 * math.asin(math.sqrt(min(deflection / (2 * r), 1.0)))
    return int(min(max(least, math.ceil(math.pi / half)), CAP))


def tessellation_cost(products, unit_scale: float = 1.0) -> TessellationCost:
    """The work of tessellating ``products`` (ifcopenshell entities with a Representation)
    and the openings cut from them; ``unit_scale``: metres per unit of the file's lengths."""
    walk = _Walk(unit_scale)
    triangles = sweep = boolean = 0
    for product in products:
        items = _body_items(product)
        own = walk.total(items)
        triangles, sweep, boolean = (
            triangles + own.triangles,
            sweep + own.sweep,
            boolean + own.boolean,
        )
        openings = [
            rel.RelatedOpeningElement for rel in getattr(product, "HasOpenings", None) or ()
        ]
        if openings:
            cut = walk.total([i for o in openings if o is not None for i in _body_items(o)])
            triangles += cut.triangles
            sweep += cut.sweep
            boolean += cut.boolean + own.triangles + cut.triangles
        triangles, sweep, boolean = min(triangles, CAP), min(sweep, CAP), min(boolean, CAP)
    return TessellationCost(triangles, sweep, boolean)


def check_tessellation(products, unit_scale: float, name: str) -> TessellationCost:
    """``tessellation_cost`` of ``products``, each figure against its limit (LimitError)."""
    cost = tessellation_cost(products, unit_scale)
    limits.IFC_TRIANGLES.check(_estimate(cost.triangles), name)
    limits.IFC_SWEEP_EDGES.check(cost.sweep_edges, name, verb="sweeps")
    limits.IFC_BOOLEAN_TRIANGLES.check(
        _estimate(cost.boolean_triangles), f"{name} (boolean operations)"
    )
    return cost


def _estimate(count: int) -> float:
    """A count as an estimate for Limit.check ("about N"; at the cap: "more")."""
    return math.inf if count >= CAP else float(count)


def placed_items(products) -> int:
    """Representation items the products place once every mapped item is expanded: a mapped
    item (IfcMappedItem) places its map's whole representation, whose items may be mapped
    items again, so ten maps of ten, eight deep, place 10^8 items from a file of kilobytes.
    Counted from the file's structure, memoised per map (linear in the file), before the
    geometry iterator tessellates anything."""
    per_map: dict[int, int] = {}

    def items_of(item, path: frozenset) -> int:
        if not item.is_a("IfcMappedItem"):
            return 1
        source = item.MappingSource
        key = source.id()
        if key in per_map:
            return per_map[key]
        if key in path:  # a map that maps itself places nothing more
            return 0
        rep = source.MappedRepresentation
        total = sum(items_of(i, path | {key}) for i in (rep.Items if rep is not None else ()))
        per_map[key] = total
        return total

    total = 0
    for product in products:
        shape = product.Representation
        for representation in shape.Representations if shape is not None else ():
            total += sum(items_of(i, frozenset()) for i in representation.Items or ())
    return total


def _body_items(product) -> list:
    """The items of a product's body: its "Body" representations (the iterator draws those),
    or every representation when it names none so."""
    shape = getattr(product, "Representation", None)
    representations = list(shape.Representations or ()) if shape is not None else []
    bodies = [r for r in representations if (r.RepresentationIdentifier or "") == "Body"]
    return [i for r in (bodies or representations) for i in (r.Items or ())]


def _entity(value) -> bool:
    return hasattr(value, "is_a") and hasattr(value, "id")


class _Walk:
    """Memoised, iterative costs of entities (one walk per file)."""

    def __init__(self, unit_scale: float) -> None:
        self.scale = float(unit_scale) if unit_scale and math.isfinite(unit_scale) else 1.0
        self.memo: dict[int, _Cost] = {}

    def total(self, items) -> _Cost:
        triangles = sweep = boolean = 0
        for item in items:
            if not _entity(item):
                continue
            cost = self.cost(item)
            triangles += cost.triangles
            sweep += cost.sweep
            boolean += cost.boolean
        return _Cost(min(triangles, CAP), min(sweep, CAP), min(boolean, CAP))

    def cost(self, root) -> _Cost:
        """The cost of ``root``: its children first (post-order on an explicit stack); an
        entity met again while its own cost is being found (a cycle) costs nothing."""
        memo, active = self.memo, set()
        stack = [(root, None)]
        while stack:
            entity, children = stack.pop()
            key = entity.id()
            if key in memo:
                continue
            if children is None:
                children = [c for c in _children(entity) if _entity(c)]
                active.add(key)
                stack.append((entity, children))
                stack.extend(
                    (c, None) for c in children if c.id() not in memo and c.id() not in active
                )
                continue
            active.discard(key)
            memo[key] = self._combine(entity, [memo.get(c.id(), _NONE) for c in children])
        return memo.get(root.id(), _NONE)

    # -- the rules ---------------------------------------------------------------------
    def _n(self, radius) -> int:
        """Segments of a full circle of ``radius`` file units."""
        try:
            return circle_segments(float(radius) * self.scale)
        except (TypeError, ValueError):
            return OTHER_CURVE

    def _combine(self, e, kids: list[_Cost]) -> _Cost:
        kind = e.is_a()
        segments = sum(k.segments for k in kids)
        extent = max((k.extent for k in kids), default=0.0)
        if kind in _SUMS:  # mapped items, CSG solids, B-rep shells of shells: their parts
            return _Cost(
                min(sum(k.triangles for k in kids), CAP),
                min(sum(k.sweep for k in kids), CAP),
                min(sum(k.boolean for k in kids), CAP),
            )
        if kind in ("IfcBooleanResult", "IfcBooleanClippingResult"):
            t = sum(k.triangles for k in kids)
            return _Cost(
                min(t, CAP),
                min(sum(k.sweep for k in kids), CAP),
                min(sum(k.boolean for k in kids) + t, CAP),
            )
        if kind.startswith("IfcExtrudedAreaSolid"):
            return _Cost(min(4 * segments, CAP))
        if kind.startswith("IfcRevolvedAreaSolid"):  # counted as a full turn
            location = getattr(getattr(e, "Axis", None), "Location", None)
            reach = extent + _distance(location) * self.scale
            return _Cost(min(2 * segments * circle_segments(reach), CAP))
        if kind.startswith("IfcSweptDiskSolid"):
            path = kids[0] if kids else _NONE
            around = self._n(e.Radius) * (2 if getattr(e, "InnerRadius", None) else 1)
            return _Cost(min(4 * max(path.segments, 1) * around, CAP), min(max(path.edges, 1), CAP))
        if kind in _SWEPT_AREAS:  # (swept area, directrix)
            area = kids[0].segments if kids else OTHER_CURVE
            path = kids[1] if len(kids) > 1 else _Cost(segments=1, edges=1)
            return _Cost(min(4 * max(path.segments, 1) * area, CAP), min(max(path.edges, 1), CAP))
        if kind in ("IfcClosedShell", "IfcOpenShell", "IfcConnectedFaceSet"):
            return _Cost(2 * len(e.CfsFaces or ()))  # explicit faces: quads, mostly
        if kind in ("IfcTriangulatedFaceSet", "IfcTriangulatedIrregularNetwork"):
            return _Cost(len(e.CoordIndex or ()))
        if kind == "IfcPolygonalFaceSet":  # a closed surface of V points has about 2 V faces
            points = e.Coordinates.CoordList if e.Coordinates is not None else ()
            return _Cost(2 * len(points))
        if kind in _HALF_SPACES:
            return _Cost(2 + 2 * segments)
        if kind in _PRIMITIVES:
            return _Cost(min(_PRIMITIVES[kind](self._n, e), CAP))
        if kind in ("IfcSurfaceOfLinearExtrusion", "IfcSurfaceOfRevolution"):
            return _Cost(min(2 * max(segments, 1) * (1 if "Linear" in kind else OTHER_CURVE), CAP))
        return self._curve_or_profile(e, kind, kids, segments, extent)

    def _curve_or_profile(self, e, kind: str, kids, segments: int, extent: float) -> _Cost:
        edges = sum(k.edges for k in kids)
        if kind == "IfcPolyline":
            points = e.Points or ()
            return _Cost(
                segments=len(points), edges=max(len(points) - 1, 1), extent=self._reach(points)
            )
        if kind == "IfcIndexedPolyCurve":
            coords = e.Points.CoordList if e.Points is not None else ()
            pieces = len(e.Segments) if getattr(e, "Segments", None) else max(len(coords) - 1, 1)
            reach = max((abs(float(c)) for p in coords for c in p), default=0.0) * self.scale
            return _Cost(segments=len(coords) + OTHER_CURVE * pieces, edges=pieces, extent=reach)
        if kind == "IfcCircle":
            return _Cost(segments=self._n(e.Radius), edges=1, extent=_radius(e.Radius) * self.scale)
        if kind == "IfcEllipse":
            r = max(_radius(e.SemiAxis1), _radius(e.SemiAxis2))
            return _Cost(segments=self._n(r), edges=1, extent=r * self.scale)
        if kind == "IfcLine":
            return _Cost(segments=1, edges=1)
        if kind in _CURVE_PARTS:  # trimmed, offset, composite curves and their segments
            return _Cost(segments=min(segments, CAP), edges=min(max(edges, 1), CAP), extent=extent)
        if kind.startswith("IfcBSplineCurve") or kind.startswith("IfcRationalBSplineCurve"):
            points = len(e.ControlPointsList or ())
            return _Cost(segments=min(OTHER_CURVE * points, CAP), edges=1)
        if kind in _PROFILE_PARTS:  # arbitrary, composite, derived profiles: their curves
            return _Cost(segments=min(segments, CAP), extent=extent)
        if kind in ("IfcArbitraryOpenProfileDef", "IfcCenterLineProfileDef"):
            return _Cost(segments=min(2 * segments, CAP), extent=extent)
        if kind == "IfcCircleProfileDef" or kind == "IfcCircleHollowProfileDef":
            n = self._n(e.Radius) * (2 if kind == "IfcCircleHollowProfileDef" else 1)
            return _Cost(segments=n, extent=_radius(e.Radius) * self.scale)
        if kind == "IfcEllipseProfileDef":
            r = max(_radius(e.SemiAxis1), _radius(e.SemiAxis2))
            return _Cost(segments=self._n(r), extent=r * self.scale)
        if e.is_a("IfcProfileDef"):  # rectangles, I, L, T, U, C, Z shapes: corners and fillets
            fillets = [
                self._n(getattr(e, a)) // 4
                for a in e.wrapped_data.get_attribute_names()
                if a.endswith("Radius") and isinstance(getattr(e, a, None), int | float)
            ]
            return _Cost(segments=min(OTHER_CURVE + sum(fillets), CAP))
        if e.is_a("IfcCurve"):
            return _Cost(segments=OTHER_CURVE, edges=1)
        return _Cost(OTHER_ITEM)

    def _reach(self, points) -> float:
        """The largest coordinate of some IfcCartesianPoints, in metres."""
        reach = 0.0
        for point in points:
            for c in getattr(point, "Coordinates", None) or ():
                reach = max(reach, abs(float(c)))
        return reach * self.scale


def _radius(value) -> float:
    try:
        return abs(float(value))
    except (TypeError, ValueError):
        return 0.0


def _distance(point) -> float:
    coordinates = getattr(point, "Coordinates", None) or ()
    try:
        return math.sqrt(sum(float(c) ** 2 for c in coordinates))
    except (TypeError, ValueError):
        return 0.0


def _children(e) -> list:
    """The entities ``e``'s cost is made of."""
    kind = e.is_a()
    attributes = _CHILDREN.get(kind)
    if attributes is None:
        for prefix, names in _CHILDREN_BY_PREFIX:
            if kind.startswith(prefix):
                attributes = names
                break
    if kind == "IfcMappedItem":
        source = e.MappingSource
        rep = source.MappedRepresentation if source is not None else None
        return list(rep.Items or ()) if rep is not None else []
    out = []
    for name in attributes or ():
        value = getattr(e, name, None)
        if isinstance(value, tuple | list):
            out.extend(value)
        elif value is not None:
            out.append(value)
    if kind in ("IfcCompositeCurve", "IfcCompositeCurveOnSurface", "IfcGradientCurve"):
        out = [getattr(s, "ParentCurve", s) for s in out]
    if kind in ("IfcArbitraryProfileDefWithVoids",):
        out = [e.OuterCurve, *(e.InnerCurves or ())]
    return out


#: Child attributes per class (exact names; prefixes below for the subtypes).
_CHILDREN = {
    "IfcBooleanResult": ("FirstOperand", "SecondOperand"),
    "IfcBooleanClippingResult": ("FirstOperand", "SecondOperand"),
    "IfcCsgSolid": ("TreeRootExpression",),
    "IfcFacetedBrep": ("Outer",),
    "IfcFacetedBrepWithVoids": ("Outer", "Voids"),
    "IfcAdvancedBrep": ("Outer",),
    "IfcAdvancedBrepWithVoids": ("Outer", "Voids"),
    "IfcShellBasedSurfaceModel": ("SbsmBoundary",),
    "IfcFaceBasedSurfaceModel": ("FbsmFaces",),
    "IfcPolygonalBoundedHalfSpace": ("PolygonalBoundary",),
    "IfcSurfaceCurveSweptAreaSolid": ("SweptArea", "Directrix"),
    "IfcFixedReferenceSweptAreaSolid": ("SweptArea", "Directrix"),
    "IfcDirectrixCurvedSweptAreaSolid": ("SweptArea", "Directrix"),
    "IfcDirectrixDerivedReferenceSweptAreaSolid": ("SweptArea", "Directrix"),
    "IfcSurfaceOfLinearExtrusion": ("SweptCurve",),
    "IfcSurfaceOfRevolution": ("SweptCurve",),
    "IfcTrimmedCurve": ("BasisCurve",),
    "IfcOffsetCurve2D": ("BasisCurve",),
    "IfcOffsetCurve3D": ("BasisCurve",),
    "IfcOffsetCurveByDistances": ("BasisCurve",),
    "IfcCompositeCurve": ("Segments",),
    "IfcCompositeCurveOnSurface": ("Segments",),
    "IfcGradientCurve": ("Segments",),
    "IfcCompositeCurveSegment": ("ParentCurve",),
    "IfcReparametrisedCompositeCurveSegment": ("ParentCurve",),
    "IfcArbitraryClosedProfileDef": ("OuterCurve",),
    "IfcArbitraryOpenProfileDef": ("Curve",),
    "IfcCenterLineProfileDef": ("Curve",),
    "IfcCompositeProfileDef": ("Profiles",),
    "IfcDerivedProfileDef": ("ParentProfile",),
    "IfcMirroredProfileDef": ("ParentProfile",),
}
_CHILDREN_BY_PREFIX = (
    ("IfcExtrudedAreaSolidTapered", ("SweptArea", "EndSweptArea")),
    ("IfcExtrudedAreaSolid", ("SweptArea",)),
    ("IfcRevolvedAreaSolid", ("SweptArea",)),
    ("IfcSweptDiskSolid", ("Directrix",)),
)
_SUMS = frozenset(
    {
        "IfcMappedItem",
        "IfcCsgSolid",
        "IfcFacetedBrep",
        "IfcFacetedBrepWithVoids",
        "IfcAdvancedBrep",
        "IfcAdvancedBrepWithVoids",
        "IfcShellBasedSurfaceModel",
        "IfcFaceBasedSurfaceModel",
    }
)
_SWEPT_AREAS = frozenset(
    {
        "IfcSurfaceCurveSweptAreaSolid",
        "IfcFixedReferenceSweptAreaSolid",
        "IfcDirectrixCurvedSweptAreaSolid",
        "IfcDirectrixDerivedReferenceSweptAreaSolid",
    }
)
_HALF_SPACES = frozenset({"IfcHalfSpaceSolid", "IfcBoxedHalfSpace", "IfcPolygonalBoundedHalfSpace"})
_CURVE_PARTS = frozenset(
    {
        "IfcTrimmedCurve",
        "IfcOffsetCurve2D",
        "IfcOffsetCurve3D",
        "IfcOffsetCurveByDistances",
        "IfcCompositeCurve",
        "IfcCompositeCurveOnSurface",
        "IfcGradientCurve",
        "IfcCompositeCurveSegment",
        "IfcReparametrisedCompositeCurveSegment",
    }
)
_PROFILE_PARTS = frozenset(
    {
        "IfcArbitraryClosedProfileDef",
        "IfcArbitraryProfileDefWithVoids",
        "IfcCompositeProfileDef",
        "IfcDerivedProfileDef",
        "IfcMirroredProfileDef",
    }
)
#: CSG primitives: triangles from their dimensions (n: a circle's segments from its radius).
_PRIMITIVES = {
    "IfcBlock": lambda n, e: 12,
    "IfcRectangularPyramid": lambda n, e: 6,
    "IfcRightCircularCylinder": lambda n, e: 4 * n(e.Radius),
    "IfcRightCircularCone": lambda n, e: 2 * n(e.BottomRadius),
    "IfcSphere": lambda n, e: n(e.Radius) ** 2,
}
