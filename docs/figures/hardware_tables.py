"""Generate the computed tables of docs/hardware.md from the code, so that they cannot drift.

    .venv/bin/python docs/figures/hardware_tables.py            # rewrite the tables
    .venv/bin/python docs/figures/hardware_tables.py --check    # exit 1 if one is stale

Each table sits in docs/hardware.md between ``<!-- BEGIN generated:NAME -->`` and
``<!-- END generated:NAME -->``. Every figure comes from the profile
(``planner/mechanics/profile.py``), the strap circuit's arithmetic (``electrics``) and the
strap's heat model (``thermal``); the few datasheet figures the profile does not hold are
the named constants below, each with its source. The measured tables (``<!-- BEGIN
measured:NAME -->``: localization and fold times) are not computed here:
``python3 dev.py bench localize`` measures and writes them.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from chainfold.planner.mechanics import electrics, thermal
from chainfold.planner.mechanics.profile import HardwareProfile

sys.path.insert(0, str(Path(__file__).resolve().parent))  # generated_blocks.py, beside
import generated_blocks  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "hardware.md"

#: DS2413 datasheet, "Input Load Current" of the IO pin at V(IO) = 28 V: 400 uA typical,
#: 950 uA maximum, linear above 10 V. Taken proportional to the bus voltage through zero
#: (an assumption: it is what "linear" allows at most; the datasheet gives no 20 V figure).
IO_LOAD_UA_AT_28V = (400.0, 950.0)
#: The rung's rail bleeder (docs/hardware.md "Bill of materials"): 470 kOhm from the rail
#: to ground, at the rail's V_bus - V_zener.
BLEEDER_OHM = 470e3
#: Gate pull-up of each half-bridge (10 kOhm to the rail): drawn only while its PIO is 0.
PULL_UP_OHM = 10e3
#: Zener voltage at its test current, 1N5339B datasheet: 5.32 / 5.6 / 5.88 V (+-5 %).
ZENER_V_RANGE = (5.32, 5.88)
#: The chain lengths the page reports.
CHAINS_N = (30, 84, 160)
#: A probe's power window, as the host holds it: BUS POWER, CURRENT (2 ms sample), BUS DATA.
PROBE_ON_MS = (2.0, 5.0, 10.0, 20.0, 50.0)


def _profile() -> HardwareProfile:
    return HardwareProfile()


def strap_current_table() -> str:
    """Current, steady heat and unlock time of one strap over the supply and the tolerance."""
    p = _profile()
    r, tol = p.strap_resistance_ohm, p.strap_resistance_tolerance
    rows = [
        "| bus V | R_strap | I (mA) | h_inf | t_unlock from cold (ms) |",
        "| ---: | --- | ---: | ---: | ---: |",
    ]
    for v in (p.supply_min_v, 18.0, p.sma_voltage_v):
        for label, factor in ((f"-{tol:.0%}", 1 - tol), ("nominal", 1.0), (f"+{tol:.0%}", 1 + tol)):
            i = electrics.strap_current_ma(p, v, r * factor)
            h_inf = float(thermal.steady_heat(p, i))
            t = thermal.unlock_time_ms(p, i)
            t_text = "never (h_inf < 1)" if math.isinf(t) else f"{t:.0f}"
            rows.append(
                f"| {v:g} | {label} ({r * factor:.2f} Ohm) | {i:.1f} | {h_inf:.2f} | {t_text} |"
            )
    return "\n".join(rows)


def thresholds_table() -> str:
    """The localization thresholds and the inequalities they rest on."""
    p = _profile()
    r, tol = p.strap_resistance_ohm, p.strap_resistance_tolerance
    least, most = electrics.strap_current_range_ma(p)
    rows = ["| quantity | arithmetic | value |", "| --- | --- | ---: |"]
    rows.append(
        f"| least one-strap current I_least | {p.supply_min_v:g} V, +{tol:.0%}: "
        f"({p.supply_min_v:g} - {p.zener_v:g} - {p.diode_drop_v:g}) / "
        f"({r * (1 + tol):.2f} + 2 x {p.switch_on_ohm:g}) | {least:.1f} mA |"
    )
    rows.append(
        f"| most one-strap current I_most | {p.sma_voltage_v:g} V, -{tol:.0%}: "
        f"({p.sma_voltage_v:g} - {p.zener_v:g} - {p.diode_drop_v:g}) / "
        f"({r * (1 - tol):.2f} + 2 x {p.switch_on_ohm:g}) | {most:.1f} mA |"
    )
    rows.append(
        f"| 0 vs I threshold | {electrics.OPEN_FRACTION:g} x I_least | "
        f"{electrics.open_threshold_ma(p):.1f} mA |"
    )
    factor = electrics.EXTRA_STRAP_FACTOR
    for v in (p.supply_min_v, p.sma_voltage_v):
        lo = electrics.strap_current_ma(p, v, r * (1 + tol))
        hi = electrics.strap_current_ma(p, v, r * (1 - tol))
        holds = "holds" if 2 * lo > factor * hi else "FAILS"
        rows.append(
            f"| I vs 2I at {v:g} V | 2 x {lo:.1f} = {2 * lo:.1f} mA vs "
            f"{factor:g} x {hi:.1f} = {factor * hi:.1f} mA | {holds} |"
        )
    holds = "holds" if 2 * least > factor * most else "fails"
    rows.append(
        f"| I vs 2I across 15-20 V (one fixed threshold) | 2 x {least:.1f} = {2 * least:.1f} mA "
        f"vs {factor:g} x {most:.1f} = {factor * most:.1f} mA | {holds} |"
    )
    ratio = (r * (1 - tol) + 2 * p.switch_on_ohm) / (r * (1 + tol) + 2 * p.switch_on_ohm)
    rows.append(
        f"| second strap / baseline strap, same V, worst | "
        f"({r * (1 - tol):.2f} + 0.1) / ({r * (1 + tol):.2f} + 0.1) | {ratio:.3f} (needs > 0.5) |"
    )
    return "\n".join(rows)


def power_table() -> str:
    """What the rung's parts and one bus carry at the most current."""
    p = _profile()
    least, most = electrics.strap_current_range_ma(p)
    nominal = electrics.strap_current_ma(p)
    rows = ["| part | worst case | value |", "| --- | --- | ---: |"]
    rows.append(
        f"| zener, two straps fed | 2 x {nominal:.0f} mA x {p.zener_v:g} V (nominal) | "
        f"{2 * nominal / 1000 * p.zener_v:.2f} W |"
    )
    rows.append(
        f"| zener, two straps fed, worst | 2 x {most:.0f} mA x {ZENER_V_RANGE[1]:g} V | "
        f"{2 * most / 1000 * ZENER_V_RANGE[1]:.2f} W |"
    )
    rows.append(
        f"| diode | {most:.0f} mA x 0.8 V (V_F of a 1 A rectifier at 0.3 A) | "
        f"{most / 1000 * 0.8:.2f} W |"
    )
    rows.append(
        f"| MOSFET, conducting (a node serves one particle: one strap at a time) | "
        f"({most:.0f} mA)^2 x {p.switch_on_ohm:g} Ohm | "
        f"{(most / 1000) ** 2 * p.switch_on_ohm * 1000:.1f} mW |"
    )
    rows.append(
        f"| strap wire | ({nominal:.0f} mA)^2 x {p.strap_resistance_ohm:g} Ohm | "
        f"{(nominal / 1000) ** 2 * p.strap_resistance_ohm:.2f} W |"
    )
    per_bus = int(math.floor(p.sense_max_ma / most + 1e-9))
    rows.append(
        f"| straps per bus within the current sense | {p.sense_max_ma:.0f} mA / {most:.0f} mA | "
        f"{per_bus} |"
    )
    for chains in (4, 24):
        rows.append(
            f"| straps per bus, {chains} buses on the {p.supply_current_a:g} A supply | "
            f"min(sense, {p.supply_current_a:g} A / ({chains} x {most:.0f} mA)) | "
            f"{electrics.max_particles_per_chain(p, chains)} |"
        )
    return "\n".join(rows)


