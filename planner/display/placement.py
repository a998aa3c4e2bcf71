"""Placing a model in the display frame: up axis, front side, fit, depth scale.

The display frame (docs/frames.md "The display frame"): Y out of the wall towards the
viewer, Z up, X = Y x Z along the rail; the wall is Y = 0, the rail Z = 0 and the
display hangs down to Z = -H. ``placement_transform`` returns the (4, 4) matrix
from model file coordinates to display millimetres; docs/frames.md has a picture.
``orientation`` says which model axes became up and front, and why (docs/frames.md
"Up and front"). The fit to the particle budget, which needs plans, is a stage of
its own (planner.display.fit); here it starts from the fit to width and height.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import shapely

from chainfold.planner import ranges
from chainfold.planner import tolerances as tol
from chainfold.planner.display.chain_memo import ChainMemo
from chainfold.planner.display.slicing import box_bounds
from chainfold.planner.errors import InputError
from chainfold.planner.files.formats import UP_STATED
from chainfold.planner.plan_model import DisplaySettings

__all__ = [
    "AXES",
    "FITS",
    "FRONTS",
    "FlatBack",
    "flat_back",
    "front_alternatives",
    "UPS",
    "Orientation",
    "Placement",
    "PlacementFrame",
    "orientation",
    "oriented_extent",
    "other_way",
    "placement_frame",
    "placement_transform",
    "size_fit",
    "transform_vertices",
]

#: Signed axis names and their unit vectors.
AXES = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}
#: Choices of ``Placement.up``: "auto" is the up axis the format states, else the one the
#: model stands on (docs/frames.md "Up and front").
UPS = ("auto", *AXES)
#: Choices of ``Placement.fit``: "budget" (largest size every chain's particles can
#: trace, planner.display.fit), "size" (fill width C*pitch or height H), "none" (mm as is).
FITS = ("budget", "size", "none")
#: Choices of ``Placement.front``: the model axis turned to face the viewer.
FRONTS = ("auto", *AXES)

# A signed sum of projected area above this fraction of the unsigned one marks an open
# surface facing that way (a facade sheet); below it the mesh counts as closed.
_OPEN_SURFACE_FACING = 0.1

# Faces looked at when choosing the front automatically (a sample of larger meshes).
_FRONT_SAMPLE = 100_000


@dataclass(frozen=True, eq=False)
class Placement:
    """How a model is placed in the display.

    Parameters
    ----------
    up : str
        The model axis that becomes display +Z: "auto" or one of "+x" ... "-z".
    front : str
        The model axis that faces the viewer (becomes display +Y); "auto" picks,
        among the axes across ``up``, the one with the largest projected area.
    fit : str
        "budget": the largest uniform scale at which every chain fits its N
        particles (planner.display.fit; ``placement_transform`` alone gives the
        size fit it starts from); "size": the largest that fits the display's
        width C*pitch and height H; "none": the model keeps its size in mm.
        The model is centred across the display and on half its height. True
        and False (older callers and files) mean "size" and "none".
    depth_scale : float
        Bas-relief compression of the depth (display Y), 0 < d <= 1.
    transform : (4, 4) float, optional
        Places the model (in mm) by exactly this matrix; up, front, fit and
        depth scale are then ignored.
    """

    up: str = "auto"
    front: str = "auto"
    fit: str = "budget"
    depth_scale: float = 1.0
    transform: np.ndarray | None = None

    def __post_init__(self) -> None:
        if isinstance(self.fit, bool | np.bool_):
            object.__setattr__(self, "fit", "size" if self.fit else "none")
        if self.fit not in FITS:
            raise InputError(f"unknown fit {self.fit!r}; choose one of {', '.join(FITS)}")
        if self.up not in UPS:
            raise InputError(f"unknown up axis {self.up!r}; choose one of {', '.join(UPS)}")
        if self.front not in FRONTS:
            raise InputError(f"unknown front {self.front!r}; choose one of {', '.join(FRONTS)}")
        ranges.DEPTH_SCALE.check(self.depth_scale)  # planner/ranges.py
        if self.transform is not None:
            object.__setattr__(self, "transform", ranges.check_affine(self.transform))


@dataclass(frozen=True)
class Orientation:
    """Which model axes point up and face the viewer, and why (for the summaries).

    up, front : axis names "+x" ... "-z"; up_from, front_from : a short reason.
    """

    up: str
    front: str
    up_from: str
    front_from: str

    def describe(self) -> str:
        """One line, e.g. "up +y (the flat base it stands on), front +z (...)"."""
        return f"up {self.up} ({self.up_from}), front {self.front} ({self.front_from})"


def orientation(mesh, placement: Placement) -> Orientation:
    """The up and front axes ``placement`` gives ``mesh`` (docs/frames.md "Up and front").

    Up: the user's choice; else the axis the file format states (glTF, 3MF, COLLADA,
    IFC); else the axis of the flattest base the model could stand on (a scan's cut
    neck, a bunny's feet), when it is clearly flatter than the format's usual axis.
    For a loaded model (immutable) the automatic choice is made once per model and
    choice: the app places the model again on every display change.
    """
    if _is_loaded(mesh) and "auto" in (placement.up, placement.front):
        key = (placement.up, placement.front)
        return _TURNS.get(mesh, key, lambda: _orientation(mesh, placement))
    return _orientation(mesh, placement)


#: The automatic orientations of the last loaded models (planner.display.chain_memo), each
#: held weakly: a model nothing else holds is freed.
_TURNS = ChainMemo(size=8, weak=True)


def _is_loaded(mesh) -> bool:
    """A LoadedMesh (as ``_model_of`` tells it), not a bare mesh or vertex array."""
    return getattr(mesh, "mesh", None) is not None and hasattr(mesh, "unit_scale")


def _orientation(mesh, placement: Placement) -> Orientation:
    vertices, unit_scale, default_up = _model_of(mesh)
    mm = vertices * unit_scale
    fmt = getattr(mesh, "format", None)
    back = flat_back(mm) if "auto" in (placement.up, placement.front) else None
    if placement.up != "auto":
        up_name, up_from = placement.up, "chosen"
    elif fmt is None:
        up_name, up_from = default_up, "a mesh in mm is taken +Z up"
    elif fmt in UP_STATED:
        up_name, up_from = default_up, f"as the {fmt.upper()} file states"
    else:
        up_name, up_from = _auto_up(mm, default_up, fmt, back)
    up = np.array(AXES[up_name])
    if placement.front == "auto" and back is not None and abs(AXES[back.side] @ up) < 0.5:
        front = -np.array(AXES[back.side])
        front_from = f"away from {back.describe()}"
    elif placement.front == "auto":
        front, front_from = _auto_front(mesh, mm, up)
    else:
        front, front_from = np.array(AXES[placement.front]), "chosen"
    if abs(front @ up) > 0.5:
        raise InputError(f"front {placement.front} must be across the up axis {up_name}")
    return Orientation(up_name, _axis_name(front), up_from, front_from)


@dataclass(frozen=True)
class PlacementFrame:
    """A model turned (up, front, depth scale) but not yet scaled or moved.

    rotation (4, 4) from file units to turned mm; lower, upper (3,) its bounding box.
    """

    rotation: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def matrix(
        self, placement: Placement, settings: DisplaySettings, relative_scale: float = 1.0
    ) -> np.ndarray:
        """(4, 4) file units -> display mm: scaled by the fit (times ``relative_scale``
        unless fit "none"), centred across the display and on half its height, its
        back on the wall."""
        lower, upper = self.lower, self.upper
        scale = 1.0
        if placement.fit != "none":
            scale = size_fit(upper - lower, settings)[0] * relative_scale
        centre_x = (lower[0] + upper[0]) / 2
        centre_z = (lower[2] + upper[2]) / 2
        place = np.eye(4)
        place[:3, :3] *= scale
        place[:3, 3] = [
            -scale * centre_x,
            -scale * lower[1],
            -settings.height / 2 - scale * centre_z,
        ]
        return place @ self.rotation

    def centre(self, matrix: np.ndarray) -> np.ndarray:
        """(3,) the centre of the placed bounding box, for the ``matrix`` of ``matrix``."""
        place = matrix @ np.linalg.inv(self.rotation)
        return transform_vertices(((self.lower + self.upper) / 2)[None], place)[0]

    def size_limit(self, settings: DisplaySettings) -> str:
        """ "width" or "height": the limit the fit to size meets."""
        return size_fit(self.upper - self.lower, settings)[1]


def placement_frame(mesh, placement: Placement) -> PlacementFrame:
    """The model turned by ``placement``'s up, front and depth scale (one pass over it)."""
    vertices, unit_scale, _ = _model_of(mesh)
    turn = orientation(mesh, placement)
    up, front = np.array(AXES[turn.up]), np.array(AXES[turn.front])
    rotation = np.eye(4)
    rotation[:3, :3] = np.vstack([np.cross(front, up), front, up])
    matrix = np.diag([1.0, placement.depth_scale, 1.0, 1.0]) @ rotation
    matrix = matrix @ np.diag([unit_scale, unit_scale, unit_scale, 1.0])
    turned = transform_vertices(vertices, matrix)
    return PlacementFrame(matrix, *box_bounds(turned))  # turned.min/max(axis=0), faster


def placement_transform(
    mesh, placement: Placement, settings: DisplaySettings, relative_scale: float = 1.0
) -> np.ndarray:
    """The (4, 4) matrix taking model file coordinates to display millimetres.

    ``mesh`` is a ``LoadedMesh`` (its unit scale and format's up axis are used),
    a ``trimesh.Trimesh`` or an (n, 3) vertex array (both taken as mm, +Z up).
    ``relative_scale`` multiplies the fit to width and height (fit "size" or
    "budget"; the budget search in planner.display.fit passes its scale here).

    Examples
    --------
    >>> box = np.array([[0.0, 0, 0], [10, 5, 20]])
    >>> m = placement_transform(box, Placement(fit=False), DisplaySettings(height=100.0))
    >>> transform_vertices(box, m).round(6).tolist()
    [[-5.0, 0.0, -60.0], [5.0, 5.0, -40.0]]
    """
    if placement.transform is not None:
        _, unit_scale, _ = _model_of(mesh)
        if unit_scale == 1.0:  # exactly the matrix given (a product would turn -0.0 to 0.0)
            return placement.transform.copy()
        return placement.transform @ np.diag([unit_scale, unit_scale, unit_scale, 1.0])
    return placement_frame(mesh, placement).matrix(placement, settings, relative_scale)


def oriented_extent(mesh, placement: Placement) -> np.ndarray:
    """(3,) float: the model's bounding box size in mm once turned (and depth-scaled)."""
    frame = placement_frame(mesh, placement)
    return frame.upper - frame.lower


def transform_vertices(vertices, matrix) -> np.ndarray:
    """Apply a (4, 4) affine matrix to (n, 3) float points.

    The identity gives the points themselves as a read-only view (a million-face
    model is not copied); a pure shift is added without a matrix product. An
    axis-aligned matrix (one nonzero per row and column of its 3 x 3 part: every
    automatic placement, scaled) is applied column by column: each coordinate is then
    one product and a shift, the very numbers of the matrix product (its other two
    terms are exact zeros; a coordinate that comes out 0 is summed as the product sums
    it, so even the sign of a zero agrees), without the BLAS call, whose threads cost
    more than the product on a busy machine, and a part of the points is placed exactly
    as the whole.
    """
    vertices = np.asanyarray(vertices, dtype=np.float64)
    matrix = np.asanyarray(matrix, dtype=np.float64)
    rotation, shift = matrix[:3, :3], matrix[:3, 3]
    if np.array_equal(rotation, np.eye(3)):
        if not shift.any():
            view = np.asarray(vertices).view()
            view.flags.writeable = False
            return view
        return np.asarray(vertices + shift)
    nonzero = rotation != 0
    if vertices.ndim == 2 and np.all(nonzero.sum(axis=0) == 1) and np.all(nonzero.sum(axis=1) == 1):
        source = np.argmax(nonzero, axis=1)  # the input axis of each output axis
        out = np.empty(np.shape(vertices), dtype=np.float64)
        for k in range(3):
            np.multiply(vertices[:, source[k]], rotation[k, source[k]], out=out[:, k])
            out[:, k] += shift[k]
            zero = np.flatnonzero(out[:, k] == 0)
            if len(zero):
                terms = vertices[zero] * rotation[k]
                out[zero, k] = (terms[:, 0] + terms[:, 1]) + terms[:, 2] + shift[k]
        return out
    out = np.asarray(vertices @ rotation.T)
    out += shift
    return out


def _model_of(mesh) -> tuple[np.ndarray, float, str]:
    """(vertices in file units, mm per unit, usual up axis) of any accepted model."""
    if _is_loaded(mesh):
        return (
            np.asarray(mesh.mesh.vertices, dtype=np.float64),
            float(mesh.unit_scale),
            mesh.default_up,
        )
    vertices = getattr(mesh, "vertices", mesh)
    vertices = np.asanyarray(vertices, dtype=np.float64)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) == 0:
        raise InputError(f"a model needs (n, 3) vertices, got shape {vertices.shape}")
    return vertices, 1.0, "+z"


