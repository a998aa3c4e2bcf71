"""Checks of a plan file against the contract's geometry (``chainfold validate``; the contract:
docs/plan-file.md "The contract", its checks: "What chainfold validate checks").

Three layers, each linear in the file: ``size_problems`` counts chains, particles, curve
points and schedule entries against the limits before anything else looks at them
(docs/limits.md); ``schema_problems`` checks the JSON against docs/plan.schema.json
(shipped as chainfold.assets/schemas/plan.schema.json); ``geometry_problems`` checks a
parsed DisplayPlan: chain positions, forward kinematics reproducing every particle, the
roles and K* of docs/plan-file.md "Roles", the schedule. ``checked_plan`` runs all three,
for every command that acts on a plan (validate, analyze, device fold). Each problem is
one line naming where it is.
"""

from __future__ import annotations

from itertools import chain as concat

import numpy as np

from chainfold.planner import limits
from chainfold.planner import tolerances as tol
from chainfold.planner.errors import InputError
from chainfold.planner.files import plan_from_dict, read_json, read_plan_schema
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.mechanics.schedule import schedule_problems
from chainfold.planner.plan_model import ChainPlan, DisplayPlan

__all__ = [
    "InvalidPlan",
    "checked_plan",
    "count_check",
    "geometry_problems",
    "plan_from_bytes",
    "plan_problems",
    "read_checked_plan",
    "schema_problems",
    "size_problems",
]


class InvalidPlan(InputError):
    """A plan file that breaks the schema or the contract: bad input to every command that
    acts on a plan (exit status 2; ``chainfold validate`` reports it with status 1)."""


def count_check(objects) -> None:
    """Refuse a plan file by its JSON objects per depth (``plumbing.json_objects``), before
    it is parsed: its chains are the objects at depth 3, its particles those at depth 5.

    A file of another shape only counts other objects; its sizes are checked again after
    parsing (``size_problems``), so this is a bound, never the only check.
    """
    chains = int(objects[3]) if len(objects) > 3 else 0
    particles = int(objects[5]) if len(objects) > 5 else 0
    limits.CHAINS.check(chains, "the plan", verb="lists")
    limits.DISPLAY_PARTICLES.check(particles, "the plan's chains", verb="list")


def size_problems(data) -> None:
    """Raise LimitError when ``data`` (parsed JSON) holds more than the limits allow.

    Only lengths of lists are read (anything of another type is left to the schema), so
    a 200,000-chain file is refused in the time it takes to count its chains.
    """
    if not isinstance(data, dict) or not isinstance(data.get("chains"), list):
        return
    chains = data["chains"]
    limits.CHAINS.check(len(chains), "the plan", verb="lists")
    particles = points = 0
    for n, chain in enumerate(chains):
        if not isinstance(chain, dict):
            continue
        if isinstance(chain.get("particles"), list):
            count = len(chain["particles"])
            limits.PARTICLES.check(count, f"chains[{n}]", verb="lists")
            particles += count
        if isinstance(chain.get("curve"), list):
            points += len(chain["curve"])
    limits.DISPLAY_PARTICLES.check(particles, "the plan's chains", verb="list")
    limits.CURVE_POINTS.check(points, "the plan's curves", verb="hold")
    schedule = data.get("schedule")
    runs = schedule.get("runs") if isinstance(schedule, dict) else None
    if isinstance(runs, list):
        named = sum(len(r["particles"]) for r in runs if _has_list(r, "particles"))
        limits.DISPLAY_PARTICLES.check(max(len(runs), named), "the plan's schedule", verb="names")


def schema_problems(data) -> list[str]:
    """Every place where ``data`` (parsed JSON) breaks the plan schema, one line each.

    The schema judges everything, but not every copy of the same thing: the big arrays
    (curve points, particles, schedule entries) are first sorted by their shape in one pass,
    and the schema sees each chain's first curve point and one particle (or run) of every
    shape; whatever does not have the plain shape is shown to the schema as it is. Paths in
    the problems are those of the file.
    """
    import jsonschema

    validator = jsonschema.Draft202012Validator(read_plan_schema())
    shown, where = _representatives(data)
    problems = []
    for error in sorted(validator.iter_errors(shown), key=lambda e: list(e.absolute_path)):
        problems.append(f"{_json_path(where(error.absolute_path))}: {error.message}")
    return problems


def _has_list(value, key: str) -> bool:
    return isinstance(value, dict) and isinstance(value.get(key), list)


_NUMBER = {int, float}


def _all_points(items: list) -> bool:
    """True when every item is a list of two JSON numbers (bool is not a number in JSON)."""
    return (
        set(map(type, items)) <= {list}
        and set(map(len, items)) <= {2}
        and set(map(type, concat.from_iterable(items))) <= _NUMBER
    )


