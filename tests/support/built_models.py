"""Test models built here, of the kinds a new user brings: an architect's IFC house and
wall reliefs with a flat back.

``house_ifc(path)`` writes a two-storey IFC4 house the way BIM tools export one (walls
with window and door openings, floor slabs, a pitched roof, rooms as IfcSpace, a terrain
plot as the IfcSite's body with trees on it, furniture, a stair, an annotation), about
2.5 MB; ``relief_mesh()`` is a facade relief with a flat back, ``relief_file`` writes it
as STL or OBJ in the conventions a CAD or scanning tool uses. The builders need
ifcopenshell (house) and trimesh (reliefs); the tests import them behind importorskip.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: The house's footprint (x along the front, y into the plot), storey height, wall
#: thickness, m; the plot sticks out PLOT_FRONT in front of the house.
WIDTH, DEPTH, STOREY, WALL = 10.0, 8.0, 3.0, 0.3
PLOT = (18.0, 16.0, 1.0)
PLOT_FRONT = 3.0
RIDGE = 2.5  # roof ridge above the top of the walls, m

#: Element counts by class of the house (the tests check the loader's report against
#: these, which the builder makes, not the loader).
HOUSE_COUNTS: dict[str, int] = {}


def house_ifc(path: str | Path, *, detail: int = 56) -> Path:
    """Write the house to ``path`` (IFC4, mm units) and return the path.

    ``detail``: facets of the round furniture (the file's size grows with it; 56 gives
    about 2.5 MB). HOUSE_COUNTS is filled with the element counts by class.
    """
    import ifcopenshell
    import ifcopenshell.api as api

    run = api.run
    model = ifcopenshell.file(schema="IFC4")
    project = run("root.create_entity", model, ifc_class="IfcProject", name="House")
    run("unit.assign_unit", model)
    context = run("context.add_context", model, context_type="Model")
    body = run(
        "context.add_context",
        model,
        context_type="Model",
        context_identifier="Body",
        target_view="MODEL_VIEW",
        parent=context,
    )
    counts: dict[str, int] = {}

    def element(ifc_class: str, name: str, matrix=None, container=None, **kw):
        product = run("root.create_entity", model, ifc_class=ifc_class, name=name, **kw)
        run("geometry.edit_object_placement", model, product=product, matrix=matrix)
        if container is not None:
            run("spatial.assign_container", model, relating_structure=container, products=[product])
        counts[ifc_class] = counts.get(ifc_class, 0) + 1
        return product

    def shape(product, representation):
        run("geometry.assign_representation", model, product=product, representation=representation)

    def mesh(product, vertices, faces):
        rep = run(
            "geometry.add_mesh_representation",
            model,
            context=body,
            vertices=[[tuple(map(float, v)) for v in vertices]],
            faces=[[list(map(int, f)) for f in faces]],
        )
        shape(product, rep)

    site = element("IfcSite", "Plot")
    run("aggregate.assign_object", model, relating_object=project, products=[site])
    # the terrain: a plate under the house, sticking out PLOT_FRONT in front of it
    x0, y0 = (WIDTH - PLOT[0]) / 2, -PLOT_FRONT
    v, f = _box((x0, y0, -PLOT[2]), (x0 + PLOT[0], y0 + PLOT[1], 0.0))
    mesh(site, v, f)
    building = run("root.create_entity", model, ifc_class="IfcBuilding", name="House")
    run("aggregate.assign_object", model, relating_object=site, products=[building])
    for k, (tx, ty) in enumerate([(-3.0, 2.0), (13.0, 1.0), (-2.5, 10.0), (12.5, 11.0)]):
        tree = element("IfcGeographicElement", f"Tree {k}", _at(tx, ty, 0.0), site)
        mesh(tree, *_tree(detail))
    storeys = []
    for level in range(2):
        storey = run(
            "root.create_entity", model, ifc_class="IfcBuildingStorey", name=f"Level {level}"
        )
        storey.Elevation = level * STOREY * 1000.0
        run("aggregate.assign_object", model, relating_object=building, products=[storey])
        storeys.append(storey)
        counts["IfcBuildingStorey"] = counts.get("IfcBuildingStorey", 0) + 1
    for level, storey in enumerate(storeys):
        z = level * STOREY
        slab = element("IfcSlab", f"Floor {level}", _at(0.0, 0.0, z - 0.2), storey)
        shape(
            slab,
            run(
                "geometry.add_slab_representation",
                model,
                context=body,
                depth=0.2,
                polyline=[(0.0, 0.0), (WIDTH, 0.0), (WIDTH, DEPTH), (0.0, DEPTH)],
            ),
        )
        _storey_walls(model, run, body, element, shape, storey, level, z)
        _rooms(element, mesh, storey, level, z, detail)
    # the ceiling slab of the upper storey, and the pitched roof over it
    top = 2 * STOREY
    ceiling = element("IfcSlab", "Ceiling", _at(0.0, 0.0, top - 0.2), storeys[1])
    shape(
        ceiling,
        run(
            "geometry.add_slab_representation",
            model,
            context=body,
            depth=0.2,
            polyline=[(0.0, 0.0), (WIDTH, 0.0), (WIDTH, DEPTH), (0.0, DEPTH)],
        ),
    )
    roof = element("IfcRoof", "Roof", _at(0.0, 0.0, 0.0), storeys[1])
    for side in (0, 1):
        pane = element("IfcSlab", f"Roof {side}", _at(0.0, 0.0, 0.0), storeys[1])
        pane.PredefinedType = "ROOF"
        mesh(pane, *_roof_pane(side, top))
        run("aggregate.assign_object", model, relating_object=roof, products=[pane])
    for gable in (0, 1):
        wall = element("IfcWall", f"Gable {gable}", _at(0.0, 0.0, 0.0), storeys[1])
        mesh(wall, *_gable(gable, top))
    stair = element("IfcStair", "Stair", _at(WIDTH - 1.3, 2.0, 0.0), storeys[0])
    mesh(stair, *_stair())
    note = element("IfcAnnotation", "North arrow", _at(-2.0, -2.0, 0.0), site)
    mesh(note, *_box((0.0, 0.0, 0.0), (1.0, 1.0, 0.01)))
    model.write(str(path))
    HOUSE_COUNTS.clear()
    HOUSE_COUNTS.update(counts)
    return Path(path)


def _storey_walls(model, run, body, element, shape, storey, level, z) -> None:
    """The outer walls of one storey (with windows, and the front door below), two inner
    walls; every opening an IfcOpeningElement filled by its window or door."""
    sides = [  # (name, origin x, y, angle about z, length, openings as (offset, width))
        ("front", 0.0, 0.0, 0.0, WIDTH, [(1.0, 1.2), (4.2, 1.6), (7.6, 1.2)]),
        ("right", WIDTH, 0.0, 90.0, DEPTH, [(2.0, 1.2), (5.0, 1.2)]),
        ("back", WIDTH, DEPTH, 180.0, WIDTH, [(1.0, 1.2), (3.5, 1.2), (6.0, 1.2), (8.0, 1.0)]),
        ("left", 0.0, DEPTH, 270.0, DEPTH, [(2.0, 1.2), (5.0, 1.2)]),
    ]
    for name, ox, oy, angle, length, holes in sides:
        wall = element("IfcWall", f"{name} {level}", _at(ox, oy, z, angle), storey)
        shape(
            wall,
            run(
                "geometry.add_wall_representation",
                model,
                context=body,
                length=length,
                height=STOREY - 0.2,
                thickness=WALL,
            ),
        )
        for k, (offset, width) in enumerate(holes):
            door = name == "front" and level == 0 and k == 1
            sill, height = (0.0, 2.1) if door else (0.9, 1.3)
            hole = element(
                "IfcOpeningElement", f"{name} {level} hole {k}", _at(0, 0, 0, angle), None
            )
            run(
                "geometry.edit_object_placement",
                model,
                product=hole,
                matrix=_turned(ox, oy, z, angle, offset, -0.05, sill),
            )
            shape(
                hole,
                run(
                    "geometry.add_wall_representation",
                    model,
                    context=body,
                    length=width,
                    height=height,
                    thickness=WALL + 0.1,
                ),
            )
            run("feature.add_feature", model, feature=hole, element=wall)
            kind = "IfcDoor" if door else "IfcWindow"
            fill = element(
                kind, f"{name} {level} {kind[3:].lower()} {k}", None, storey, predefined_type=None
            )
            run(
                "geometry.edit_object_placement",
                model,
                product=fill,
                matrix=_turned(ox, oy, z, angle, offset, 0.1, sill),
            )
            if door:
                rep = run(
                    "geometry.add_door_representation",
                    model,
                    context=body,
                    overall_height=1000 * height,  # these two take the file's unit
                    overall_width=1000 * width,
                )
            else:
                rep = run(
                    "geometry.add_window_representation",
                    model,
                    context=body,
                    overall_height=1000 * height,  # these two take the file's unit
                    overall_width=1000 * width,
                )
            shape(fill, rep)
            run("feature.add_filling", model, opening=hole, element=fill)
    for k, (ox, oy, angle, length) in enumerate([(5.0, 0.3, 90.0, 4.0), (0.3, 4.0, 0.0, 4.7)]):
        wall = element("IfcWall", f"inner {level} {k}", _at(ox, oy, z, angle), storey)
        shape(
            wall,
            run(
                "geometry.add_wall_representation",
                model,
                context=body,
                length=length,
                height=STOREY - 0.2,
                thickness=0.12,
            ),
        )


def _rooms(element, mesh, storey, level, z, detail) -> None:
    """Four rooms (IfcSpace volumes, parts of the storey) per storey, each furnished."""
    import ifcopenshell.api as api

    rooms = [(0.3, 0.3, 5.0, 4.0), (5.0, 0.3, 9.7, 4.0), (0.3, 4.0, 5.0, 7.7), (5.0, 4.0, 9.7, 7.7)]
    for k, (ax, ay, bx, by) in enumerate(rooms):
        space = element("IfcSpace", f"Room {level}.{k}", _at(0.0, 0.0, z), None)
        api.run("aggregate.assign_object", space.file, relating_object=storey, products=[space])
        mesh(space, *_box((ax, ay, 0.0), (bx, by, STOREY - 0.2)))
        cx, cy = (ax + bx) / 2, (ay + by) / 2
        table = element("IfcFurniture", f"Table {level}.{k}", _at(cx, cy, z), storey)
        mesh(table, *_table(detail))
        for c in range(4):
            turn = 90.0 * c
            dx, dy = 0.8 * math.cos(math.radians(turn)), 0.8 * math.sin(math.radians(turn))
            chair = element(
                "IfcFurniture", f"Chair {level}.{k}.{c}", _at(cx + dx, cy + dy, z), storey
            )
            mesh(chair, *_chair(detail))
        shelf = element("IfcFurniture", f"Shelf {level}.{k}", _at(ax + 0.1, by - 0.5, z), storey)
        mesh(shelf, *_box((0.0, 0.0, 0.0), (1.2, 0.4, 2.0)))
        lamp = element("IfcFurniture", f"Lamp {level}.{k}", _at(bx - 0.5, ay + 0.5, z), storey)
        mesh(lamp, *_lamp(detail))


def _at(x: float, y: float, z: float, angle: float = 0.0) -> np.ndarray:
    """(4, 4) placement at (x, y, z) m, turned ``angle`` degrees about +z."""
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = [x, y, z]
    return m


def _turned(ox, oy, z, angle, along, across, up) -> np.ndarray:
    """The placement ``along`` a wall placed at (ox, oy, z, angle), ``across`` it, ``up``."""
    m = _at(ox, oy, z, angle)
    m[:3, 3] += m[:3, :3] @ np.array([along, across, up])
    return m


def _box(lower, upper) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8, 3) and faces (12, 3) of an axis-aligned box, outward normals."""
    (ax, ay, az), (bx, by, bz) = lower, upper
    v = np.array(
        [[x, y, zz] for zz in (az, bz) for y in (ay, by) for x in (ax, bx)], dtype=np.float64
    )
    f = np.array(
        [
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
            [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ]
    )  # fmt: skip
    return v, f


def _cylinder(radius, z0, z1, n, cx=0.0, cy=0.0, radius_top=None):
    """Vertices and faces of a closed (truncated) cone about the vertical at (cx, cy)."""
    top = radius if radius_top is None else radius_top
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = lambda r, z: np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t), np.full(n, z)])  # noqa: E731
    v = np.vstack([ring(radius, z0), ring(top, z1), [[cx, cy, z0], [cx, cy, z1]]])
    k = np.arange(n)
    k1 = (k + 1) % n
    sides = np.vstack([np.column_stack([k, k1, n + k]), np.column_stack([k1, n + k1, n + k])])
    bottom = np.column_stack([np.full(n, 2 * n), k1, k])
    cap = np.column_stack([np.full(n, 2 * n + 1), n + k, n + k1])
    return v, np.vstack([sides, bottom, cap])


