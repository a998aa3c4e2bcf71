"""Plan files (JSON): the DisplayPlan to and from the file's object, and reading and writing it
(docs/plan-file.md).

The plan's figures (its chains' fidelity, its fit, its relief: planner.plan_figures) are
typed on the plan and become JSON objects only here; the fit's keys are written among the
source's, the relief at the top level after the other keys.
"""

from __future__ import annotations

import dataclasses
import json
import re
from importlib import resources

import numpy as np

from chainfold.planner import limits
from chainfold.planner import tolerances as tol
from chainfold.planner.errors import InputError
from chainfold.planner.files.plumbing import read_json_as, write_output
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.plan_figures import (
    DECIMALS,
    FIT_KEYS,
    ChainFidelity,
    PlanFit,
    Relief,
    finite_number,
)
from chainfold.planner.plan_model import (
    FOLDS,
    ROLES,
    STATUSES,
    ChainPlan,
    DisplayPlan,
    DisplaySettings,
    MotorRun,
    SourceInfo,
)

__all__ = [
    "PLAN_FORMAT",
    "PLAN_VERSION",
    "dumps_plan",
    "plan_from_dict",
    "plan_to_dict",
    "read_plan",
    "read_plan_schema",
    "write_plan",
]

PLAN_FORMAT = "chainfold-plan"
PLAN_VERSION = 1


def plan_to_dict(plan: DisplayPlan) -> dict:
    """The plan file's JSON object (docs/plan-file.md)."""
    out: dict = {
        "format": PLAN_FORMAT,
        "version": PLAN_VERSION,
        "units": "mm",
        "edge_length": plan.edge_length,
    }
    if plan.display is not None:
        d = plan.display
        out["display"] = {
            "chains": d.chains,
            "pitch": d.pitch,
            "particles_per_chain": d.particles_per_chain,
            "height": d.height,
            "standoff": d.bracket_standoff,
            "particle_mass_g": d.particle_mass_g,
        }
    if plan.source is not None:
        out["source"] = {
            **plan.source.extra,
            **(plan.fit.as_dict() if plan.fit is not None else {}),
            "name": plan.source.name,
            "sha256": plan.source.sha256,
            "transform": np.asarray(plan.source.transform, dtype=float).tolist(),
        }
    out["chains"] = [_chain_to_dict(c) for c in plan.chains]
    if plan.schedule is not None:
        out["schedule"] = {
            "runs": [{"particles": [list(p) for p in run.particles]} for run in plan.schedule]
        }
    for key, value in plan.extra.items():
        out.setdefault(key, value)
    if plan.relief is not None:
        out["relief"] = plan.relief.as_dict()
    return out


def _chain_to_dict(chain: ChainPlan) -> dict:
    out = {
        "index": chain.index,
        "x": chain.x,
        "status": chain.status,
        "curve": _round(chain.curve),
        "particles": [
            {"fold": f, "role": r, "vertices": v}
            for f, r, v in zip(chain.folds, chain.roles, _round_each(chain.vertices), strict=True)
        ],
        "error_mm": round(float(chain.error_mm), DECIMALS),
        "warnings": list(chain.warnings),
    }
    if chain.follows != "section":
        out["follows"] = chain.follows
    if chain.fidelity is not None:
        out["fidelity"] = chain.fidelity.as_dict()
    return out


def _round(array) -> list:
    return (np.round(np.asarray(array, dtype=np.float64), DECIMALS) + 0.0).tolist()


def _round_each(arrays) -> list[list]:
    """``[_round(a) for a in arrays]`` for (k_i, 2) arrays, rounded in one numpy call."""
    if not arrays:
        return []
    sizes = [len(a) for a in arrays]
    points = _round(np.concatenate(arrays, axis=0).reshape(-1, 2))
    ends = np.cumsum(sizes).tolist()
    return [points[end - size : end] for size, end in zip(sizes, ends, strict=True)]


