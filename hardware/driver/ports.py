"""Ports a display can be reached on: serial ports of this machine plus the virtual chain."""

from __future__ import annotations

from dataclasses import dataclass

from serial.tools import list_ports

from chainfold.hardware.sim.config import URL_SCHEME

__all__ = ["PortChoice", "list_device_ports", "virtual_chain_url"]


@dataclass(frozen=True)
class PortChoice:
    """One entry of a port dropdown: what to open, and what to show."""

    url: str
    label: str
    virtual: bool


def virtual_chain_url(
    chains: int = 1, particles: int = 3, seed: int = 0, speed: str = "max"
) -> str:
    """The ``chainfoldsim://`` URL of an in-process virtual chain."""
    return f"{URL_SCHEME}://?chains={chains}&particles={particles}&seed={seed}&speed={speed}"


def list_device_ports(chains: int = 1, particles: int = 3) -> list[PortChoice]:
    """The virtual chain first (the default), then every serial port pyserial sees."""
    choices = [
        PortChoice(
            virtual_chain_url(chains, particles),
            f"virtual chain ({chains} x {particles} particles)",
            True,
        )
    ]
    for info in sorted(list_ports.comports(), key=lambda p: p.device):
        label = (
            info.device
            if not info.description or info.description == "n/a"
            else (f"{info.device} - {info.description}")
        )
        choices.append(PortChoice(info.device, label, False))
    return choices
