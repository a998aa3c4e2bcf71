"""``chainfold plan-curve CURVE --edge L [-o OUT.json]``: plan one curve, write the plan file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from chainfold.app.svg_figure import chain_svg
from chainfold.assets import bundled_names, bundled_path
from chainfold.planner.display.single_chain import single_chain_plan
from chainfold.planner.errors import InputError
from chainfold.planner.files import dumps_plan, plan_to_dict, read_curve_csv, write_output
from chainfold.planner.files.plumbing import write_texts


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "plan-curve",
        help="plan the folds of one chain along a curve (CSV of u,v in mm)",
        description=(
            "Plan one chain along a curve. CURVE.csv holds rows 'u,v' in mm (an optional "
            "header row); its first row is the bracket rung's midpoint S0. Writes the plan "
            "file (one chain, every particle role 'curve') to OUT or to stdout. CURVE may "
            f"also name a bundled curve: {', '.join(bundled_names('curves')) or 'none'}."
        ),
    )
    parser.add_argument("curve", metavar="CURVE.csv", help="curve file, or a bundled curve name")
    parser.add_argument(
        "--edge", required=True, metavar="L", help="particle edge length l in mm (positive)"
    )
    parser.add_argument(
        "-o", "--output", metavar="OUT.json", help="write the plan here (default: stdout)"
    )
    parser.add_argument(
        "--svg", metavar="OUT.svg", help="also draw the planned chain as an SVG picture"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    edge = _edge_length(args.edge)
    path = _resolve(args.curve)
    plan, curve = single_chain_plan(read_curve_csv(path), edge)
    # Every output is made first and written only when all can be (docs/limits.md "Files").
    outputs = [(args.output, dumps_plan(plan_to_dict(plan)))]
    if args.svg:
        outputs.append((args.svg, chain_svg(plan.chains[0], edge, curve.start)))
    files = [(where, text) for where, text in outputs if where not in (None, "-")]
    write_texts(files)
    for where, text in outputs:
        if where in (None, "-"):
            write_output(None, text)
    chain = plan.chains[0]
    where = args.output or "stdout"
    print(
        f"planned {len(curve.folds)} particles along {path.name} "
        f"(error {chain.error_mm:.2f} mm) -> {where}",
        file=sys.stderr,
    )
    return 0


def _edge_length(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--edge must be a positive number in mm, got {text!r}") from None
    if not (value > 0 and value != float("inf")):
        raise InputError(f"--edge must be a positive number in mm, got {text!r}")
    return value


def _resolve(name: str) -> Path:
    path = Path(name)
    if path.exists():
        return path
    bundled = bundled_path("curves", name)
    return bundled if bundled is not None else path