def size_fit(extent: np.ndarray, settings: DisplaySettings) -> tuple[float, str]:
    """The largest uniform scale that fits extent (x, z) into width C*pitch and height H,
    and the limit that binds ("width" or "height")."""
    limits = []
    if extent[0] > 0:
        limits.append((settings.width / extent[0], "width"))
    if extent[2] > 0:
        limits.append((settings.height / extent[2], "height"))
    if not limits:
        raise InputError("the model has no extent across the display (it is a point or a line)")
    return min(limits)


@dataclass(frozen=True)
class FlatBack:
    """A model's flat back: ``side`` the axis name pointing out of it (towards the wall),
    ``flatness`` the share of that side's box its slab covers, ``depth`` the model's
    extent across it over its smaller other extent."""

    side: str
    flatness: float
    depth: float

    def describe(self) -> str:
        return (
            f"its flat back ({self.side} side, {self.flatness:.0%} flat; "
            f"{self.depth:.0%} as deep as it is wide or tall)"
        )


def flat_back(mm: np.ndarray) -> FlatBack | None:
    """The side a model hangs from on a wall, or None (docs/frames.md "Up and front").

    A facade or a relief is tall and shallow and its back is flat: one side whose slab
    (FLAT_BASE_SLAB of the depth) covers at least FLAT_BACK_MIN of that side's box,
    while the opposite side's covers less (a plain slab has no back and no front), and
    a depth across it of at most FLAT_BACK_DEPTH of the smaller other extent. Of
    several, the flattest.
    """
    span = np.ptp(mm, axis=0) if len(mm) else np.zeros(3)
    found = None
    for k in range(3):
        others = [span[i] for i in range(3) if i != k]
        if min(others) <= 0 or span[k] > tol.FLAT_BACK_DEPTH * min(others):
            continue
        axis = np.zeros(3)
        axis[k] = 1.0
        low, high = _base_flatness(mm, axis), _base_flatness(mm, -axis)
        for side, flat, opposite in (("-", low, high), ("+", high, low)):
            if flat >= tol.FLAT_BACK_MIN and opposite < tol.FLAT_BACK_MIN:
                candidate = FlatBack(f"{side}{'xyz'[k]}", flat, float(span[k] / min(others)))
                if found is None or flat > found.flatness:
                    found = candidate
    return found


