"""Driver operations over a Rig: discover, localize, fold one operation, unfold.

Every operation that powers the bus leaves it in data mode and the motor off,
also when it fails (``safely``): the controller does the same on its own after
any error it reports.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from chainfold.hardware.driver.localize import (
    ChainBroken,
    LocalizeMethod,
    Probe,
    Thresholds,
    expected_probes,
    make_algorithm,
    probe_batches,
    run_lockstep,
)
from chainfold.hardware.driver.onewire import search
from chainfold.hardware.driver.probe_heat import ProbePacer
from chainfold.hardware.driver.rig import ChainKnowledge, Rig
from chainfold.hardware.driver.switches import fold_latches
from chainfold.hardware.driver.timing import motor_duty, motor_ms_per_particle
from chainfold.hardware.errors import DeviceFault, EmergencyStopped
from chainfold.hardware.protocol import CURRENT_SAMPLE_MS, ErrorCode, Polarity
from chainfold.hardware.rom import DS2413_FAMILY, RomId
from chainfold.planner.mechanics.electrics import bus_current_range_ma, open_threshold_ma
from chainfold.planner.mechanics.profile import HardwareProfile

__all__ = [
    "safely",
    "discover",
    "localize",
    "LocalizeReport",
    "fold_operation",
    "FoldTiming",
    "unfold",
]


@contextmanager
def safely(rig: Rig) -> Iterator[None]:
    """On any error inside: motor and power off (best effort), then re-raise."""
    try:
        yield
    except BaseException:
        rig.controller.safe_off()
        raise


def discover(rig: Rig, on_step: Callable[[int, int], None] | None = None) -> list[list[RomId]]:
    """Search every bus; keeps the DS2413s (family 3A).

    Their latches count as unknown (a host before this one may have left some set), so
    the first operation that needs a rung writes it; nothing is written here.
    ``on_step(done, total)`` (optional) is called after each bus: buses searched, buses.
    """
    found = []
    for bus in range(rig.buses):
        if on_step is not None:
            on_step(bus, rig.buses)
        master = rig.master(bus)
        roms = [r for r in search(master) if r.family == DS2413_FAMILY]
        rig.bank.forget(roms)
        found.append(roms)
    if on_step is not None:
        on_step(rig.buses, rig.buses)
    rig.chains = [
        ChainKnowledge(rungs=roms, states=["S"] * max(len(roms) - 1, 0)) for roms in found
    ]
    return found


@dataclass(frozen=True)
class LocalizeReport:
    method: LocalizeMethod
    probes: int  # power cycles (each probes every bus at once)
    switch_writes: int
    time_ms: float  # device clock


def _probe(
    rig: Rig, tests: dict[int, Probe], power: bool = True, pacer: ProbePacer | None = None
) -> dict[int, float]:
    """One power phase probing every bus in ``tests``; each bus's current in mA.

    Every rung of a bus in ``tests`` gets its probe's latches, ``Latch(upper=rom in
    probe.upper, lower=rom in probe.lower)`` (True = node HIGH = PIO latch 0): only the
    rungs whose latches differ from what the switches hold are written, after one
    re-synchronising reset. ``power=False`` writes the latches and stops there.
    ``pacer`` (probe_heat): the phase waits, unpowered, until its straps may heat again.
    """
    for bus, probe in tests.items():
        order = rig.chains[bus].index
        changes = rig.bank.changes_from_idle(order, probe.upper, probe.lower)
        if changes:
            # the first reset re-synchronises the master after the last power phase
            rig.bank.write_many(rig.master(bus), dict(changes), resync=True)
    if not power:
        return {}
    polarity = [Polarity.POWER if bus in tests else Polarity.OFF for bus in range(rig.buses)]
    window = rig.settings.probe_power_ms
    # A strap unlocks after t_SMA of current: a probe stays well below (half the shortest
    # unlock time measured; the motor is off, so even an unlocked strap folds nothing).
    longest = max(window, rig.profile.t_sma_min_ms / 2)
    # The device clock before and after the power phase (read unpowered, so the straps do
    # not heat through the round trips): a phase shorter than the window was never cut
    # by the device's power-on limit, so its reading is good.
    before_ms = rig.controller.time_ms()
    high = [
        (bus, rom, side)
        for bus, probe in tests.items()
        for side, roms in (("upper", probe.upper), ("lower", probe.lower))
        for rom in roms
    ]
    if pacer is not None:
        cool = pacer.wait_ms(before_ms, pacer.last_on_ms or window, high)
        if cool > 0:
            rig.controller.wait(cool)
            before_ms = rig.controller.time_ms()
    while True:
        rig.controller.bus_power(polarity, window)
        try:
            currents = rig.controller.current_ma()
        except DeviceFault as fault:
            if fault.code != ErrorCode.POWER_LIMIT.value:
                raise
            currents = None  # the limit struck while the device sampled
        rig.controller.bus_data()
        after_ms = rig.controller.time_ms()
        if pacer is not None:  # the clock's own round trip is outside the power
            pacer.record(before_ms + pacer.clock_ms(rig.controller), after_ms, high)
        if currents is not None and after_ms - before_ms <= window:
            break
        before_ms = after_ms
        # The device's power-on limit may have ended the window before (or while) the
        # current was read (resends on a noisy line take time): the reading means
        # nothing, take it again, longer.
        if window >= longest:
            raise DeviceFault(
                f"the bus lost its power before its current could be read, even with a "
                f"{window:.0f} ms window: the line is too slow or too noisy to localize"
            )
        window = min(2 * window, longest)
    return {bus: currents[bus] for bus in tests}


def localize(
    rig: Rig,
    method: LocalizeMethod,
    progress: Callable[[str], None] | None = None,
    on_step: Callable[[int, int | None], None] | None = None,
) -> LocalizeReport:
    """Order every chain's rungs top to bottom by probing (``localize`` module).

    The buses probed together share each power phase (``probe_batches``: as many as the
    supply allows). Afterwards every rung is back to idle. A chain that does not order
    raises ``ChainBroken`` (the chains that did are kept, localized).
    ``on_step(probes, expected)`` (optional) is called after each probe; ``expected``
    is about the number the method needs (``expected_probes``, a mean over orders).
    Without it, ``progress`` hears the count every 25 probes.
    """
    if not rig.chains:
        discover(rig)
    buses = [b for b, c in enumerate(rig.chains) if len(c.rungs) > 1]
    batches, group_size = probe_batches(rig.profile, buses)
    thresholds = Thresholds(open_ma=rig.settings.threshold_ma(rig.profile))
    rungs = [len(rig.chains[b].rungs) for b in buses]
    expected = len(batches) * expected_probes(method, rungs, group_size)
    start_ms, start_writes = rig.controller.time_ms(), rig.bank.writes
    count = 0
    pacer = ProbePacer(rig.profile)  # no strap past a quarter of its unlock heat

    def probe(tests: dict[int, Probe]) -> dict[int, float]:
        nonlocal count
        count += 1
        if progress is not None and on_step is None and count % 25 == 0:
            progress(f"localizing: {count} probes so far")
        currents = _probe(rig, tests, pacer=pacer)
        if on_step is not None:
            on_step(count, expected)
        return currents

    orders: dict[int, list[RomId]] = {}
    broken: list[ChainBroken] = []
    with safely(rig):
        for batch in batches:
            algorithms = {
                b: make_algorithm(method, rig.chains[b].rungs, thresholds, group_size)
                for b in batch
            }
            try:
                orders.update(run_lockstep(algorithms, probe))
            except ChainBroken as error:
                broken.append(error)
        _probe(rig, {b: Probe() for b in buses}, power=False)  # every rung back to idle
        for bus, chain in enumerate(rig.chains):
            if bus in orders:
                chain.rungs = orders[bus]
            chain.localized = bus in orders or bus not in buses
    if broken:
        raise broken[0] if len(broken) == 1 else ChainBroken("; ".join(map(str, broken)))
    return LocalizeReport(
        method, count, rig.bank.writes - start_writes, rig.controller.time_ms() - start_ms
    )


@dataclass(frozen=True)
class FoldTiming:
    """One fold operation: N particles per chain, k switch writes, device-clock duration."""

    particles: int
    switches: int
    time_ms: float
    encoder: int
    warnings: tuple[str, ...] = ()


def fold_operation(
    rig: Rig, folds: dict[int, list[tuple[int, str]]], edge_length: float | None = None
) -> FoldTiming:
    """Fold particles (index, side) of every chain in one operation (one reset per bus).

    ``edge_length`` is the plan's l: without a calibration a particle takes the profile's
    counts for that edge, and the motor time follows the counts (the motor's speed is
    fixed in counts per ms). Every chain folds the same number n of particles (one
    spool); a chain may fold 'L' and 'R' particles together.

    The steps (docs/protocol.md "A fold operation"):

    1. reset, write the run's latches (``fold_latches``: a node HIGH only as the feeding
       node of a folder, every other one LOW; each write is read back);
    2. ``BUS POWER P..`` for t_SMA + the dead-centre run's timeout + margin
       (``HardwareProfile.power_request_ms``);
    3. ``CURRENT``: each bus must draw what its n straps draw (``_check_heating``): fewer
       or more stops the run before the motor turns;
    4. ``WAIT`` the rest of t_SMA: the straps unlock;
    5. ``MOTOR FOLD`` until every folder's hinge is past dead centre (the chain's thread
       is shared by its n folders: n times a particle's dead-centre counts), then
       ``BUS DATA``: the straps' work is done, they cool;
    6. ``MOTOR FOLD`` to the full target with the power off: the thread folds the rest;
    7. the encoder must reach the target within ``counts_tolerance`` per particle (and the
       dead-centre run its target exactly).
    """
    counts = {len(v) for v in folds.values()}
    if len(counts) != 1 or len(folds) != rig.buses:
        raise DeviceFault("every chain must fold the same number of particles in one operation")
    n = counts.pop()
    settings, profile = rig.settings, rig.profile
    cpp = rig.counts_per_particle(edge_length)
    rig.counts_in_use = cpp
    # the edge a particle of cpp counts has (calibrated counts included): the profile's
    # dead-centre rule and motor time follow from it
    edge = cpp / profile.counts_per_particle * profile.measured_edge_mm
    t_mot = motor_ms_per_particle(profile, settings.motor_speed) * cpp / profile.counts_per_particle
    t_sma = rig.calibration.t_sma_ms
    power_ms = profile.power_request_ms(n, t_mot, t_sma, edge)
    if power_ms > rig.info.max_power_ms:
        raise DeviceFault(
            f"folding {n} particles per chain needs {power_ms:.0f} ms of power, "
            f"the device allows {rig.info.max_power_ms:.0f} ms"
        )
    if power_ms > profile.power_on_limit_ms:
        raise DeviceFault(
            f"folding {n} particles per chain needs {power_ms:.0f} ms of power, the straps "
            f"survive {profile.power_on_limit_ms:.0f} ms (their heat limit): fold fewer "
            "particles per run"
        )
    for bus, chain_folds in folds.items():
        if len({p for p, _ in chain_folds}) != len(chain_folds):
            raise DeviceFault(f"chain {bus}: a particle is named twice in one operation")
        if any(side not in ("L", "R") for _, side in chain_folds):
            raise DeviceFault(f"chain {bus}: a fold is 'L' or 'R', got {chain_folds}")
    duty = motor_duty(profile, settings.motor_speed)
    start_ms, start_writes = rig.controller.time_ms(), rig.bank.writes
    # The chain's n folders share its thread: n dead-centre shares, then n particles' counts
    # (whole encoder counts, rounded up: a particle folds only at its full counts)
    start = rig.thread_counts
    past_dead_centre = math.ceil(start + n * profile.dead_centre_counts_for_edge(edge) - 1e-9)
    target = math.ceil(start + n * cpp - 1e-9)
    warnings: list[str] = []
    with safely(rig):
        for bus in range(rig.buses):
            chain = rig.chains[bus]
            writes = fold_latches(chain.rungs, dict(folds[bus]), rig.bank.known)
            # the one reset of the operation (re-synchronises the master), then the writes
            rig.bank.write_many(rig.master(bus), writes, resync=True)
        rig.controller.bus_power([Polarity.POWER] * rig.buses, power_ms)
        _check_heating(rig, folds, rig.controller.current_ma())
        # the straps heat through the current's sample too: t_SMA of current in all
        rig.controller.wait(max(t_sma - CURRENT_SAMPLE_MS, 0.0))
        # short of dead centre is a fault, however little: unpowered, the strap relocks
        dead_centre_timeout = profile.dead_centre_timeout_ms(n, t_mot, edge)
        encoder = _motor_to(rig, past_dead_centre, dead_centre_timeout, duty, 0, warnings)
        rig.controller.bus_data()
        if encoder < target:
            timeout = profile.motor_timeout_ms(n, t_mot)
            encoder = _motor_to(rig, target, timeout, duty, n, warnings)
    # the next run starts from where the encoder is (a slipping encoder then asks for more
    # thread, never less)
    rig.thread_counts = float(encoder)
    rig.encoder = encoder
    for bus, chain_folds in folds.items():
        for p, side in chain_folds:
            rig.chains[bus].states[p] = side
    time_ms = rig.controller.time_ms() - start_ms
    return FoldTiming(n, rig.bank.writes - start_writes, time_ms, encoder, tuple(warnings))


def _motor_to(
    rig: Rig, target: int, timeout_ms: float, duty: float, n: int, warnings: list[str]
) -> int:
    """Wind to ``target`` counts; returns the encoder. A stall or timeout short of it by at
    most ``counts_tolerance`` for each of ``n`` particles is a warning, more a DeviceFault."""
    try:
        reply = rig.controller.motor_fold(target, timeout_ms, duty)
        return int(reply.field_map()["enc"])
    except EmergencyStopped:
        raise
    except DeviceFault as fault:
        encoder = _stalled_at(fault)
        if encoder is None or target - encoder > rig.profile.counts_tolerance * n:
            raise DeviceFault(
                f"motor stopped at {encoder if encoder is not None else '?'} of {target} "
                f"encoder counts ({fault.code}): a strap did not unlock, the thread is "
                "jammed or the encoder slips",
                fault.code,
            ) from None
        warnings.append(f"motor stalled {target - encoder} counts short of {target} (accepted)")
        return encoder


def _check_heating(rig: Rig, folds: dict[int, list[tuple[int, str]]], currents) -> None:
    """Each bus must draw what its planned straps draw (``heating_bounds_ma``).

    Fewer: a rung lost its latches (it reset: with every node back to LOW it can only
    cancel a fold). More: a strap heats that the plan did not ask for. Either way the run
    stops before the motor turns: a DeviceFault, ``safely`` turns the power off, and the
    bus's latches count as unknown, so the next operation writes every rung of it. A run
    that passes leaves its per-strap current as the bus's reference for the next runs.
    """
    for bus, chain_folds in folds.items():
        planned = len(chain_folds)
        margin = rig.settings.threshold_ma(rig.profile)
        low, high = heating_bounds_ma(rig.profile, planned, rig.strap_ma.get(bus), margin)
        drawn = currents[bus]
        if low <= drawn <= high:
            if planned:
                rig.strap_ma[bus] = drawn / planned
            continue
        rig.bank.forget(rig.chains[bus].rungs)  # what the switches hold is not known now
        rig.strap_ma.pop(bus, None)
        what = (
            "fewer straps heat than planned (a switch lost its latches?)"
            if drawn < low
            else "another strap heats (a switch holds a latch it was not given?)"
        )
        raise DeviceFault(
            f"chain {bus} draws {drawn:.0f} mA with power on, its {planned} folding strap(s) "
            f"{low:.0f}..{high:.0f} mA: {what}; power is off, the motor did not run"
        )


def heating_bounds_ma(
    profile: HardwareProfile,
    planned: int,
    reference_ma: float | None = None,
    margin_ma: float | None = None,
) -> tuple[float, float]:
    """(low, high) bus current in mA that ``planned`` heating straps may draw.

    From the profile alone (``electrics.bus_current_range_ma``): n times the least one
    strap draws (``supply_min_v``, +tolerance) to n times the most (``sma_voltage_v``,
    -tolerance), widened by ``margin_ma`` (default half the least, ``open_threshold_ma``).
    Over the whole supply
    range that tells n from n - 1 only for n = 1 (least / most = 162 / 311 mA), so with a
    ``reference_ma`` (one strap's current measured on this bus in an earlier run, at the
    same supply) the bounds narrow where they can: a strap draws within q = (1 + t) /
    (1 - t) of the reference either way (t the resistance tolerance; the supply is
    taken as steady within a session), so n - 1 straps draw at most (n - 1) q I_ref, n at
    least n I_ref / q, n + 1 at least (n + 1) I_ref / q; the low bound rises to the
    midpoint of the first pair where they do not overlap (n <= 3 at t = 0.1), the high
    bound falls to the midpoint of the second (n <= 2).

    >>> p = HardwareProfile()
    >>> [round(x) for x in heating_bounds_ma(p, 2)]
    [243, 703]
    >>> [round(x) for x in heating_bounds_ma(p, 2, 280.0)]
    [400, 686]
    """
    least, most = bus_current_range_ma(profile, planned)
    margin = open_threshold_ma(profile) if margin_ma is None else margin_ma
    low, high = least - margin, most + margin
    if reference_ma is not None and planned >= 1:
        t = profile.strap_resistance_tolerance
        q = (1 + t) / (1 - t)
        fewer, full = (planned - 1) * q * reference_ma, planned * reference_ma / q
        if fewer < full:
            low = max(low, (fewer + full) / 2)
        full_most, more = planned * q * reference_ma, (planned + 1) * reference_ma / q
        if full_most < more:
            high = min(high, (full_most + more) / 2)
    return low, high


def _stalled_at(fault: DeviceFault) -> int | None:
    if fault.code not in (ErrorCode.STALL.value, ErrorCode.TIMEOUT.value):
        return None
    try:
        return int(fault.values["enc"])
    except (KeyError, ValueError):
        return None


def unfold(rig: Rig) -> float:
    """Release the threads: every particle straightens. Returns the device-clock ms.

    The release is sized by the larger of what this process folded and what the
    device's encoder says is wound (a new process knows only the encoder), and never
    below the longest chain, so a release always has time to reach the end stop.
    """
    known = max((sum(s != "S" for s in c.states) for c in rig.chains), default=0)
    wound = math.ceil(max(rig.controller.encoder(), 0) / rig.profile.counts_per_particle)
    folded = max(known, wound, max((c.particles for c in rig.chains), default=1))
    # The paper's unfolding figure (168 ms for three particles) rests on the same slips as
    # its nominal motor time (docs/mechanics.md): the release is given the measured motor
    # time per particle, the most the same motor and thread can need
    per_particle = rig.profile.t_motor_per_particle_ms
    if rig.counts_in_use is not None:  # the thread released per particle scales like it
        per_particle *= max(1.0, rig.counts_in_use / rig.profile.counts_per_particle)
    timeout = math.ceil(rig.profile.motor_timeout_ms(max(folded, 1), per_particle))
    start_ms = rig.controller.time_ms()
    with safely(rig):
        rig.controller.motor_release(timeout)
    rig.thread_counts, rig.encoder = 0.0, 0
    for chain in rig.chains:
        chain.states = ["S"] * chain.particles
    return rig.controller.time_ms() - start_ms
