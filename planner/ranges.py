"""Physical ranges of the design's numbers (docs/limits.md "Physical ranges").

The limits of planner/limits.py bound the *work* an input causes; these bound what a
display can physically be. A particle of 1e6 mm or 0.01 mm, a mass of 1e30 g, a pitch of
1e-7 mm or a depth scale of 1e-300 are not displays: they are typos or attacks, and each
gave a hang or an absurd figure (a peak force of 5e31 N). Every entry point (the CLI's
options, the app's fields, project and plan files, hardware profiles) checks through
``Range.check``, so the ranges and their reasons live here once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chainfold.planner.errors import InputError

__all__ = [
    "DEPTH_SCALE",
    "EDGE_LENGTH",
    "HEIGHT",
    "PARTICLE_MASS",
    "PITCH",
    "PROFILE",
    "Range",
    "STANDOFF",
    "check_affine",
    "silhouette_depth",
]


@dataclass(frozen=True)
class Range:
    """A closed interval [low, high] in ``unit``, with the reason for it."""

    what: str
    low: float
    high: float
    unit: str
    why: str

    def check(self, value) -> float:
        """``value`` as a float, or InputError naming the range and why it is there."""
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if isinstance(value, bool) or not (self.low <= number <= self.high):
            unit = f" {self.unit}" if self.unit else ""
            raise InputError(
                f"{self.what} {value!r}{unit} is outside {self.low:g} to {self.high:g}{unit}: "
                f"{self.why}"
            )
        return number


EDGE_LENGTH = Range(
    "edge length",
    2.0,
    1000.0,
    "mm",
    "a rung holds a DS2413 (3 mm package) and its half-bridges; the paper's particle is 33 mm",
)
PITCH = Range(
    "pitch", 1.0, 10_000.0, "mm", "neighbouring chains need room for their rungs (at least 1 mm)"
)
HEIGHT = Range("height", 1.0, 100_000.0, "mm", "a display hangs at least 1 mm, at most 100 m")
STANDOFF = Range(
    "standoff", 0.0, 10_000.0, "mm", "the bracket holds the chains at most 10 m off the wall"
)
PARTICLE_MASS = Range(
    "particle mass",
    0.01,
    1000.0,
    "g",
    "a particle of two rungs, two edges and a strap (the paper's: 4.5 g) weighs 0.01 g to 1 kg",
)
DEPTH_SCALE = Range(
    "depth scale", 0.01, 1.0, "", "a relief deeper than 1 or flattened below 1 % shows nothing"
)


def silhouette_depth(particles_per_chain: int, edge_length: float) -> Range:
    """The range of a silhouette relief's depth (planner.display.silhouette) on a display of
    N particles of edge l per chain: above 0, and no deeper than a chain reaches from the
    wall (folded along a lattice row, a particle advances half an edge: N * l / 2)."""
    reach = particles_per_chain * edge_length / 2
    return Range(
        "silhouette depth",
        0.1,
        reach,
        "mm",
        f"above 0, and a chain of {particles_per_chain} particles of {edge_length:g} mm "
        f"reaches at most {reach:g} mm from the wall",
    )


#: Hardware profile fields (planner/mechanics/profile.py) with a physical range beyond
#: "a positive number": a profile is a file from anyone, and its figures drive the motor,
#: the straps' power and every verdict.
PROFILE = {
    "particle_mass_g": PARTICLE_MASS,
    "measured_edge_mm": EDGE_LENGTH,
    "tail_mass_g": Range("tail mass", 0.0, 10_000.0, "g", "a weight a chain's end can carry"),
    # (that they exceed the zener and diode drops is the profile's own check)
    "sma_voltage_v": Range("bus voltage", 1.0, 28.0, "V", "a DS2413 withstands 28 V"),
    "supply_min_v": Range("lowest bus voltage", 1.0, 28.0, "V", "a DS2413 withstands 28 V"),
    "supply_current_a": Range("supply current", 0.01, 1000.0, "A", "a bench or display supply"),
    "max_power_on_ms": Range(
        "power-on limit", 1.0, 60_000.0, "ms", "a power phase of a minute would burn any strap"
    ),
    "t_sma_ms": Range("t_SMA", 1.0, 60_000.0, "ms", "a strap unlocks within seconds"),
    "t_sma_min_ms": Range("t_SMA measured", 1.0, 60_000.0, "ms", "a strap unlocks within seconds"),
    "t_motor_per_particle_ms": Range(
        "motor time per particle", 1.0, 600_000.0, "ms", "a particle folds within minutes"
    ),
    "spool_diameter_mm": Range("spool diameter", 1.0, 1000.0, "mm", "a spool of a gearmotor"),
    "sma_force_n": Range("SMA force", 0.001, 1000.0, "N", "a shape-memory wire's pull"),
    "strap_resistance_ohm": Range("strap resistance", 0.1, 100_000.0, "ohm", "a strap's wire"),
    "counts_per_particle": Range(
        "counts per particle", 0.1, 1_000_000.0, "", "encoder counts a particle's thread takes"
    ),
}


def check_affine(matrix) -> np.ndarray:
    """(4, 4) float: a placement transform that is finite, affine (last row 0 0 0 1: no
    projection) and not degenerate (its 3x3 part neither flattens nor scales a model by more
    than 10^6 in volume); InputError otherwise."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4):
        raise InputError(f"a placement transform is a 4x4 matrix, got shape {m.shape}")
    if not np.isfinite(m).all():
        raise InputError("the placement transform has NaN or infinite entries")
    if not np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise InputError(
            f"the placement transform is projective (last row {m[3].tolist()}, not 0 0 0 1)"
        )
    volume = abs(np.linalg.det(m[:3, :3]))
    if not volume >= 1e-12:
        raise InputError("the placement transform is singular (it flattens the model)")
    singular = np.linalg.svd(m[:3, :3], compute_uv=False)
    if singular.min() < 1e-6 * singular.max():
        raise InputError(
            "the placement transform is degenerate (it squashes one direction a million times "
            "more than another)"
        )
    return m