def plan_from_dict(data, notes: list[str] | None = None) -> DisplayPlan:
    """A DisplayPlan from a plan file's JSON object; InputError names the first bad key.

    A chain written before spares hung plumb (its straight particles continuing the
    last rung rigidly, docs/plan-file.md "Older files") gets its spare vertices
    re-derived, and a line saying so is appended to ``notes`` (if given).
    """
    where = "plan"
    _expect(isinstance(data, dict), where, "must be a JSON object")
    _expect(data.get("format") == PLAN_FORMAT, "format", f"must be {PLAN_FORMAT!r}")
    _expect(data.get("version") == PLAN_VERSION, "version", f"must be {PLAN_VERSION}")
    _expect(data.get("units", "mm") == "mm", "units", "must be 'mm'")
    edge = _number(data.get("edge_length"), "edge_length", positive=True)
    display = _display_from_dict(data["display"], edge) if "display" in data else None
    source = _source_from_dict(data["source"]) if "source" in data else None
    fit = PlanFit.from_dict(data["source"]) if source is not None else None
    chains_raw = data.get("chains")
    _expect(isinstance(chains_raw, list), "chains", "must be a list")
    _check_size(chains_raw)
    chains = tuple(_chain_from_dict(c, f"chains[{n}]") for n, c in enumerate(chains_raw))
    chains = _plumb_spares(chains, edge, notes)
    schedule = _schedule_from_dict(data["schedule"]) if "schedule" in data else None
    # (a "relief" that is not well formed is dropped: its readers measure it again)
    known = {"format", "version", "units", "edge_length", "display", "source", "chains"}
    known |= {"schedule", "relief"}
    extra = {k: v for k, v in data.items() if k not in known}
    return DisplayPlan(
        edge_length=edge,
        chains=chains,
        display=display,
        source=source,
        schedule=schedule,
        extra=extra,
        fit=fit,
        relief=Relief.from_dict(data.get("relief"), edge),
    )


def _check_size(chains_raw: list) -> None:
    """Refuse a plan with more chains or particles than the limits (docs/limits.md)."""
    limits.CHAINS.check(len(chains_raw), "the plan")
    total = sum(
        len(c["particles"])
        for c in chains_raw
        if isinstance(c, dict) and isinstance(c.get("particles"), list)
    )
    limits.DISPLAY_PARTICLES.check(total, "the plan's chains")


def _display_from_dict(d, edge: float) -> DisplaySettings:
    _expect(isinstance(d, dict), "display", "must be a JSON object")
    try:
        return DisplaySettings(
            chains=_integer(d.get("chains"), "display.chains"),
            pitch=_number(d.get("pitch"), "display.pitch", positive=True),
            edge_length=edge,
            particles_per_chain=_integer(
                d.get("particles_per_chain"), "display.particles_per_chain"
            ),
            height=_number(d.get("height"), "display.height", positive=True),
            standoff=_number(d.get("standoff", edge / 2), "display.standoff"),
            particle_mass_g=_number(
                d.get("particle_mass_g", 4.5), "display.particle_mass_g", positive=True
            ),
        )
    except InputError as error:
        raise InputError(f"display: {error}") from None


