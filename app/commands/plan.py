"""``chainfold plan MODEL [options] [-o plan.json]``: slice a model into chain curves, plan them.

MODEL is a model file, a bundled example, or a project saved by the app (its model,
placement, display, fill and edits are planned exactly as the app showed them; display
options given on the command line override the project's).
"""

from __future__ import annotations

import argparse
import logging
import sys
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from chainfold.app.progress import ProgressBar
from chainfold.assets import bundled_names, bundled_path
from chainfold.planner.display.chain_plans import DEFAULT_PLANNER, PLANNERS
from chainfold.planner.display.design import Design, Model
from chainfold.planner.display.placement import FITS, FRONTS, UPS, Placement
from chainfold.planner.display.regions import FillMode
from chainfold.planner.display.stages import plan_design
from chainfold.planner.display.summary import placement_lines, summary_table
from chainfold.planner.errors import InputError
from chainfold.planner.files import UNIT_SCALES, read_json, write_plan
from chainfold.planner.files.ifc import DEFAULT_EXCLUDED, IfcOptions
from chainfold.planner.files.isolated import load_mesh_isolated
from chainfold.planner.files.plumbing import positive_limit
from chainfold.planner.files.profiles import bundled_profiles_by_name
from chainfold.planner.files.project import is_project, read_project
from chainfold.planner.mechanics.verdict import plan_verdicts
from chainfold.planner.plan_model import DisplaySettings
from chainfold.planner.ranges import silhouette_depth

# The fields' defaults, read without building a display (which checks the limits at run time).
_DEFAULTS = SimpleNamespace(**{f.name: f.default for f in fields(DisplaySettings)})


