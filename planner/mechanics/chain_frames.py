"""Partial-fold kinematics of many chain states at once, for statics.

The same rule as ``planner.lattice.kinematics.forward`` (docs/planning.md "Forward kinematics",
partial folds), batched over any leading axes so that statics can pose every
motor run of every chain in one pass. Points are complex numbers u + iv. A rung
is its right end B and the vector r = A - B to its left end; each particle maps
its entry rung (B, r) to its exit rung (B + r c, r e^{i s phi}) with s = +1 for
'L', -1 for 'R', 0 for 'S', and c a complex factor of s and phi alone.

A straight particle (an 'S', or an 'L'/'R' not folded yet) hangs plumb by default:
it is a parallelogram hinged at its corners, B' = B + (0, -l), a step that does not
turn with the rung (docs/mechanics.md "Hanging particles"). Statics only needs the
horizontal positions u and their derivatives, so it works on the *rotating chain*:
every position minus the plumb drops above it. The drops are vertical, so the
rotating chain has the true u everywhere; a straight particle's step is then 0 and
its centroid sits at B + r/2. With ``plumb=False`` (particles with corner stops) a
straight particle is the rigid square one edge along w, step -i, centroid (1 - i)/2.
"""

from __future__ import annotations

import numpy as np

from chainfold.planner.errors import InputError

FULL_FOLD_RAD = np.pi / 3

_SIGN = {"L": 1.0, "R": -1.0, "S": 0.0}


def fold_signs(folds) -> np.ndarray:
    """(K,) float: +1 for 'L', -1 for 'R', 0 for 'S'."""
    try:
        return np.array([_SIGN[f] for f in folds], dtype=np.float64)
    except KeyError as error:
        raise InputError(f"fold must be 'L', 'R' or 'S', got {error.args[0]!r}") from None