def other_way(mesh, placement: Placement) -> tuple[Placement, str] | None:
    """The other reading of a model's flattest large face (docs/frames.md "Up and front"):
    stood on it when it hangs from it, else hung from it (up kept when it runs along the
    face, else the file's usual axis across it); the new placement and a few words; None
    for a model without one (no side FLAT_BACK_MIN flat). The app offers it as one click."""
    turn = orientation(mesh, placement)
    vertices, unit_scale, default_up = _model_of(mesh)
    mm = vertices * unit_scale
    sides = []
    for k in range(3):
        axis = np.zeros(3)
        axis[k] = 1.0
        for sign in (-1.0, 1.0):
            flat = _base_flatness(mm, -sign * axis)  # the side whose outward normal is sign*axis
            if flat >= tol.FLAT_BACK_MIN:
                sides.append((flat, _axis_name(sign * axis)))
    if not sides:
        return None
    _, side = max(sides)
    normal = np.array(AXES[side])
    inward = _axis_name(-normal)  # up when it stands on that face, front when it hangs
    if turn.front == inward:
        return replace(placement, up=inward, front="auto"), f"stood on its flat {side} side"
    front = inward
    if abs(normal @ np.array(AXES[turn.up])) < 0.5:
        up = turn.up
    else:  # it stands on that face: hang it up, keeping the file's usual up if it can
        across = [n for n in (default_up, "+z", "+y", "+x") if abs(AXES[n] @ normal) < 0.5]
        up = across[0]
    return replace(placement, up=up, front=front), f"hung from its flat {side} side"