def _source_from_dict(d) -> SourceInfo:
    _expect(isinstance(d, dict), "source", "must be a JSON object")
    transform = np.asarray(d.get("transform", np.eye(4).tolist()), dtype=object)
    try:
        transform = np.array(transform.tolist(), dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("source.transform must be a 4x4 array of numbers") from None
    _expect(transform.shape == (4, 4), "source.transform", "must be a 4x4 array of numbers")
    _expect(bool(np.isfinite(transform).all()), "source.transform", "must be finite")
    kept = ("name", "sha256", "transform", *FIT_KEYS)  # the fit: the plan's ``fit``
    extra = {k: v for k, v in d.items() if k not in kept}
    return SourceInfo(
        name=str(d.get("name", "")),
        sha256=str(d.get("sha256", "")),
        transform=transform,
        extra=extra,
    )


def _chain_from_dict(c, where: str) -> ChainPlan:
    _expect(isinstance(c, dict), where, "must be a JSON object")
    status = c.get("status")
    _expect(status in STATUSES, f"{where}.status", f"must be one of {', '.join(STATUSES)}")
    curve = _points(c.get("curve"), f"{where}.curve")
    particles = c.get("particles")
    _expect(isinstance(particles, list), f"{where}.particles", "must be a list")
    folds, roles, vertices = _plain_particles(particles, where) or ([], [], [])
    for k, p in enumerate(particles if not folds else ()):
        pw = f"{where}.particles[{k}]"
        _expect(isinstance(p, dict), pw, "must be a JSON object")
        fold, role = p.get("fold"), p.get("role")
        _expect(fold in FOLDS, f"{pw}.fold", "must be 'L', 'R' or 'S'")
        _expect(role in ROLES, f"{pw}.role", f"must be one of {', '.join(ROLES)}")
        verts = _points(p.get("vertices"), f"{pw}.vertices")
        count = 4 if fold == "S" else 3
        _expect(len(verts) == count, f"{pw}.vertices", f"must hold {count} points for '{fold}'")
        folds.append(fold)
        roles.append(role)
        vertices.append(verts)
    warnings = c.get("warnings", [])
    _expect(
        isinstance(warnings, list) and all(isinstance(w, str) for w in warnings),
        f"{where}.warnings",
        "must be a list of strings",
    )
    return ChainPlan(
        index=_integer(c.get("index"), f"{where}.index", minimum=0),
        x=_number(c.get("x"), f"{where}.x"),
        status=status,
        curve=curve,
        folds=tuple(folds),
        roles=tuple(roles),
        vertices=tuple(vertices),
        error_mm=_number(c.get("error_mm", 0.0), f"{where}.error_mm"),
        warnings=tuple(warnings),
        curve_particles=sum(1 for r in roles if r == "curve"),
        fidelity=ChainFidelity.from_dict(c.get("fidelity"), f"{where}.fidelity"),
        follows=_follows(c.get("follows", "section"), f"{where}.follows"),
    )


def _plain_particles(particles: list, where: str):
    """(folds, roles, vertices) of a chain whose particles are all well formed, read in one
    numpy pass; None when any is not (the caller then reads them one by one and names the
    first bad one)."""
    if not particles or not all(isinstance(p, dict) for p in particles):
        return None
    folds = [p.get("fold") for p in particles]
    roles = [p.get("role") for p in particles]
    raw = [p.get("vertices") for p in particles]
    if not all(type(f) is str and f in FOLDS for f in folds):
        return None
    if not all(type(r) is str and r in ROLES for r in roles):
        return None
    if not all(isinstance(v, list) for v in raw):
        return None
    counts = np.fromiter(map(len, raw), dtype=np.int64, count=len(raw))
    if not np.array_equal(counts, np.where(np.array(folds) == "S", 4, 3)):
        return None
    try:
        points = _points([point for v in raw for point in v], f"{where}.particles")
    except InputError:
        return None
    return folds, roles, np.split(points, np.cumsum(counts)[:-1])


def _follows(value, where: str) -> str:
    _expect(value in ("section", "seen_region"), where, "must be 'section' or 'seen_region'")
    return str(value)


def _plumb_spares(chains, edge: float, notes: list[str] | None) -> tuple[ChainPlan, ...]:
    """Chains whose spares follow the old rigid rule, with their spares hanging plumb."""
    out, old = [], []
    for position, chain in enumerate(chains):
        spares = [k for k, f in enumerate(chain.folds) if f == "S"]
        if not spares or not _rigid_not_plumb(chain, spares, edge):
            out.append(chain)
            continue
        first = spares[0]
        rung = np.asarray(chain.vertices[first][:2], dtype=np.float64)
        pose = forward(("S",) * len(spares), edge, rung.mean(axis=0), rung=rung)
        vertices = list(chain.vertices)
        for k, quad in zip(spares, pose.contract_vertices(), strict=True):
            vertices[k] = quad
        out.append(dataclasses.replace(chain, vertices=tuple(vertices)))
        old.append(position)
    if old and notes is not None:
        shown = ", ".join(str(j) for j in old[:8]) + (", ..." if len(old) > 8 else "")
        notes.append(
            f"the spare particles of {len(old)} chain(s) ({shown}) were written by an older "
            "chainfold as a rigid straight continuation; re-derived hanging plumb"
        )
    return tuple(out)


def _rigid_not_plumb(chain: ChainPlan, spares: list[int], edge: float) -> bool:
    """True when every spare square continues its entry rung straight (the old rule)
    and at least one of them is not plumb (the old rule and the new differ)."""
    quads = np.stack([np.asarray(chain.vertices[k], dtype=np.float64) for k in spares])
    a, b, b2, a2 = (quads[:, i] for i in range(4))
    r = a - b
    down = np.stack([r[:, 1], -r[:, 0]], axis=1)  # rot(-90 deg)(A - B), length l
    limit = tol.KINEMATICS_MATCH * edge
    rigid = np.abs(b2 - b - down).max() <= limit and np.abs(a2 - a - down).max() <= limit
    plumb = np.abs(down - (0.0, -edge)).max() <= limit
    return bool(rigid and not plumb)


def _schedule_from_dict(s) -> tuple[MotorRun, ...]:
    _expect(isinstance(s, dict) and isinstance(s.get("runs"), list), "schedule", "needs 'runs'")
    runs = []
    for n, run in enumerate(s["runs"]):
        where = f"schedule.runs[{n}].particles"
        pairs = run.get("particles") if isinstance(run, dict) else None
        _expect(isinstance(pairs, list), where, "must be a list of [chain, particle] pairs")
        out = []
        for pair in pairs:
            _expect(isinstance(pair, list) and len(pair) == 2, where, "must hold [chain, particle]")
            out.append((_integer(pair[0], where, minimum=0), _integer(pair[1], where, minimum=0)))
        runs.append(MotorRun(tuple(out)))
    return tuple(runs)


def _expect(ok: bool, where: str, what: str) -> None:
    if not ok:
        raise InputError(f"{where} {what}")


def _number(value, where: str, positive: bool = False) -> float:
    number = finite_number(value, where)
    if positive:
        _expect(number > 0, where, "must be positive")
    return number


def _integer(value, where: str, minimum: int = 1) -> int:
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= minimum
    _expect(ok, where, f"must be a whole number >= {minimum}")
    return int(value)


def _points(value, where: str) -> np.ndarray:
    try:
        pts = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{where} must be a list of [u, v] points") from None
    if pts.size == 0:
        return np.zeros((0, 2))
    _expect(pts.ndim == 2 and pts.shape[1] == 2, where, "must be a list of [u, v] points")
    _expect(bool(np.isfinite(pts).all()), where, "must hold finite numbers")
    if pts.size:
        limits.COORDINATE.check(float(np.abs(pts).max()), f"{where}: a coordinate", verb="is")
    return pts


def write_plan(plan: DisplayPlan, path=None) -> None:
    """Write the plan file to ``path`` (atomically), or to stdout when path is None or '-'."""
    write_output(path, dumps_plan(plan_to_dict(plan)))


def dumps_plan(data) -> str:
    """JSON text of a plan: nested objects indented, arrays of numbers on one line.

    Any JSON value is written. Arrays of numbers and the strings and numbers in
    objects go through the standard library's C encoder; a list of objects that
    all have the same keys, each holding a short plain string or a list of
    number arrays (the particles of a chain), is written with one encoder call
    for the whole list instead of one per value, which is most of a big plan.
    """
    out: list[str] = []
    _write(data, 0, out)
    out.append("\n")
    return "".join(out)


# The C encoder (used when there is no indent) with the plan file's separators.
_encode = json.JSONEncoder(ensure_ascii=False, separators=(", ", ": ")).encode
_encode_key = json.JSONEncoder().encode  # keys as json.dumps writes them
# The text of a JSON array of numbers has no other characters (NaN and Infinity included;
# "true", "false", "null" and strings each need one of the excluded letters or a quote).
_NUMBERS_ONLY = re.compile(r"[-+.0-9eE\[\], NaIinfty]*")
# A string the encoder writes unchanged between quotes (no escapes, no unicode).
_PLAIN = re.compile(r"[A-Za-z0-9_ .:/-]*")


def _write(value, depth: int, out: list[str]) -> None:
    """Append the text of ``value`` at nesting ``depth`` (one space of indent per level)."""
    if isinstance(value, dict) and value:
        inner = "\n" + " " * (depth + 1)
        out.append("{")
        for n, (key, item) in enumerate(value.items()):
            out.append(("," if n else "") + inner + _encode_key(key) + ": ")
            _write(item, depth + 1, out)
        out.append("\n" + " " * depth + "}")
        return
    if isinstance(value, list) and value:
        if _maybe_numeric(value):
            text = _encode(value)
            if _NUMBERS_ONLY.fullmatch(text):
                out.append(text)
                return
        inner = "\n" + " " * (depth + 1)
        records = _records_text(value, depth + 1)
        if records is not None:
            out.append("[" + inner + ("," + inner).join(records) + "\n" + " " * depth + "]")
            return
        out.append("[")
        for n, item in enumerate(value):
            out.append(("," if n else "") + inner)
            _write(item, depth + 1, out)
        out.append("\n" + " " * depth + "]")
        return
    out.append(_encode(value))


def _maybe_numeric(value: list) -> bool:
    """A cheap look at the first item: could this be an array of numbers?"""
    first = value[0]
    return isinstance(first, int | float | list) and not isinstance(first, bool)


def _records_text(items: list, depth: int) -> list[str] | None:
    """The text of each object of a list of like objects, or None when they are not so.

    Like objects have the same keys in the same order, and under each key either
    plain strings or non-empty lists of number arrays in every object.
    """
    first = items[0]
    if not isinstance(first, dict) or not first:
        return None
    keys = tuple(first)
    if not all(isinstance(item, dict) and tuple(item) == keys for item in items):
        return None
    columns = []
    for key in keys:
        column = [item[key] for item in items]
        text = _plain_strings(column)
        if text is None:
            text = _number_arrays(column)
        if text is None:
            return None
        columns.append(text)
    pad = "\n" + " " * (depth + 1)
    heads = [pad + _encode_key(key).replace("{", "{{").replace("}", "}}") + ": {}" for key in keys]
    template = "{{" + ",".join(heads) + "\n" + " " * depth + "}}"
    return [template.format(*row) for row in zip(*columns, strict=True)]


def _plain_strings(column: list) -> list[str] | None:
    """Quoted texts of strings that need no escaping, or None."""
    if not all(isinstance(v, str) for v in column) or not _PLAIN.fullmatch("".join(column)):
        return None
    return [f'"{v}"' for v in column]


def _number_arrays(column: list) -> list[str] | None:
    """The encoder's text of each value, a list of number arrays, or None.

    All values are encoded in one call, and the text cut at the "]], [[" between
    them. Each value starts and ends with an array, so every boundary holds one
    such cut; the count of cuts is checked, so none falls inside a value.
    """
    if not all(isinstance(v, list) and v and isinstance(v[0], list) for v in column):
        return None
    if not all(isinstance(v[-1], list) for v in column):
        return None
    text = _encode(column)
    if not _NUMBERS_ONLY.fullmatch(text) or text.count("]], [[") != len(column) - 1:
        return None
    return ["[[" + piece + "]]" for piece in text[3:-3].split("]], [[")]


def read_plan_schema() -> dict:
    """The plan file's JSON Schema, shipped as chainfold.assets/schemas/plan.schema.json."""
    text = resources.files("chainfold.assets").joinpath("schemas/plan.schema.json").read_text()
    return json.loads(text)


def read_plan(path, notes: list[str] | None = None) -> DisplayPlan:
    """Read a plan file; InputError names the file and the first problem (``notes``:
    as in ``plan_from_dict``)."""
    return read_json_as(path, "plan file", lambda data: plan_from_dict(data, notes))
