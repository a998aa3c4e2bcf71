"""What the device panel shows, as pure functions: the known chain state beside the plan.

The driver knows each chain's particle states (commanded folds confirmed by the
encoder; the particles carry no sensors). The scene draws them as a second copy
of every chain, offset 0.3 pitch along X from the planned chain and in its own
colours, so planned and known state stand side by side. Bus j is chain j
(docs/hardware.md "Bus addressing").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chainfold.app.web.scene import palette
from chainfold.planner.lattice.kinematics import forward
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = [
    "DEVICE_COLORS",
    "DeviceChain",
    "chains_markdown",
    "device_chains",
    "known_state_markdown",
    "plan_differences",
    "progress_text",
]

#: sRGB colour of a known particle state (scene/palette.py: apart from the plan's colours).
DEVICE_COLORS: dict[str, tuple[int, int, int]] = dict(
    zip("LRS", palette.colors("device"), strict=True)
)

#: The known copy of chain j sits at x_j + this fraction of the pitch.
OFFSET_PITCHES = 0.3


@dataclass(frozen=True)
class DeviceChain:
    """One chain as the driver knows it: x (mm), quads (k, 4, 2) in (u, v), colours (k, 3)."""

    index: int
    x: float
    quads: np.ndarray
    colors: np.ndarray


def device_chains(particles, settings: DisplaySettings) -> list[DeviceChain]:
    """The known states (one sequence of 'L'/'R'/'S' per bus, top first) as drawable chains.

    Chains hang from the plan's rail: the same pitch, edge length and bracket rung,
    with the x of a display of as many chains as the device has buses, shifted by
    ``OFFSET_PITCHES`` pitch.
    """
    count = len(particles)
    xs = (np.arange(count) - (count - 1) / 2 + OFFSET_PITCHES) * settings.pitch
    out = []
    for j, states in enumerate(particles):
        states = tuple(states)
        if states:
            quads = forward(states, settings.edge_length, settings.start_point).quads
        else:
            quads = np.zeros((0, 4, 2))
        colors = np.array([DEVICE_COLORS[s] for s in states], dtype=np.uint8).reshape(-1, 3)
        out.append(DeviceChain(j, float(xs[j]), quads, colors))
    return out


def plan_differences(particles, plan: DisplayPlan) -> int | None:
    """How many particles' known states differ from the plan's folds; None if the shapes differ."""
    if len(particles) != len(plan.chains):
        return None
    differ = 0
    for states, chain in zip(particles, plan.chains, strict=True):
        if len(states) != len(chain.folds):
            return None
        differ += sum(1 for s, f in zip(states, chain.folds, strict=True) if s != f)
    return differ


def known_state_markdown(particles, localized: bool, plan: DisplayPlan | None) -> str:
    """One paragraph: chains, folded particles, and how the known state compares with the plan."""
    if not particles:
        return "Device state: no chains discovered yet."
    folded = [sum(1 for s in states if s != "S") for states in particles]
    counts = sorted(set(folded))
    each = f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"
    lines = [
        f"Device state: {len(particles)} chains × {len(particles[0])} particles, "
        f"{each} folded per chain" + ("" if localized else " (not localized)")
    ]
    if plan is not None:
        differ = plan_differences(particles, plan)
        if differ is None:
            lines.append("The plan has a different number of chains or particles.")
        elif differ == 0:
            lines.append("Matches the plan.")
        else:
            lines.append(f"{differ} particles differ from the plan.")
    return "\n\n".join(lines)


def _short(rom: str) -> str:
    return f"{rom[:4]}…{rom[-2:]}" if len(rom) > 8 else rom


def chains_markdown(chains, localized: bool) -> str:
    """The discovered switches per chain (top and bottom ROM once localized)."""
    if not chains:
        return "No switches found."
    order = "top to bottom" if localized else "search order (not localized)"
    lines = [f"{len(chains)} chains, {order}:", ""]
    for j, roms in enumerate(chains):
        if not roms:
            lines.append(f"- chain {j}: no switches")
            continue
        lines.append(f"- chain {j}: {len(roms)} rungs, {_short(roms[0])} … {_short(roms[-1])}")
    return "\n".join(lines)


def progress_text(progress) -> tuple[float, str]:
    """(percent 0..100, label) of a hardware JobProgress: the run, the device time, the state."""
    percent = 100.0 * progress.fraction
    text = (
        f"Run {progress.completed_runs} of {progress.total_runs} — "
        f"{progress.time_ms / 1000:.1f} s device time — {progress.state}"
    )
    if progress.message:
        text += f"\n\n{progress.message}"
    return percent, text