def _plain_pairs(items: list) -> bool:
    """True when every item is a list of two whole numbers of at least 0."""
    return (
        set(map(type, items)) <= {list}
        and set(map(len, items)) <= {2}
        and set(map(type, concat.from_iterable(items))) <= {int}
        and min(concat.from_iterable(items), default=0) >= 0
    )


def _particle_shape(particle):
    """The particle's shape (its keys, fold, role and vertex count), or None: not plain."""
    if not (isinstance(particle, dict) and isinstance(particle.get("vertices"), list)):
        return None
    vertices = particle["vertices"]
    fold, role = particle.get("fold"), particle.get("role")
    if not (isinstance(fold, str) and isinstance(role, str) and _all_points(vertices)):
        return None
    return frozenset(particle), fold, role, len(vertices)


def _shown(items: list, shape) -> list[int]:
    """Indices of ``items`` the schema sees: the first of every plain shape, and every
    item that is not plain (``shape`` None)."""
    seen, keep = set(), []
    for i, item in enumerate(items):
        key = shape(item)
        if key is None or key not in seen:
            keep.append(i)
            if key is not None:
                seen.add(key)
    return keep


def _representatives(data):
    """(the data the schema sees, a function mapping its error paths to the file's)."""
    index_maps: dict[tuple, list[int]] = {}
    if not isinstance(data, dict):
        return data, lambda path: path
    shown = dict(data)
    if isinstance(data.get("chains"), list):
        chains = []
        for n, chain in enumerate(data["chains"]):
            if isinstance(chain, dict):
                chain = dict(chain)
                curve = chain.get("curve")
                if isinstance(curve, list) and curve and _all_points(curve):
                    chain["curve"], index_maps[("chains", n, "curve")] = curve[:1], [0]
                if isinstance(chain.get("particles"), list):
                    keep = _shown(chain["particles"], _particle_shape)
                    chain["particles"] = [chain["particles"][i] for i in keep]
                    index_maps[("chains", n, "particles")] = keep
            chains.append(chain)
        shown["chains"] = chains
    schedule = data.get("schedule")
    if _has_list(schedule, "runs"):

        def run_shape(run):
            plain = _has_list(run, "particles") and _plain_pairs(run["particles"])
            return frozenset(run) if plain else None

        keep = _shown(schedule["runs"], run_shape)
        shown["schedule"] = dict(schedule, runs=[schedule["runs"][i] for i in keep])
        index_maps[("schedule", "runs")] = keep

    def where(path) -> list:
        parts = list(path)
        for prefix, keep in index_maps.items():
            depth = len(prefix)
            if tuple(parts[:depth]) == prefix and len(parts) > depth:
                parts[depth] = keep[parts[depth]]
        return parts

    return shown, where


def plan_problems(data, notes: list[str] | None = None) -> list[str]:
    """Every problem of a plan file's parsed JSON: sizes first (LimitError), then the
    schema, then (when the schema holds) the contract's geometry."""
    return _checked(data, notes)[0]


def _checked(data, notes) -> tuple[list[str], DisplayPlan | None]:
    size_problems(data)
    problems = schema_problems(data)
    if problems:
        return problems, None
    try:
        plan = plan_from_dict(data, notes)
    except InputError as error:
        return [str(error)], None
    return geometry_problems(plan), plan


def checked_plan(data, where: str, notes: list[str] | None = None) -> DisplayPlan:
    """The DisplayPlan of a plan file's JSON, or InvalidPlan with its first problem: what
    every command that acts on a plan uses, so none acts on a plan validate refuses."""
    problems, plan = _checked(data, notes)
    if problems:
        more = len(problems) - 1
        tail = f" (and {more} more: chainfold validate lists them)" if more else ""
        raise InvalidPlan(f"{where}: invalid plan: {problems[0]}{tail}")
    return plan


def read_checked_plan(path, notes: list[str] | None = None) -> DisplayPlan:
    """``checked_plan`` of the plan file at ``path`` (unreadable: InputError naming it)."""
    return checked_plan(read_json(path, "plan file", count_check), str(path), notes)


def plan_from_bytes(content: bytes, where: str) -> DisplayPlan:
    """``checked_plan`` of uploaded bytes, parsed in a child process (planner/files/isolated.py:
    a server's event loop never parses a file); its value comes back as plain data."""
    from chainfold.planner.files.isolated import run_isolated

    return run_isolated(_parse_plan, content, where, name=where, reader="plan reader")


def _parse_plan(content: bytes, where: str) -> DisplayPlan:
    """In the plan reader's child: the checked plan of ``content``."""
    from chainfold.planner.files.plumbing import parse_json

    return checked_plan(parse_json(content, where, count_check), where)


