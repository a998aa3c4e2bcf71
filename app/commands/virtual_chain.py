"""``chainfold virtual-chain``: serve a simulated controller and chain on a pty."""

from __future__ import annotations

import math

from chainfold.hardware.sim.config import SimConfig
from chainfold.hardware.sim.faults import FaultKind, parse_faults
from chainfold.hardware.sim.server import serve_pty
from chainfold.planner.errors import InputError
from chainfold.planner.files import read_profile
from chainfold.planner.mechanics.profile import HardwareProfile


def _speed(text: str) -> float:
    if text == "max":
        return math.inf
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--speed must be a positive number or 'max', got {text!r}") from None
    return value


def register(subparsers) -> None:
    kinds = ", ".join(f"{k.value}:VALUE" for k in FaultKind)
    parser = subparsers.add_parser(
        "virtual-chain",
        help="simulate a controller with its chains on a pseudo-terminal",
        description=(
            "Open a pty, print its path on the first line of stdout, and serve the "
            "chainfold protocol on it until SIGTERM or SIGINT: a simulated controller, "
            "1-Wire buses with DS2413 switches, straps, motor, encoder and chains. "
            "The state file (JSON) holds the ground truth after every change."
        ),
    )
    parser.add_argument("--chains", type=int, default=1, help="chains (one bus each), default 1")
    parser.add_argument("--particles", type=int, default=3, help="particles per chain, default 3")
    parser.add_argument(
        "--speed",
        default="max",
        help="simulated ms per real ms, or 'max' (the default: no waiting; 1 is real time)",
    )
    parser.add_argument(
        "--edge", type=float, default=10.0, help="particle edge l in mm (default 10)"
    )
    parser.add_argument(
        "--scatter",
        type=float,
        default=0.0,
        help="scatter each particle's encoder counts by up to +-this many (default 0)",
    )
    parser.add_argument(
        "--partial-unfold",
        action="store_true",
        help="released particles that gravity keeps closed stay folded (as in the paper)",
    )
    parser.add_argument(
        "--profile", metavar="HW.json", help="hardware profile (default: the prototype's)"
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed of ROM IDs and faults")
    parser.add_argument("--state-file", metavar="F", help="write the ground truth here (JSON)")
    parser.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="KIND[:VALUE]",
        help=f"inject a fault (repeatable): {kinds}; INDEX may be CHAIN.INDEX",
    )
    parser.add_argument(
        "--onewire-adapter",
        choices=["ds2480b"],
        help="offer bus 0 as an emulated DS2480B serial adapter (for OWFS) instead of "
        "the chainfold protocol",
    )
    parser.add_argument(
        "--firmware",
        metavar="ELF",
        help="run this controller firmware (hardware/firmware/build/chainfold.elf) in "
        "simavr instead of the Python controller",
    )
    parser.set_defaults(run=run)


def run(args) -> int:
    config = SimConfig(
        chains=args.chains,
        particles=args.particles,
        edge_mm=args.edge,
        scatter_counts=args.scatter,
        partial_unfold=args.partial_unfold,
        profile=read_profile(args.profile) if args.profile else HardwareProfile(),
        seed=args.seed,
        speed=_speed(args.speed),
        faults=parse_faults(args.fault),
    )
    if args.onewire_adapter and args.firmware:
        raise InputError("--onewire-adapter and --firmware exclude each other")
    if args.onewire_adapter == "ds2480b":
        from chainfold.hardware.sim.adapter_server import serve_ds2480b_pty

        serve_ds2480b_pty(config, args.state_file)
    elif args.firmware:
        from chainfold.hardware.sim.cosim import serve_firmware_pty

        serve_firmware_pty(config, args.firmware, args.state_file)
    else:
        serve_pty(config, args.state_file)
    return 0
