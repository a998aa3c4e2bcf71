"""The strap's heat: a first-order lumped model of the SMA wire, from the profile.

``h`` is the strap's heat fraction: 0 cold (ambient), 1.0 the transition (the strap
unlocks its hinge). Joule heat goes in as I^2, the wire loses heat to the air in
proportion to h:

    dh/dt = a (I / I_ref)^2 - h / tau,   exactly:  h(t + dt) = h_inf + (h - h_inf) e^(-dt/tau),
    h_inf = a tau (I / I_ref)^2.

``a`` is calibrated so that from cold at I_ref (``sma_current_ref_ma``, the paper's
280 mA at 20 V) h reaches 1 at ``t_sma_min_ms`` (the paper's 421 ms):
a tau = 1 / (1 - e^(-t_min / tau)). With tau = ``strap_tau_ms`` (1000 ms) that is
h_inf(280 mA) = 2.910: a strap left on at 280 mA heads for three times its transition
heat, so the power phase ends once the hinges are past dead centre
(docs/mechanics.md "SMA heat"). Every function takes numpy arrays (broadcast) or
floats; times in ms, currents in mA, energy in mJ.
"""

from __future__ import annotations

import math

import numpy as np

from chainfold.planner.mechanics.profile import HardwareProfile

__all__ = [
    "cooling_wait_ms",
    "heat_after",
    "heat_figures",
    "heat_rate_per_ms",
    "max_power_on_ms",
    "min_unlock_current_ma",
    "relock_time_ms",
    "steady_heat",
    "unlock_energy_mj",
    "unlock_time_ms",
]


def heat_rate_per_ms(profile: HardwareProfile) -> float:
    """``a`` in 1/ms: the heating rate at I_ref that reaches h = 1 at ``t_sma_min_ms``.

    >>> round(heat_rate_per_ms(HardwareProfile()) * 1000, 3)  # 1 / (1 - e^-0.421) / 1 s
    2.91
    """
    tau = profile.strap_tau_ms
    return float(1.0 / (tau * -np.expm1(-profile.t_sma_min_ms / tau)))


def steady_heat(profile: HardwareProfile, current_ma):
    """h_inf = a tau (I / I_ref)^2: the heat a strap settles at on ``current_ma``.

    >>> round(float(steady_heat(HardwareProfile(), 280.0)), 3)
    2.91
    >>> steady_heat(HardwareProfile(), np.array([0.0, 140.0])).round(3).tolist()
    [0.0, 0.728]
    """
    ratio = np.asarray(current_ma, dtype=float) / profile.sma_current_ref_ma
    return heat_rate_per_ms(profile) * profile.strap_tau_ms * ratio**2


def heat_after(h, current_ma, dt_ms, profile: HardwareProfile):
    """The heat fraction after ``dt_ms`` on ``current_ma`` from heat ``h`` (exact step).

    >>> p = HardwareProfile()
    >>> round(float(heat_after(0.0, 280.0, 421.0, p)), 6)  # from cold: unlocks at t_SMA,min
    1.0
    >>> heat_after(np.array([1.0, 0.4]), 0.0, 1000.0, p).round(4).tolist()  # cooling: / e
    [0.3679, 0.1472]
    """
    h_inf = steady_heat(profile, current_ma)
    decay = np.exp(-np.asarray(dt_ms, dtype=float) / profile.strap_tau_ms)
    return h_inf + (np.asarray(h, dtype=float) - h_inf) * decay


def cooling_wait_ms(h, current_ma, on_ms, limit, profile: HardwareProfile) -> float:
    """How long (ms) a strap at heat ``h`` must cool, unpowered, so that ``on_ms`` more on
    ``current_ma`` leave it at most at ``limit``; 0 when it may go on at once, inf when one
    phase alone passes the limit. From heat_after: h e^(-(g + t)/tau) + h_inf (1 -
    e^(-t/tau)) <= limit.

    >>> p = HardwareProfile()
    >>> cooling_wait_ms(0.0, 280.0, 10.0, 0.25, p)  # a cold strap: no wait
    0.0
    >>> round(cooling_wait_ms(0.24, 280.0, 10.0, 0.25, p))  # warm: cool first
    72
    >>> cooling_wait_ms(0.0, 280.0, 200.0, 0.25, p)  # too long a phase for the limit
    inf
    """
    tau = profile.strap_tau_ms
    decay = math.exp(-float(on_ms) / tau)
    rise = float(steady_heat(profile, current_ma)) * (1.0 - decay)
    if rise > limit:
        return math.inf
    if h <= 0.0 or h * decay + rise <= limit:
        return 0.0
    if rise == limit:
        return math.inf
    return tau * math.log(h * decay / (limit - rise))