def _auto_up(
    mm: np.ndarray, usual: str, fmt: str | None, back: FlatBack | None = None
) -> tuple[str, str]:
    """(axis, reason): +Y or +Z (the two conventions of files that state none), whichever
    the model stands on more flatly; the format's usual one unless the other is clearly
    flatter. A model with a flat back (``flat_back``) hangs from it: the usual axis
    stays when it runs along the back, else the other one (a relief exported lying on
    its back).

    The flatness of a candidate: the slab of vertices within FLAT_BASE_SLAB of the
    lowest one is the footprint; its convex hull's area over the model's cross-section
    box. Holes in a scan's base do not matter (the hull spans them).
    """
    other = "+z" if usual == "+y" else "+y"
    what = f"{fmt.upper()}'s usual" if fmt else "the usual"
    if back is not None:
        along = [
            name for name in (usual, other) if abs(AXES[name] @ np.array(AXES[back.side])) < 0.5
        ]
        if along and along[0] == usual:
            return usual, f"{what} up; it hangs from {back.describe()}"
        if along:
            return other, f"it hangs from {back.describe()}, which {what} {usual} would lay flat"
    flat = {name: _base_flatness(mm, np.array(AXES[name])) for name in (usual, other)}
    if flat[other] >= tol.FLAT_BASE_MIN and flat[other] > tol.FLAT_BASE_MARGIN * flat[usual]:
        return other, (
            f"it stands on a flat base that way ({flat[other]:.0%} of its footprint, "
            f"{flat[usual]:.0%} with {what} {usual})"
        )
    if flat[usual] >= tol.FLAT_BASE_MIN:
        return usual, f"{what} up; it stands on a flat base ({flat[usual]:.0%} of its footprint)"
    return usual, f"{what} up; no flatter base with {other}"


