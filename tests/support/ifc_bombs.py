"""Small IFC files whose tessellation is huge, built with ifcopenshell's entity API.

Each builder returns the file's text (IFC4, metres): one IfcBuildingElementProxy whose body
holds the bomb. ``circles``: extrusions of circle profiles (a circle's segments grow with its
radius); ``shared_profile``: one fine polyline profile extruded by many solids;
``swept_disks``: swept disks along one path of many edges; ``boolean_chain``: a block cut by
``depth`` cylinders one after the other (each cut re-cuts the accumulated solid);
``boolean_doubling``: a boolean of a result with itself, ``depth`` times (2^depth operands).
"""

from __future__ import annotations


def _start():
    import ifcopenshell

    f = ifcopenshell.file(schema="IFC4")
    origin = f.createIfcCartesianPoint((0.0, 0.0, 0.0))
    z = f.createIfcDirection((0.0, 0.0, 1.0))
    x = f.createIfcDirection((1.0, 0.0, 0.0))
    axes = f.createIfcAxis2Placement3D(origin, z, x)
    context = f.createIfcGeometricRepresentationContext(None, "Model", 3, 1e-5, axes, None)
    units = f.createIfcUnitAssignment([f.createIfcSIUnit(None, "LENGTHUNIT", None, "METRE")])
    guid = "0YvctVUKr0kugbFTf53O9L"
    f.createIfcProject(guid, None, "P", None, None, None, None, [context], units)
    return f, {"axes": axes, "z": z, "x": x, "context": context}


def _finish(f, parts, items) -> str:
    import ifcopenshell.guid

    body = f.createIfcShapeRepresentation(parts["context"], "Body", "SweptSolid", items)
    shape = f.createIfcProductDefinitionShape(None, None, [body])
    placement = f.createIfcLocalPlacement(None, parts["axes"])
    f.createIfcBuildingElementProxy(
        ifcopenshell.guid.new(), None, "bomb", None, None, placement, shape, None, None
    )
    return f.to_string()


def _disc(f, radius: float):
    centre = f.createIfcAxis2Placement2D(f.createIfcCartesianPoint((0.0, 0.0)), None)
    return f.createIfcCircleProfileDef("AREA", None, centre, radius)


def circles(count: int, radius: float) -> str:
    """``count`` extrusions (1 m) of a circle profile of ``radius`` m each."""
    f, p = _start()
    items = [
        f.createIfcExtrudedAreaSolid(_disc(f, radius), p["axes"], p["z"], 1.0) for _ in range(count)
    ]
    return _finish(f, p, items)


def shared_profile(count: int, corners: int) -> str:
    """One closed polyline profile of ``corners`` corners, extruded by ``count`` solids."""
    import math

    f, p = _start()
    points = [
        f.createIfcCartesianPoint((math.cos(a) * 5.0, math.sin(a) * 5.0))
        for a in (2 * math.pi * k / corners for k in range(corners))
    ]
    line = f.createIfcPolyline([*points, points[0]])
    profile = f.createIfcArbitraryClosedProfileDef("AREA", None, line)
    items = [f.createIfcExtrudedAreaSolid(profile, p["axes"], p["z"], 1.0) for _ in range(count)]
    return _finish(f, p, items)


def swept_disks(count: int, corners: int, radius: float = 0.05) -> str:
    """``count`` swept disks of ``radius`` m along one zigzag path of ``corners`` corners."""
    f, p = _start()
    points = [f.createIfcCartesianPoint((k * 0.1, (k % 2) * 0.1, 0.0)) for k in range(corners)]
    path = f.createIfcPolyline(points)
    items = [f.createIfcSweptDiskSolid(path, radius, None, None, None) for _ in range(count)]
    return _finish(f, p, items)


def boolean_chain(depth: int) -> str:
    """A 10 m block cut by ``depth`` thin cylinders, each cut applied to the result so far."""
    f, p = _start()
    solid = f.createIfcBlock(p["axes"], 10.0, 10.0, 10.0)
    for k in range(depth):
        where = f.createIfcCartesianPoint(((k % 100) * 0.1, (k // 100) * 0.1, 0.0))
        axes = f.createIfcAxis2Placement3D(where, p["z"], p["x"])
        tool = f.createIfcExtrudedAreaSolid(_disc(f, 0.04), axes, p["z"], 20.0)
        solid = f.createIfcBooleanResult("DIFFERENCE", solid, tool)
    return _finish(f, p, [solid])


def boolean_doubling(depth: int) -> str:
    """A union of a result with itself, ``depth`` levels deep: 2^depth blocks as operands."""
    f, p = _start()
    solid = f.createIfcBlock(p["axes"], 1.0, 1.0, 1.0)
    for _ in range(depth):
        solid = f.createIfcBooleanResult("UNION", solid, solid)
    return _finish(f, p, [solid])