def register(subparsers) -> None:
    examples = ", ".join(bundled_names("examples")) or "none"
    parser = subparsers.add_parser(
        "plan",
        help="plan a whole display from a 3D model (STL, OBJ, PLY, glTF, OFF, 3MF, DAE, IFC)",
        description=(
            "Place a 3D model in the display, slice it by every chain's plane, plan every "
            "chain and write the plan file (JSON) to OUT or stdout. MESH is a model file "
            f"or the name of a bundled example ({examples}). Lengths in mm, masses in g."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument(
        "mesh",
        metavar="MODEL",
        help="model file, a bundled example name, or a project file saved by the app",
    )
    display = parser.add_argument_group("display")
    display.add_argument("--chains", type=int, default=_DEFAULTS.chains, help="number of chains C")
    display.add_argument(
        "--pitch", type=float, default=_DEFAULTS.pitch, help="distance between chains, mm"
    )
    display.add_argument(
        "--edge", type=float, default=_DEFAULTS.edge_length, help="particle edge length l, mm"
    )
    display.add_argument(
        "--particles",
        type=int,
        default=_DEFAULTS.particles_per_chain,
        help="particles per chain N",
    )
    display.add_argument(
        "--height", type=float, default=_DEFAULTS.height, help="display height H below the rail, mm"
    )
    display.add_argument(
        "--standoff",
        type=float,
        default=None,
        help="bracket standoff s from the wall, mm (default: l/2)",
    )
    display.add_argument(
        "--mass", type=float, default=_DEFAULTS.particle_mass_g, help="mass of one particle, g"
    )
    place = parser.add_argument_group("placement")
    place.add_argument(
        "--up",
        choices=UPS,
        default="auto",
        help="model axis that points up (auto: the one the file format states, else +y or "
        "+z, whichever the model stands on more flatly)",
    )
    place.add_argument(
        "--front",
        choices=FRONTS,
        default="auto",
        help="model axis that faces the viewer (auto: largest projected area)",
    )
    place.add_argument(
        "--depth-scale",
        type=float,
        default=1.0,
        help="compress the model's depth by this factor, 0 < d <= 1 (bas-relief)",
    )
    place.add_argument(
        "--silhouette",
        type=float,
        default=None,
        metavar="DEPTH",
        help="plan the model's outline seen from the front, raised DEPTH mm off the wall, "
        "instead of the model: for a flat model (a cut-out, a plate) that shows nothing "
        'face-on (docs/planning.md "Silhouette relief"); overrides a project\'s',
    )
    place.add_argument(
        "--fit",
        choices=FITS,
        default=None,
        help="budget: the largest size at which every chain fits its N particles "
        "(default); size: fill C*pitch x H; none: keep the model's size in mm",
    )
    place.add_argument(
        "--no-fit",
        action="store_true",
        help="keep the model's size in mm (the same as --fit none)",
    )
    place.add_argument(
        "--units",
        choices=tuple(UNIT_SCALES),
        default=None,
        help="unit of a file whose format states none (default: mm)",
    )
    place.add_argument(
        "--transform",
        nargs="+",
        metavar="T",
        default=None,
        help=(
            "place the model (in mm) by exactly this 4x4 matrix: 'identity', a JSON file "
            "holding a 4x4 array, or 16 numbers row by row; skips fit, --up and --front"
        ),
    )
    parser.add_argument(
        "--fill",
        choices=[m.value for m in FillMode],
        default=FillMode.BRIDGE.value,
        help="pieces not connected to the wall: bridge (join by their shadow), "
        "relief (height field), solid (drop)",
    )
    parser.add_argument(
        "--planner",
        choices=PLANNERS,
        default=DEFAULT_PLANNER,
        help="strip: keep features thinner than a particle as strips (docs/planning.md); "
        "paper: exactly the seed paper's walk on every chain's curve",
    )
    ifc = parser.add_argument_group('IFC models (docs/frames.md "IFC models")')
    ifc.add_argument(
        "--ifc-include",
        nargs="+",
        metavar="CLASS",
        default=(),
        help="show these classes too, though left out by default ("
        + ", ".join(DEFAULT_EXCLUDED)
        + ")",
    )
    ifc.add_argument(
        "--ifc-exclude",
        nargs="+",
        metavar="CLASS",
        default=(),
        help="leave out these classes as well, subclasses included (e.g. IfcFurnishingElement)",
    )
    ifc.add_argument(
        "--ifc-storey",
        nargs="+",
        metavar="NAME",
        default=(),
        help="show only these storeys (IfcBuildingStorey names or GlobalIds)",
    )
    parser.add_argument(
        "--max-mb",
        type=float,
        default=None,
        help="refuse model files larger than this, MB (default: the model-size limit, "
        "200 MB or $CHAINFOLD_MAX_MODEL_BYTES)",
    )
    parser.add_argument(
        "-o", "--output", metavar="OUT.json", help="write the plan here (default: stdout)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    settings = _settings(args)
    if args.silhouette is not None:  # before any loading (the planner checks it too)
        silhouette_depth(settings.particles_per_chain, settings.edge_length).check(args.silhouette)
    path = resolve_model(args.mesh)
    max_bytes = None if args.max_mb is None else positive_limit(args.max_mb, "--max-mb") * 1e6
    project = _read_project(path)
    if project is not None:
        design = _override_display(project, args)
        if args.silhouette is not None:
            design = design.with_silhouette(args.silhouette)
    else:
        design = _model_design(path, args, settings, max_bytes)
    name = design.model.name if design.model is not None else "a project without a model"
    bar = ProgressBar()
    try:
        plan = plan_design(design, progress=bar, planner=args.planner)
    finally:
        bar.close()
    write_plan(plan, args.output)
    for warning in plan.extra.get("warnings", []):
        print(f"warning: {warning}", file=sys.stderr)
    print(f"plan of {name} -> {args.output or 'stdout'}", file=sys.stderr)
    for line in placement_lines(plan):
        print(f"  {line}", file=sys.stderr)
    print(summary_table(plan, plan_verdicts(plan, bundled_profiles_by_name())), file=sys.stderr)
    return 0


def _model_design(path: Path, args: argparse.Namespace, settings, max_bytes) -> Design:
    """The design of a model file and the placement and fill options: the model loaded in a
    child process of its own (planner/files/isolated.py), its warnings printed."""
    transform = parse_transform(args.transform)
    if args.no_fit and args.fit not in (None, "none"):
        raise InputError(f"--no-fit and --fit {args.fit} contradict each other")
    fit = "none" if args.no_fit else (args.fit or "budget")
    placement = Placement(
        up=args.up, front=args.front, fit=fit, depth_scale=args.depth_scale, transform=transform
    )
    ifc = IfcOptions(args.ifc_include, args.ifc_exclude, args.ifc_storey)
    if not ifc.is_default and path.suffix.lower() != ".ifc":
        raise InputError(
            f"--ifc-include, --ifc-exclude and --ifc-storey need an IFC model, not {path.name}"
        )
    with _quiet_trimesh():
        loaded = load_mesh_isolated(
            path, units=args.units, max_bytes=max_bytes, weld=False, ifc=ifc
        )
    for warning in loaded.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return Design(
        Model(loaded, b""),  # the file's bytes are kept by a project only
        placement,
        settings=settings,
        fill=FillMode.parse(args.fill).value,
        silhouette=args.silhouette,
    )


_DISPLAY_OPTIONS = {
    "chains": "chains",
    "pitch": "pitch",
    "edge": "edge_length",
    "particles": "particles_per_chain",
    "height": "height",
    "standoff": "standoff",
    "mass": "particle_mass_g",
}


def _settings(args: argparse.Namespace) -> DisplaySettings:
    return DisplaySettings(
        **{field: getattr(args, option) for option, field in _DISPLAY_OPTIONS.items()}
    )


def _read_project(path: Path) -> Design | None:
    """The design of a project file, or None when ``path`` is not one (a model file); the
    file is parsed in a child process of its own (planner/files/isolated.py)."""
    if path.suffix.lower() != ".json":
        return None
    return read_project(path, check=_a_project)


def _a_project(data) -> None:
    if not is_project(data):
        found = data.get("format") if isinstance(data, dict) else None
        raise InputError(
            f"a .json file here must be a project saved by the app (its 'format' is {found!r})"
        )


def _override_display(design: Design, args: argparse.Namespace) -> Design:
    """The project's design with the display options the user gave explicitly."""
    given = {
        field: getattr(args, option)
        for option, field in _DISPLAY_OPTIONS.items()
        if getattr(args, option) != _OPTION_DEFAULTS[option]
    }
    if not given:
        return design
    return design.with_settings(design.settings.with_(**given))


_OPTION_DEFAULTS = {
    "chains": _DEFAULTS.chains,
    "pitch": _DEFAULTS.pitch,
    "edge": _DEFAULTS.edge_length,
    "particles": _DEFAULTS.particles_per_chain,
    "height": _DEFAULTS.height,
    "standoff": None,
    "mass": _DEFAULTS.particle_mass_g,
}


def resolve_model(name: str) -> Path:
    """A model path, or a bundled example by name; a clear error when it is neither."""
    path = Path(name)
    if path.exists():
        return path
    bundled = bundled_path("examples", name)
    if bundled is not None:
        return bundled
    examples = ", ".join(bundled_names("examples")) or "none"
    raise InputError(f"{name}: no such file or bundled example (examples: {examples})")


def parse_transform(tokens: list[str] | None) -> np.ndarray | None:
    """--transform tokens -> (4, 4) float: 'identity', a JSON file, or 16 numbers."""
    if tokens is None:
        return None
    if len(tokens) == 1 and tokens[0].lower() == "identity":
        return np.eye(4)
    if len(tokens) == 1:
        try:
            values = read_json(tokens[0], "transform file")
        except InputError as error:
            raise InputError(f"--transform {error}") from None
    elif len(tokens) == 16:
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            raise InputError("--transform: the 16 values must be numbers") from None
    else:
        raise InputError(
            f"--transform takes 'identity', a JSON file or 16 numbers, got {len(tokens)} values"
        )
    try:
        matrix = np.asarray(values, dtype=np.float64).reshape(4, 4)
    except (TypeError, ValueError):
        raise InputError("--transform must be a 4x4 matrix of numbers") from None
    Placement(transform=matrix)  # validates: finite, not singular
    return matrix


@contextmanager
def _quiet_trimesh():
    """trimesh logs missing textures with tracebacks; a CLI user needs none of that."""
    logger = logging.getLogger("trimesh")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        logger.setLevel(level)