def _base_flatness(mm: np.ndarray, up: np.ndarray) -> float:
    """Area of the convex hull of the bottom slab along ``up`` over the cross-section box."""
    if len(mm) < 3:
        return 0.0
    height = _along(mm, up)
    span = float(np.ptp(height))
    across = [i for i in range(3) if up[i] == 0]
    box = float(np.prod(np.ptp(mm[:, across], axis=0)))
    if span <= 0 or box <= 0:
        return 0.0
    slab = mm[height <= height.min() + tol.FLAT_BASE_SLAB * span][:, across]
    if len(slab) < 3:
        return 0.0
    return float(shapely.MultiPoint(slab).convex_hull.area) / box


def _axis_name(vector: np.ndarray) -> str:
    """The name of a signed unit axis vector."""
    for name, axis in AXES.items():
        if np.allclose(vector, axis):
            return name
    raise ValueError(f"not an axis: {vector}")


def front_alternatives(mesh, placement: Placement, turn: Orientation) -> list[str]:
    """Other fronts as good as ``turn.front`` by their projected area (within
    FRONT_AREA_TIE of the largest, either way round), for a model with no clear front;
    none when the user chose the front. The budget fit tries them when the chosen front
    overflows even at its smallest scale (docs/frames.md "Fit")."""
    if placement.front != "auto" or placement.transform is not None:
        return []
    vertices, unit_scale, _ = _model_of(mesh)
    normals, areas, _ = _face_data(mesh, vertices * unit_scale)
    up = np.array(AXES[turn.up])
    names = [name for name in ("+y", "+x", "+z") if abs(AXES[name] @ up) < 0.5]
    projected = [float(np.abs(_along(normals, np.array(AXES[name]))) @ areas) for name in names]
    largest = max(projected, default=0.0)
    out = []
    for name, area in zip(names, projected, strict=True):
        if largest > 0 and area >= tol.FRONT_AREA_TIE * largest:
            out += [name, "-" + name[1:]]
    return [name for name in out if name != turn.front]


