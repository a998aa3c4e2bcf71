"""The device panel's port dropdown: the virtual chain sized like the plan, then serial ports.

The virtual chain (an in-process simulator, ``chainfoldsim://``) is the default
entry and gets the current plan's chain count and particles per chain, so the
plan on screen can be pushed to it as it is. Its ``speed`` is simulated ms per
real ms (``max``: no waiting).
"""

from __future__ import annotations

from dataclasses import replace

from chainfold.hardware.driver.ports import PortChoice, list_device_ports, virtual_chain_url
from chainfold.planner.errors import InputError

__all__ = ["SPEEDS", "port_choices", "url_for"]

#: Choices of the virtual chain's speed (simulated ms per real ms).
SPEEDS = ("1", "10", "100", "max")
#: The default: no waiting (the default display discovers and localizes in seconds; the
#: panel shows what the real display would take beside it).
DEFAULT_SPEED = "max"


def port_choices(chains: int, particles: int, speed: str = DEFAULT_SPEED) -> list[PortChoice]:
    """Every port a display can be reached on, the virtual chain first (the default)."""
    if speed not in SPEEDS:
        raise InputError(f"virtual speed must be one of {', '.join(SPEEDS)}, got {speed!r}")
    url = virtual_chain_url(chains, particles, seed=0, speed=speed)
    return [
        replace(choice, url=url) if choice.virtual else choice
        for choice in list_device_ports(chains, particles)
    ]


def url_for(choices: list[PortChoice], label: str) -> str:
    """The URL of the dropdown entry ``label``; InputError when it is not (or no longer) listed."""
    for choice in choices:
        if choice.label == label:
            return choice.url
    raise InputError(f"port {label!r} is not available any more; pick another one")