def step_factor(sign, rad):
    """Complex c with B' - B = r c, broadcast over ``sign`` and ``rad``.

    'S' (or phi = 0): c = -i (one l along w = rot(-90) r / l).
    'L': B' = B + rot(phi/2)(l w), so c = e^{i(phi/2 - 90 deg)}.
    'R': A' = A + rot(-phi/2)(l w), B' = A' - rot(-phi) r,
         so c = 1 + e^{-i(phi/2 + 90 deg)} - e^{-i phi}.
    """
    sign = np.asarray(sign, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    left = np.exp(1j * (rad / 2 - np.pi / 2))
    right = 1 + np.exp(-1j * (rad / 2 + np.pi / 2)) - np.exp(-1j * rad)
    return np.where(sign > 0, left, np.where(sign < 0, right, -1j))


def centroid_factor(sign, rad):
    """Complex g with the particle's area centroid at B + r g.

    The particle is the quad [A, B, B', A'] = B + r [1, 0, c, c + e^{i s phi}]; a
    fully folded one is its triangle, a straight one its square, so the particle's
    mass sits at the centroid of the plate it currently is.
    """
    sign = np.asarray(sign, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    c = step_factor(sign, rad)
    turn = np.exp(1j * sign * rad)
    quad = np.stack(np.broadcast_arrays(np.ones_like(c), np.zeros_like(c), c, c + turn), axis=-1)
    following = np.roll(quad, -1, axis=-1)
    cross = quad.real * following.imag - following.real * quad.imag  # (..., 4)
    area2 = cross.sum(axis=-1)
    return ((quad + following) * cross).sum(axis=-1) / (3.0 * area2)


def step_derivative(sign, rad):
    """dc/dphi of ``step_factor`` (0 for 'S'), broadcast over ``sign`` and ``rad``."""
    sign = np.asarray(sign, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    left = 0.5j * np.exp(1j * (rad / 2 - np.pi / 2))
    right = -0.5j * np.exp(-1j * (rad / 2 + np.pi / 2)) + 1j * np.exp(-1j * rad)
    return np.where(sign > 0, left, np.where(sign < 0, right, 0j))


def centroid_derivative(sign, rad):
    """dg/dphi of ``centroid_factor``: the derivative of the quad's area centroid.

    With vertices z_i and cross_i = Im(conj(z_i) z_{i+1}), g = sum (z_i + z_{i+1})
    cross_i / (3 sum cross_i); differentiated term by term (only B' and A' move).
    """
    sign = np.asarray(sign, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    c, dc = step_factor(sign, rad), step_derivative(sign, rad)
    turn = np.exp(1j * sign * rad)
    dturn = 1j * sign * turn
    z = np.stack(np.broadcast_arrays(np.ones_like(c), np.zeros_like(c), c, c + turn), axis=-1)
    dz = np.stack(np.broadcast_arrays(np.zeros_like(c), np.zeros_like(c), dc, dc + dturn), axis=-1)
    zn, dzn = np.roll(z, -1, axis=-1), np.roll(dz, -1, axis=-1)
    cross = (np.conj(z) * zn).imag
    dcross = (np.conj(dz) * zn + np.conj(z) * dzn).imag
    area2, darea2 = cross.sum(axis=-1), dcross.sum(axis=-1)
    num = ((z + zn) * cross).sum(axis=-1)
    dnum = ((dz + dzn) * cross + (z + zn) * dcross).sum(axis=-1)
    return (dnum * area2 - num * darea2) / (3.0 * area2**2)


def take_up_mm(edge_length, rad):
    """Thread taken up by one particle folded to ``rad``: x = l - |A' - A| = 2 l sin(phi/2).

    The collapsing edge is A' - A = i e^{i phi/2} (2 sin(phi/2) - 1) r for 'L' (the
    mirror image for 'R'), so it shortens from l at 0 to nothing at 60 degrees, and a
    full fold takes up exactly l of thread.
    """
    return 2.0 * edge_length * np.sin(np.asarray(rad, dtype=np.float64) / 2)


def take_up_rate_mm(edge_length, rad):
    """dx/dphi = l cos(phi/2) in mm per radian: never below l cos 30 deg on the swing."""
    return edge_length * np.cos(np.asarray(rad, dtype=np.float64) / 2)


def straight_factors(plumb: bool) -> tuple[complex, complex]:
    """(step, centroid) of a straight particle in the rotating chain, in units of r."""
    return (0j, 0.5 + 0j) if plumb else (-1j, 0.5 - 0.5j)


def particle_factors(sign, rad):
    """(turn, step, centroid) complex factors of particles at fold angles ``rad``.

    turn = e^{i s phi} (r_{k+1} = r_k turn), step = c (B_{k+1} = B_k + r_k c),
    centroid = g (the particle's centroid at B_k + r_k g); each broadcast over
    ``sign`` and ``rad``.
    """
    sign, rad = np.broadcast_arrays(np.asarray(sign, np.float64), np.asarray(rad, np.float64))
    return np.exp(1j * sign * rad), step_factor(sign, rad), centroid_factor(sign, rad)


def _state_table(plumb: bool) -> np.ndarray:
    """(3, 6) complex: turn, step, centroid for sign -1, 0, +1 straight, then fully folded,
    in the rotating chain (straight particles hanging plumb, or rigid)."""
    signs = np.array([-1.0, 0.0, 1.0, -1.0, 0.0, 1.0])
    rad = np.array([0.0, 0.0, 0.0, FULL_FOLD_RAD, 0.0, FULL_FOLD_RAD])
    table = np.stack(particle_factors(signs, rad))
    straight = np.array([True, True, True, False, True, False])
    step, centroid = straight_factors(plumb)
    table[1, straight] = step
    table[2, straight] = centroid
    return table


_STATE_TABLES = {True: _state_table(True), False: _state_table(False)}


def state_factors(sign, folded, plumb: bool = True):
    """(turn, step, centroid) of particles that are either straight or fully folded.

    sign : (..., K) float; folded : (..., K) bool (ignored where sign is 0). A table
    look-up, so that statics can pose thousands of chain states cheaply. The factors
    are those of the rotating chain (module docstring): with ``plumb`` a straight
    particle's step is 0.
    """
    sign, folded = np.broadcast_arrays(np.asarray(sign), np.asarray(folded, dtype=bool))
    code = (sign + 1).astype(np.int64) + 3 * folded
    table = _STATE_TABLES[bool(plumb)]
    return table[0][code], table[1][code], table[2][code]


def frames_from_factors(turn, step, b0: complex, r0: complex):
    """Every rung ``(b, r)``, each (..., K + 1) complex, from per-particle factors (..., K)."""
    lead = np.shape(turn)[:-1]
    ones = np.ones(lead + (1,), dtype=np.complex128)
    r = r0 * np.concatenate([ones, np.cumprod(turn, axis=-1)], axis=-1)
    b = b0 + np.concatenate([np.zeros_like(ones), np.cumsum(r[..., :-1] * step, axis=-1)], axis=-1)
    return b, r


def bracket(start, edge_length: float) -> tuple[complex, complex]:
    """(b0, r0) of the bracket rung: B = S0 - (l/2, 0), r = (l, 0)."""
    s0 = complex(float(start[0]), float(start[1]))
    return s0 - edge_length / 2, complex(edge_length, 0.0)