def _auto_front(mesh, mm: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, str]:
    """The axis across ``up`` with the largest projected area, its facing side, and why.

    An open surface (a facade sheet) faces the way most of its area faces; a
    closed one faces the side that sticks out further from its surface centroid
    (a bust's nose, a building's balconies).
    """
    normals, areas, centroids = _face_data(mesh, mm)
    candidates = [np.array(AXES[name]) for name in ("+y", "+x", "+z") if abs(AXES[name] @ up) < 0.5]
    projected = [float(np.abs(_along(normals, axis)) @ areas) for axis in candidates]
    unsigned = max(projected)
    largest = int(np.argmax(projected))
    axis, side = candidates[largest], "its largest side"
    ties = [k for k, area in enumerate(projected) if area >= tol.FRONT_AREA_TIE * unsigned]
    depths = {k: float(np.ptp(_along(mm, candidates[k]))) for k in ties}
    shallow = min(depths, key=depths.get)
    if depths[shallow] < tol.FRONT_AREA_TIE * depths[largest]:
        axis, side = candidates[shallow], "no clear front; the shallower way round"
    signed = float(_along(normals, axis) @ areas)
    if unsigned > 0 and abs(signed) > _OPEN_SURFACE_FACING * unsigned:
        return (axis if signed > 0 else -axis), f"{side}; the way its open surface faces"
    centre = float(_along(centroids, axis) @ areas / max(areas.sum(), 1e-300))
    heights = _along(mm, axis)
    facing = axis if heights.max() - centre >= centre - heights.min() else -axis
    return facing, f"{side}; the side that sticks out further"


def _along(points: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """(n,) float: ``points @ axis`` for a signed unit axis vector, as the column it picks
    (the very numbers: the other two terms of each dot product are exact zeros; a zero
    may differ in sign, which no use here tells apart); any other vector by the product.
    """
    nonzero = np.flatnonzero(axis)
    if len(nonzero) == 1 and abs(axis[nonzero[0]]) == 1:
        column = points[:, nonzero[0]]
        return column.copy() if axis[nonzero[0]] > 0 else -column
    return points @ axis


def _face_data(mesh, mm: np.ndarray):
    """Unit normals (m, 3), areas (m,) and centroids (m, 3) of (a sample of) the faces, mm.

    The front is a heuristic, so beyond ``_FRONT_SAMPLE`` faces every k-th face stands
    in for the mesh.
    """
    inner = getattr(mesh, "mesh", mesh)
    faces = getattr(inner, "faces", None)
    if faces is None or len(faces) == 0:
        return np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
    faces = np.asarray(faces)
    faces = faces[:: max(1, len(faces) // _FRONT_SAMPLE)]
    corners = mm[faces]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    doubled = np.linalg.norm(cross, axis=1)
    safe = np.where(doubled > 0, doubled, 1.0)
    return cross / safe[:, None], doubled / 2, corners.mean(axis=1)