def _json_path(parts) -> str:
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def geometry_problems(plan: DisplayPlan) -> list[str]:
    """Every way ``plan`` breaks the contract's geometry and particle rules."""
    l = plan.edge_length
    problems: list[str] = []
    display = plan.display
    if display is not None:
        if len(plan.chains) != display.chains:
            problems.append(
                f"display.chains is {display.chains} but the plan lists {len(plan.chains)}"
            )
        xs = display.chain_x()
    for position, chain in enumerate(plan.chains):
        where = f"chains[{position}]"
        if chain.index != position:
            problems.append(f"{where}.index is {chain.index}, expected {position}")
        if display is not None:
            start = display.start_point
            if position < len(xs) and abs(chain.x - xs[position]) > tol.KINEMATICS_MATCH * l:
                problems.append(f"{where}.x is {chain.x:g}, expected x_j = {xs[position]:g}")
        else:
            start = np.asarray(chain.curve[0], dtype=np.float64)
        if np.linalg.norm(chain.curve[0] - start) > tol.KINEMATICS_MATCH * l:
            problems.append(
                f"{where}.curve starts at {chain.curve[0].tolist()}, not at S0 {start.tolist()}"
            )
        problems += _kinematics_problems(chain, start, l, where)
        problems += _role_problems(chain, plan, where)
    if display is not None:
        problems += _k_star_problems(plan)
    problems += _schedule_problems(plan)
    return problems


def _kinematics_problems(chain: ChainPlan, start, l: float, where: str) -> list[str]:
    """The first particle whose vertices do not follow from the folds (all compared at once:
    the vertex counts follow from the folds, 3 or 4 each, so both sides stack alike)."""
    if not chain.folds:
        return []
    expected = forward(chain.folds, l, start).contract_vertices()
    limit = tol.KINEMATICS_MATCH * l
    got_counts = [len(v) for v in chain.vertices]
    if got_counts == [len(w) for w in expected]:
        miss = np.abs(np.concatenate(chain.vertices) - np.concatenate(expected)).max(axis=1)
        worst = np.maximum.reduceat(miss, np.cumsum([0, *got_counts[:-1]]))
        bad = np.flatnonzero(worst > limit)
    else:
        pairs = enumerate(zip(chain.vertices, expected, strict=True))
        bad = [next(k for k, (g, w) in pairs if len(g) != len(w))]
    if not len(bad):
        return []
    k = int(bad[0])
    return [
        f"{where}.particles[{k}].vertices do not follow from the folds by forward "
        f"kinematics (expected {np.round(expected[k], 6).tolist()})"
    ]


def _role_problems(chain: ChainPlan, plan: DisplayPlan, where: str) -> list[str]:
    problems = []
    if plan.display is None:
        if any(r != "curve" for r in chain.roles):
            problems.append(f"{where}: a single-curve plan has every particle role 'curve'")
        if any(f == "S" for f in chain.folds):
            problems.append(f"{where}: a single-curve plan folds every particle")
        return problems
    n = plan.display.particles_per_chain
    if len(chain.folds) != n:
        problems.append(f"{where} lists {len(chain.folds)} particles, the display has N = {n}")
    order = {"curve": 0, "tail": 1, "spare": 2}
    ranks = [order[r] for r in chain.roles]
    if ranks != sorted(ranks):
        problems.append(f"{where}: roles must run curve..., tail..., spare... in that order")
    for k, (fold, role) in enumerate(zip(chain.folds, chain.roles, strict=True)):
        if (role == "spare") != (fold == "S"):
            problems.append(f"{where}.particles[{k}]: role {role!r} with fold {fold!r}")
            break
    if not chain.fits:
        if any(r != "curve" for r in chain.roles):
            problems.append(f"{where}: an overflow chain lists only curve particles")
        if not chain.warnings:
            problems.append(f"{where}: an overflow chain needs a warning giving its K_j")
    return problems


def _k_star_problems(plan: DisplayPlan) -> list[str]:
    ok = [c for c in plan.chains if c.fits]
    k_star = max((sum(1 for r in c.roles if r == "curve") for c in ok), default=0)
    return [
        f"chains[{c.index}] folds {c.folded_count} particles; every ok chain folds K* = {k_star}"
        for c in ok
        if c.folded_count != k_star
    ]


def _schedule_problems(plan: DisplayPlan) -> list[str]:
    """The plan's own schedule against the fold rules (planner.mechanics.schedule)."""
    if plan.schedule is None:
        return []
    return [f"schedule: {problem}" for problem in schedule_problems(plan, plan.schedule)]