def quiescent_table() -> str:
    """Each bus's current in power mode with every latch idle (no strap conducts)."""
    p = _profile()
    v = p.sma_voltage_v
    rail = v - p.zener_v
    bleed_ma = rail / BLEEDER_OHM * 1000.0
    typ_ma, max_ma = (ua / 1000.0 * v / 28.0 for ua in IO_LOAD_UA_AT_28V)
    threshold = electrics.open_threshold_ma(p)
    rows = [
        f"| N | rungs | DS2413 IO at {v:g} V, typ / max | bleeders | idle current typ / max "
        f"| vs the {threshold:.0f} mA 0-vs-I threshold |",
        "| ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for n in CHAINS_N:
        rungs = n + 1
        lo, hi = rungs * (typ_ma + bleed_ma), rungs * (max_ma + bleed_ma)
        verdict = "below" if hi < threshold else "**can exceed it**"
        rows.append(
            f"| {n} | {rungs} | {rungs * typ_ma:.1f} / {rungs * max_ma:.1f} mA | "
            f"{rungs * bleed_ma:.1f} mA | {lo:.1f} / {hi:.1f} mA | {verdict} |"
        )
    return "\n".join(rows)


def probe_heat_table() -> str:
    """Peak heat of a strap that conducts in every probe of a search, from the thermal model.

    A probe holds power ``on`` ms; between two probes of the same search the host pays the
    re-synchronising reset (t_setup) and two switch writes (the old candidate back to idle,
    the new one set). The strap starts cold and conducts at the most current in each of
    ``probes`` probes; the table gives its heat at the end of the last (the peak).
    """
    p = _profile()
    most = electrics.strap_current_range_ma(p)[1]
    gap = p.t_reset_ms + 2 * p.t_config_ms
    rows = [
        "| power per probe (ms) | probe period (ms) | peak heat after 40 probes | "
        "after 160 probes | steady state | below 0.25 |",
        "| ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for on in PROBE_ON_MS:
        h, peaks = 0.0, {}
        for k in range(1, 161):
            h = float(thermal.heat_after(h, most, on, p))
            peaks[k] = h
            h = float(thermal.heat_after(h, 0.0, gap, p))
        h_inf = float(thermal.steady_heat(p, most))
        rise = h_inf * -math.expm1(-on / p.strap_tau_ms)
        steady = rise / -math.expm1(-(on + gap) / p.strap_tau_ms)
        rows.append(
            f"| {on:g} | {on + gap:g} | {peaks[40]:.3f} | {peaks[160]:.3f} | {steady:.3f} | "
            f"{'yes' if steady < 0.25 else '**no**'} |"
        )
    return "\n".join(rows)


TABLES = {
    "strap-current": strap_current_table,
    "thresholds": thresholds_table,
    "power": power_table,
    "quiescent": quiescent_table,
    "probe-heat": probe_heat_table,
}


def replace_block(text: str, name: str, body: str) -> str:
    """``text`` with the generated block ``name`` replaced by ``body``."""
    return generated_blocks.replace_block(text, name, body, "docs/hardware.md")


def main(argv=None) -> int:
    return generated_blocks.run(DOC, TABLES, __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(main())