def _join(*parts):
    vertices, faces, count = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + count)
        count += len(v)
    return np.vstack(vertices), np.vstack(faces)


def _table(n):
    legs = [_cylinder(0.03, 0.0, 0.72, n // 2, x, y) for x in (-0.5, 0.5) for y in (-0.3, 0.3)]
    return _join(_cylinder(0.6, 0.72, 0.76, 2 * n), *legs)


def _chair(n):
    legs = [_cylinder(0.02, 0.0, 0.45, n // 2, x, y) for x in (-0.2, 0.2) for y in (-0.2, 0.2)]
    return _join(
        _box((-0.22, -0.22, 0.45), (0.22, 0.22, 0.5)),
        _box((0.18, -0.22, 0.5), (0.22, 0.22, 0.95)),
        *legs,
    )


def _lamp(n):
    return _join(
        _cylinder(0.15, 0.0, 0.03, n),
        _cylinder(0.015, 0.03, 1.5, n // 2),
        _cylinder(0.25, 1.5, 1.75, 2 * n, radius_top=0.1),
    )


def _tree(n):
    return _join(_cylinder(0.15, 0.0, 2.0, n), _cylinder(1.5, 2.0, 6.0, 2 * n, radius_top=0.01))


def _roof_pane(side: int, top: float):
    """One pane of the pitched roof (ridge along x at y = DEPTH/2), 0.5 m overhang, 0.2 m."""
    half = DEPTH / 2 + 0.5
    eave_y = -0.5 if side == 0 else DEPTH + 0.5
    mid = DEPTH / 2
    eave_z = top - 0.5 * RIDGE / (DEPTH / 2)
    ridge_z = top + RIDGE
    corners = []
    for dz in (0.0, 0.2):
        corners += [
            (-0.5, eave_y, eave_z + dz),
            (WIDTH + 0.5, eave_y, eave_z + dz),
            (WIDTH + 0.5, mid, ridge_z + dz),
            (-0.5, mid, ridge_z + dz),
        ]
    del half
    v = np.array(corners)
    f = np.array(
        [[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 4, 1], [1, 4, 5],
         [1, 5, 2], [2, 5, 6], [2, 6, 3], [3, 6, 7], [3, 7, 0], [0, 7, 4]]
    )  # fmt: skip
    if side == 1:
        f = f[:, ::-1]
    return v, f


def _gable(end: int, top: float):
    """The triangular wall closing one end of the roof."""
    x0 = 0.0 if end == 0 else WIDTH - WALL
    v = []
    for x in (x0, x0 + WALL):
        v += [(x, 0.0, top), (x, DEPTH, top), (x, DEPTH / 2, top + RIDGE)]
    f = np.array(
        [[0, 2, 1], [3, 4, 5], [0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5]]
    )
    return np.array(v), f


def _stair():
    parts = [_box((0.0, 0.25 * k, 0.0), (1.0, 0.25 * (k + 1), 0.18 * (k + 1))) for k in range(16)]
    return _join(*parts)


def relief_mesh(width: float = 1200.0, height: float = 800.0, base: float = 20.0, seed: int = 0):
    """A facade relief in mm: a slab ``base`` thick with a flat back at y = 0, and on its
    front (+y) pilasters, a cornice, window recesses and rosettes, the way a facade study
    or a carved panel is modelled (x across, z up, y out of the wall)."""
    import trimesh

    rng = np.random.default_rng(seed)
    parts = [trimesh.creation.box(bounds=[[0, 0, 0], [width, base, height]])]
    for k in range(5):  # pilasters
        x = width * (0.1 + 0.2 * k)
        parts.append(trimesh.creation.box(bounds=[[x - 25, base, 0], [x + 25, base + 45, height]]))
    parts.append(  # the cornice
        trimesh.creation.box(bounds=[[0, base, height - 60], [width, base + 70, height - 20]])
    )
    for k in range(4):  # window frames, standing out, with a sill
        x = width * (0.2 + 0.2 * k)
        for z0 in (0.2 * height, 0.55 * height):
            parts.append(
                trimesh.creation.box(bounds=[[x - 70, base, z0], [x + 70, base + 25, z0 + 20]])
            )
    for k in range(6):  # rosettes
        sphere = trimesh.creation.icosphere(subdivisions=2, radius=30 + 10 * rng.random())
        sphere.apply_translation([width * (0.1 + 0.16 * k), base, 0.45 * height])
        sphere.vertices[:, 1] = np.maximum(sphere.vertices[:, 1], base)
        parts.append(sphere)
    return trimesh.util.concatenate(parts)


def relief_file(path: str | Path, mesh=None, *, up: str = "+z") -> Path:
    """Write a relief (default ``relief_mesh()``) to ``path`` (.stl or .obj). ``up``: the
    model's up axis in the file: "+z" (CAD's convention: x across, y out of the wall, z
    up) or "+y" (most OBJ exporters' and scans': x across, y up, z out of the wall; the
    flat back then lies on the XY plane)."""
    mesh = (relief_mesh() if mesh is None else mesh).copy()
    if up == "+y":  # (x, y, z) -> (-x, z, y), a half turn: up becomes +y, out of the wall +z
        v = mesh.vertices.copy()
        mesh.vertices = np.column_stack([-v[:, 0], v[:, 2], v[:, 1]])
    mesh.export(str(path))
    return Path(path)
