"""Project files: the whole design (planner.display.design.Design) as JSON.

{"format": "chainfold-project", "version": 1,
 "model": {"name", "sha256", "data_base64"?, "example"?,
           "ifc"?: {"include", "exclude", "storeys"} (an IFC model's chosen elements)} | null,
 "placement": {"up", "front", "fit": "budget" | "size" | "none" (older files: true = "size",
               false = "none"), "depth_scale"},
 "adjust": {"offset": [x, y, z] mm, "rotation_deg": [a, b, c], "scale"},
 "display": {"chains", "pitch", "edge_length", "particles_per_chain", "height",
             "standoff" (mm or null for l/2), "particle_mass_g"},
 "fill": "bridge" | "relief" | "solid",
 "edits": [{"type": "brush" | "drag" | "curve", ...}],
 "silhouette_mm"?: the depth of the model's silhouette relief, mm, or null (off; older
                   files have no key)}

The model is embedded (base64 of the original file) or referenced by a bundled
example's name. Reading checks everything and raises InputError naming the problem.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import json
from dataclasses import dataclass, field, replace

from chainfold.planner import ranges
from chainfold.planner.display.adjust import Adjust
from chainfold.planner.display.design import Design, Model
from chainfold.planner.display.edits import BrushStroke, CurveDrag, CurveOverride
from chainfold.planner.display.placement import Placement
from chainfold.planner.display.regions import FillMode
from chainfold.planner.errors import InputError
from chainfold.planner.files.ifc import IfcOptions
from chainfold.planner.files.isolated import run_isolated
from chainfold.planner.files.models import example_names, read_example, read_model
from chainfold.planner.files.plumbing import parse_json, read_json_as
from chainfold.planner.plan_model import DisplaySettings

__all__ = [
    "FORMAT",
    "ModelSource",
    "project_from_bytes",
    "project_from_dict",
    "project_parts",
    "project_to_bytes",
    "project_to_dict",
    "read_project",
]

FORMAT = "chainfold-project"
VERSION = 1


def _edit_to_dict(edit) -> dict:
    if isinstance(edit, BrushStroke):
        return {
            "type": "brush",
            "x": edit.x,
            "u": edit.u,
            "v": edit.v,
            "radius": edit.radius,
            "strength": edit.strength,
        }
    if isinstance(edit, CurveDrag):
        return {
            "type": "drag",
            "x": edit.x,
            "t": edit.t,
            "du": edit.du,
            "dv": edit.dv,
            "reach": edit.reach,
        }
    return {"type": "curve", "x": edit.x, "points": edit.points.tolist()}


def _edit_from_dict(d: dict, where: str):
    if not isinstance(d, dict):
        raise InputError(f"{where}: an edit is a JSON object")
    kind = d.get("type")
    fields = {
        "brush": ("x", "u", "v", "radius", "strength"),
        "drag": ("x", "t", "du", "dv", "reach"),
        "curve": ("x", "points"),
    }
    if kind not in fields:
        raise InputError(f"{where}: unknown edit type {kind!r}; choose brush, drag or curve")
    missing = [k for k in fields[kind] if k not in d]
    if missing:
        raise InputError(f"{where}: a {kind} edit needs {', '.join(missing)}")
    try:
        if kind == "brush":
            return BrushStroke(*(float(d[k]) for k in fields[kind]))
        if kind == "drag":
            return CurveDrag(*(float(d[k]) for k in fields[kind]))
        return CurveOverride(float(d["x"]), d["points"])
    except (TypeError, ValueError) as error:
        raise InputError(f"{where}: {error}") from None


def project_to_dict(design: Design, embed_model: bool = True) -> dict:
    s, p, a = design.settings, design.placement, design.adjust
    model = None
    if design.model is not None:
        model = {"name": design.model.name, "sha256": design.model.sha256}
        if design.model.name in example_names() and not embed_model:
            model["example"] = design.model.name
        else:
            model["data_base64"] = base64.b64encode(design.model.data).decode("ascii")
        if design.model.loaded.ifc is not None:
            model["ifc"] = design.model.loaded.ifc.options.to_dict()
    return {
        "format": FORMAT,
        "version": VERSION,
        "units": "mm",
        "model": model,
        "placement": {
            "up": p.up,
            "front": p.front,
            "fit": p.fit,
            "depth_scale": float(p.depth_scale),
        },
        "adjust": {
            "offset": list(a.offset),
            "rotation_deg": list(a.rotation_deg),
            "scale": a.scale,
        },
        "display": {
            "chains": s.chains,
            "pitch": s.pitch,
            "edge_length": s.edge_length,
            "particles_per_chain": s.particles_per_chain,
            "height": s.height,
            "standoff": s.standoff,
            "particle_mass_g": s.particle_mass_g,
        },
        "fill": str(design.fill),
        "edits": [_edit_to_dict(e) for e in design.edits],
        "silhouette_mm": design.silhouette,
    }


def project_to_bytes(design: Design, embed_model: bool = True) -> bytes:
    return json.dumps(project_to_dict(design, embed_model), indent=1).encode("utf-8")


@dataclass(frozen=True)
class ModelSource:
    """Where a project's model comes from, checked but not read: the embedded file's name,
    bytes and IFC choice, or a bundled example's name (plain data, so that a child process
    can hand it back: planner/files/isolated.py)."""

    name: str
    data: bytes | None = field(default=None, repr=False)
    ifc: IfcOptions | None = None
    example: str | None = None

    def read(self) -> Model:
        if self.data is not None:
            return read_model(self.data, self.name, ifc=self.ifc)
        return read_example(str(self.example))


def _model_source(d) -> ModelSource | None:
    if d is None:
        return None
    if not isinstance(d, dict) or "name" not in d:
        raise InputError("project: 'model' must be null or an object with a name")
    name = str(d["name"])
    if "data_base64" in d:
        try:
            data = base64.b64decode(d["data_base64"], validate=True)
        except (binascii.Error, TypeError, ValueError):
            raise InputError(f"project: the embedded model {name} is not valid base64") from None
        expected = d.get("sha256")
        if expected and hashlib.sha256(data).hexdigest() != expected:
            raise InputError(f"project: the embedded model {name} does not match its sha256")
        return ModelSource(name, data=data, ifc=IfcOptions.from_dict(d.get("ifc")))
    if "example" in d:
        return ModelSource(name, example=str(d["example"]))
    raise InputError(
        f"project: the model {name} is neither embedded nor a bundled example; "
        "save the project with 'Embed model in project'"
    )


def project_from_dict(data) -> Design:
    """The design of a parsed project, its model read (in a child process of its own)."""
    design, source = project_parts(data)
    return _with_model(design, source)


def _with_model(design: Design, source: ModelSource | None) -> Design:
    return design if source is None else replace(design, model=source.read())


def project_parts(data) -> tuple[Design, ModelSource | None]:
    """The design of a parsed project without its model, and where the model comes from:
    everything checked, nothing read (what the project reader's child hands back)."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"not a chainfold project (its 'format' must be {FORMAT!r})")
    if data.get("version") != VERSION:
        raise InputError(f"project version {data.get('version')!r} is not supported (only 1)")
    try:
        placement = Placement(**data.get("placement", {}))
        adjust = Adjust(**data.get("adjust", {}))
        settings = DisplaySettings(**data.get("display", {}))
    except TypeError as error:
        raise InputError(f"project: {error}") from None
    fill = FillMode.parse(data.get("fill", "bridge")).value
    edits_data = data.get("edits", [])
    if not isinstance(edits_data, list):
        raise InputError("project: 'edits' must be a list")
    edits = tuple(_edit_from_dict(e, f"project edit {k}") for k, e in enumerate(edits_data))
    source = _model_source(data.get("model"))
    design = Design(
        model=None,
        placement=placement,
        adjust=adjust,
        settings=settings,
        fill=fill,
        edits=edits,
        silhouette=_silhouette(data.get("silhouette_mm"), settings),
    )
    return design, source


def _silhouette(value, settings: DisplaySettings) -> float | None:
    """The silhouette depth of a project (mm; null or absent: off), in its range."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"project: 'silhouette_mm' must be null or a number, got {value!r}")
    limit = ranges.silhouette_depth(settings.particles_per_chain, settings.edge_length)
    try:
        return limit.check(value)
    except InputError as error:
        raise InputError(f"project: {error}") from None


def project_from_bytes(content: bytes) -> Design:
    """A project from uploaded bytes (bounded: docs/limits.md), parsed in a child process
    (planner/files/isolated.py: a server's event loop never parses a file), then its model
    read in the model reader's."""
    design, source = run_isolated(
        _parse_project, content, name="project file", reader="project reader"
    )
    return _with_model(design, source)


def read_project(path, check=None) -> Design:
    """A project file from disk, parsed in a child process as ``project_from_bytes``;
    InputError names the file and the first problem. ``check(data)``, if given, is called
    on the parsed JSON first (a caller's own refusal, e.g. of a plan given as a project);
    it runs in the child, so it must be a module-level function."""
    design, source = run_isolated(
        _read_project_file, str(path), check, name=str(path), reader="project reader"
    )
    return _with_model(design, source)


def _parse_project(content: bytes) -> tuple[Design, ModelSource | None]:
    """In the project reader's child: the parsed, checked project's parts."""
    return project_parts(parse_json(content, "project file"))


def _read_project_file(path: str, check) -> tuple[Design, ModelSource | None]:
    """In the project reader's child: the parts of the project in ``path``."""

    def parts(data):
        if check is not None:
            check(data)
        return project_parts(data)

    return read_json_as(path, "project file", parts)


def is_project(data) -> bool:
    """Whether a JSON value is a project file (its "format" says so)."""
    return isinstance(data, dict) and data.get("format") == FORMAT