def _time_to(profile: HardwareProfile, current_ma, target: float, h_from=0.0):
    """Time (ms) from heat ``h_from`` to ``target`` on ``current_ma``; inf if never reached."""
    h_inf = steady_heat(profile, current_ma)
    h0 = np.asarray(h_from, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = profile.strap_tau_ms * np.log((h_inf - h0) / (h_inf - target))
    t = np.where(h_inf > target, np.maximum(t, 0.0), np.inf)
    t = np.where(h0 >= target, 0.0, t)
    return t if t.ndim else float(t)


def unlock_time_ms(profile: HardwareProfile, current_ma, h_from=0.0):
    """t_SMA(I): time (ms) from heat ``h_from`` (default cold) until the strap unlocks
    (h = 1); inf when h_inf <= 1 (the current can never unlock it).

    >>> p = HardwareProfile()
    >>> round(unlock_time_ms(p, 280.0), 3)
    421.0
    >>> unlock_time_ms(p, np.array([200.0, 311.0, 150.0])).round().tolist()
    [1119.0, 326.0, inf]
    """
    return _time_to(profile, current_ma, 1.0, h_from)


def min_unlock_current_ma(profile: HardwareProfile) -> float:
    """The least current that ever unlocks a strap: h_inf = 1 at I_ref / sqrt(h_inf(I_ref)).

    >>> round(min_unlock_current_ma(HardwareProfile()), 1)
    164.1
    """
    ref = profile.sma_current_ref_ma
    return ref / float(np.sqrt(steady_heat(profile, ref)))


def relock_time_ms(profile: HardwareProfile, h_from):
    """Time (ms) a strap at heat ``h_from`` takes, unpowered, to cool below
    ``strap_relock_fraction`` (its hinge locks again): tau ln(h / h_relock), 0 below it.

    >>> round(relock_time_ms(HardwareProfile(), 1.0))  # tau ln(1 / 0.4)
    916
    >>> relock_time_ms(HardwareProfile(), np.array([0.2, 2.6])).round().tolist()
    [0.0, 1872.0]
    """
    h = np.asarray(h_from, dtype=float)
    relock = profile.strap_relock_fraction
    with np.errstate(divide="ignore"):
        t = profile.strap_tau_ms * np.log(np.maximum(h, relock) / relock)
    return t if t.ndim else float(t)


def max_power_on_ms(profile: HardwareProfile, current_ma):
    """The longest power phase (ms) a cold strap survives on ``current_ma``: the time to
    ``strap_max_heat_fraction``; inf when it settles below that.

    >>> p = HardwareProfile()
    >>> round(max_power_on_ms(p, 280.0))  # -tau ln(1 - 2.6 / 2.910)
    2239
    >>> max_power_on_ms(p, 250.0)
    inf
    """
    return _time_to(profile, current_ma, profile.strap_max_heat_fraction)


def unlock_energy_mj(profile: HardwareProfile, current_ma):
    """Energy (mJ) the strap's wire turns to heat from cold until it unlocks:
    I^2 R_strap t_SMA(I); inf when it never unlocks.

    >>> round(unlock_energy_mj(HardwareProfile(), 280.0))  # 0.28^2 * 48.83 * 421
    1612
    """
    i_a = np.asarray(current_ma, dtype=float) / 1000.0
    energy = i_a**2 * profile.strap_resistance_ohm * unlock_time_ms(profile, current_ma)
    return energy if np.ndim(energy) else float(energy)


def heat_figures(profile: HardwareProfile) -> dict:
    """The strap's heat figures of ``profile`` (docs/mechanics.md "SMA heat"), at the
    least, the nominal and the most current a strap draws (planner.mechanics.electrics):
    t_SMA(I), the energy per unlock, the longest power phase it survives; the relock time
    from the unlock heat and from the heat limit, and the least current that unlocks.
    A time that is never reached (the strap settles below it) is None."""
    from chainfold.planner.mechanics import electrics  # it imports the profile, as we do

    def finite(value) -> float | None:
        value = float(value)
        return value if np.isfinite(value) else None

    least, most = electrics.strap_current_range_ma(profile)
    nominal = electrics.strap_current_ma(profile)
    currents = {"least": least, "nominal": nominal, "most": most}
    return {
        "heat_rate_per_s": heat_rate_per_ms(profile) * 1000.0,
        "steady_heat_at_ref": float(steady_heat(profile, profile.sma_current_ref_ma)),
        "min_unlock_current_ma": min_unlock_current_ma(profile),
        "relock_after_unlock_ms": float(relock_time_ms(profile, 1.0)),
        "relock_after_limit_ms": float(relock_time_ms(profile, profile.strap_max_heat_fraction)),
        "power_on_limit_ms": profile.power_on_limit_ms,
        "currents": {
            name: {
                "current_ma": i,
                "steady_heat": float(steady_heat(profile, i)),
                "unlock_ms": finite(unlock_time_ms(profile, i)),
                "unlock_energy_mj": finite(unlock_energy_mj(profile, i)),
                "max_power_on_ms": finite(max_power_on_ms(profile, i)),
            }
            for name, i in currents.items()
        },
    }
