"""Warnings in plain words with what to change, grouped across chains; cautions before slow
settings; the model's size line.

Pure, so the wording is tested without a browser. The planner's warnings
(planner.display.chain_plans, .regions, .fidelity) and the fold analysis's problems
(planner.mechanics.analysis) are Notices (planner/notices.py): texts that carry their
kind (``code``) and figures (``fields``). They are grouped by code, never by their
wording; each kind is worded once here with the setting that changes it (the fields'
names as the panels show them). A text of a kind the app does not word is shown as the
planner wrote it, so a new planner warning is never lost.

A kind whose fix names a setting is offered a fix only once a dry run has checked it
(planner.display.fix_check): ``advice_markdown`` with the check words the fix with its
figures ("Raise Particles per chain to 175: overflows 5 -> 0, front miss 66 -> 40 mm
(checked)"), or says that no checked fix was found and what to try.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from chainfold.planner.display.fix_check import CHECKED_KINDS, Figures, FixCheck, KindCheck, Trial
from chainfold.planner.display.summary import all_warnings
from chainfold.planner.notices import code_of
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = [
    "Advice",
    "advise",
    "advice_markdown",
    "checked_fix_text",
    "fix_groups",
    "kind_check_text",
    "warning_texts",
    "slow_settings_caution",
    "model_size_line",
    "SLOW_PARTICLES",
]

#: Chains × particles per chain above which a re-plan takes long enough to warn first
#: (on the 2-core development machine 130 chains × 160 particles of the building example
#: re-planned in about 3 s; the time grows with the particle count).
SLOW_PARTICLES = 20_000


@dataclass(frozen=True)
class Advice:
    """One kind of warning: what happened (plain words), what to change, which chains,
    and its notice code (None for a text the app does not word)."""

    what: str
    fix: str
    chains: tuple[int, ...] = ()
    code: str | None = None


@dataclass(frozen=True)
class _Kind:
    what: str  # format string over the notice's fields, aggregated over chains
    fix: str


#: Each kind the app words, by the planner's notice code (planner/notices.py CODES).
#: ``{chains}`` names the chains, ``{k_max}`` / ``{f_max}`` / ``{mm_max}`` are the largest
#: of the figures over them; every other field is the first notice's.
_KINDS = {
    "overflow": _Kind(
        "The curve of {chains} is longer than the chain: it needs up to {k_max} particles, "
        "a chain has {n}.",
        "Raise *Particles per chain* to {k_max} or more, or make the model shallower "
        "(*Depth scale*) or smaller (*Scale*).",
    ),
    "bridged": _Kind(
        "In the slice of {chains}, parts of the model float free of the wall (an overhang or "
        "a gap); they were joined to the wall so the chain can follow them.",
        "Keep *Fill: bridge* to show them joined, choose *relief* to fill everything down to "
        "the wall, or *solid* to leave them out.",
    ),
    "dropped": _Kind(
        "In the slice of {chains}, parts of the model float free of the wall and were left "
        "out (*Fill: solid*).",
        "Choose *Fill: bridge* or *relief* to show them.",
    ),
    "miss_thin": _Kind(
        "The particles of {chains} cannot show a feature thinner than a particle (a sheet or "
        "a sliver of the model): they miss the model's section there by up to {mm_max} mm.",
        "Use a shorter *Edge length* (smaller particles), or make the model larger (*Scale*, "
        "*Fit*); a thin sheet stays invisible.",
    ),
    "miss_erased": _Kind(
        "The chain of {chains} cannot trace a feature (the walk along the lattice never "
        "doubles back, so a fold-over is cut off): it misses the section by up to {mm_max} mm.",
        "Turn or move the model (*Rotate XYZ*, *Offset*) so the feature faces out, flatten it "
        "(*Depth scale*), or use a shorter *Edge length*.",
    ),
    "standoff": _Kind(
        "The bracket's standoff ({s:g} mm) is less than half the edge length: straight "
        "particles would swing into the wall.",
        "Set *Standoff (mm)* to {half:g} or more.",
    ),
    "not_folded": _Kind(
        "{chains} cannot be folded as planned ({status}).",
        "Fix the overflow first (see above): the fold needs every chain to fit.",
    ),
    "thread_force": _Kind(
        "Folding {chains} puts more thread force (up to {f_max} N) on the straps when they "
        "unlock than they release ({limit:.1f} N): too much weight hangs below the folding "
        "particle.",
        "Lower *Particles per chain* or *Particle mass (g)*; the force grows with the "
        "square of the particles hanging below (docs/mechanics.md).",
    ),
    "thread_strength": _Kind(
        "Folding {chains} pulls the thread with up to {f_max} N at the peak of a swing; it "
        "holds {limit:g} N.",
        "Fold in another order: the friction of the folded particles above a folder "
        "multiplies its pull (docs/mechanics.md); or lower *Particle mass (g)*.",
    ),
    "power_time": _Kind(
        "One motor run folds {n} particles per chain and needs {ms:.0f} ms of power; the "
        "device allows {max:.0f} ms.",
        "The fold schedule must fold fewer particles per run: lower *Particles per chain* "
        "or plan with a schedule of smaller runs.",
    ),
    "supply": _Kind(
        "A motor run heats {straps} straps on each of the {count} chains at once and draws "
        "{amps:.1f} A; the supply delivers {supply:g} A.",
        "Use fewer chains, or fold fewer particles per chain in each run (the fold schedule), "
        "or a hardware profile with a stronger supply (docs/mechanics.md).",
    ),
    "motor_load": _Kind(
        "The motor would pull {f:.1f} N, more than its {limit:g} N.",
        "Lower *Particle mass (g)* or *Particles per chain*.",
    ),
    "low_relief": _Kind(
        "The display stands out only {mm:.1f} mm ({ls:.1f} l) beyond straight chains: "
        "hardly anything of the model shows (it is {depth:.1f} mm deep as placed).",
        "Set *Silhouette depth (mm)* in the Model panel to {suggest:g} or more to raise its "
        "outline off the wall, or turn the model (*Facing*), make it larger or move it onto the "
        "display.",
    ),
}


def _chains_text(chains: Sequence[int]) -> str:
    """'chain 3', 'chains 3 and 5', 'chains 1, 2, 4 ... (12 chains)'."""
    chains = sorted(set(chains))
    if len(chains) == 1:
        return f"chain {chains[0]}"
    if len(chains) == 2:
        return f"chains {chains[0]} and {chains[1]}"
    if len(chains) <= 6:
        return "chains " + ", ".join(map(str, chains[:-1])) + f" and {chains[-1]}"
    return "chains " + ", ".join(map(str, chains[:5])) + f" ... ({len(chains)} chains)"


def advise(texts: Iterable[str]) -> list[Advice]:
    """Group the planner's warnings by kind (in first-seen order) and word each group.

    The kind is the notice's code (planner/notices.py); a text without one the app words
    (plain text, say from a plan file) is shown once, as it is.
    """
    groups: dict[str, list] = {}
    order: list[tuple[bool, str]] = []  # (a kind?, its code or the text)
    unknown: set[str] = set()
    for text in texts:
        code = code_of(text)
        if code in _KINDS:
            if code not in groups:
                groups[code] = []
                order.append((True, code))
            groups[code].append(text.fields)
        elif str(text) not in unknown:
            unknown.add(str(text))
            order.append((False, str(text)))
    out = []
    for is_kind, key in order:
        if not is_kind:
            out.append(Advice(key, ""))
            continue
        kind, found = _KINDS[key], groups[key]
        chains = tuple(int(f["chain"]) for f in found if f.get("chain") is not None)
        fields = dict(found[0])
        fields["chains"] = _chains_text(chains) if chains else "some chains"
        for name in ("k", "f", "mm"):
            values = [float(f[name]) for f in found if f.get(name) is not None]
            if values:
                best = max(values)
                fields[f"{name}_max"] = f"{best:g}" if name == "k" else f"{best:.1f}"
        what = kind.what.format(**fields)
        what = what[0].upper() + what[1:]
        out.append(Advice(what, kind.fix.format(**fields), chains, key))
    return out


def warning_texts(plan: DisplayPlan, analysis=None) -> list[str]:
    """The warnings the guidance words: the plan's, then the fold analysis's problems when
    the fold is not feasible (the Summary's list and the fix check use the same)."""
    texts = list(all_warnings(plan))
    if analysis is not None and not analysis.feasible:
        texts += list(analysis.problems)
    return texts


#: What a fix of each kind counts (fix_check.Figures.count), in the figures' words.
_COUNTED = {
    "overflow": "overflows",
    "dropped": "chains with parts left out",
    "miss_thin": "chains missing a thin feature",
    "miss_erased": "chains missing a feature",
    "standoff": "standoff warnings",
    "thread_force": "chains the straps cannot unlock",
    "thread_strength": "chains over the thread's strength",
    "power_time": "runs over the power-on limit",
    "supply": "runs over the supply",
    "motor_load": "motor overloads",
}


def _figure(kind: str, before: Figures, after: Figures, reason: str) -> str:
    """One figure of a trial, before -> after: the one ``reason`` names."""
    if reason == "overflows":
        return f"overflows {before.overflows} → {after.overflows}"
    if reason == "front_miss":
        return f"front miss {before.front_miss_mm:.0f} → {after.front_miss_mm:.0f} mm"
    if reason == "relief":
        return f"relief {before.relief_mm:.0f} → {after.relief_mm:.0f} mm"
    return f"{_COUNTED.get(kind, 'warnings')} {before.count} → {after.count}"


def checked_fix_text(kind: str, before: Figures, trial: Trial, *also: KindCheck) -> str:
    """A fix that helps, with its figures: "Raise Particles per chain to 175: overflows
    5 → 0, front miss 66 → 40 mm (checked)"; ``also``: other kinds the same change fixes
    (their counts join the line)."""
    after = trial.after
    figures = [_figure(kind, before, after, "count")]
    figures += [_figure(k.kind, k.before, k.fix.after, "count") for k in also]
    if kind != "overflow" and after.overflows != before.overflows:
        figures.append(_figure(kind, before, after, "overflows"))
    figures.append(_figure(kind, before, after, "front_miss"))
    return f"{trial.candidate.label}: {', '.join(figures)} (checked)"


def fix_groups(check: FixCheck) -> list[list[KindCheck]]:
    """The kinds with a checked fix, those whose fixes are the same change together (one
    lighter particle for the straps and the thread), in the check's order."""
    groups: list[list[KindCheck]] = []
    for kind in check.kinds:
        if kind.fix is None:
            continue
        same = next((g for g in groups if g[0].fix.design == kind.fix.design), None)
        if same is None:
            groups.append([kind])
        else:
            same.append(kind)
    return groups


def _refused_text(kind: str, before: Figures, trial: Trial) -> str:
    """Why a tried change is not offered: the figure it made worse, or the refusal."""
    if trial.after is None:
        return f"{trial.candidate.label}: {trial.error or 'refused'}"
    return f"{trial.candidate.label}: {_figure(kind, before, trial.after, trial.reason)}"


def kind_check_text(check: KindCheck, fallback: str) -> str:
    """The checked fix of one kind in Markdown, or what was tried and ``fallback`` (the
    unchecked advice) to try."""
    fix = check.fix
    if fix is not None:
        return "**Fix:** " + checked_fix_text(check.kind, check.before, fix)
    tried = [_refused_text(check.kind, check.before, t) for t in check.trials]
    found = "no checked fix found" if check.complete else "no checked fix found in time"
    text = f"**{found[0].upper()}{found[1:]}**"
    if tried:
        text += " (tried: " + "; ".join(tried) + ")"
    return text + (f"; try: {fallback}" if fallback else "")


def advice_markdown(
    advice: Sequence[Advice], limit: int = 8, check: FixCheck | None | bool = None
) -> str:
    """A Markdown list: what happened, then what to change.

    ``check``: the fix check of these warnings (planner.display.fix_check), True while it
    runs; a kind it checked shows its checked fix or what to try instead. Without a check
    (None) the advice is shown as it is."""
    lines = []
    for a in advice[:limit]:
        checked = check is not None and a.code in CHECKED_KINDS
        if checked and isinstance(check, FixCheck):
            kind = check.of(a.code) or KindCheck(a.code, Figures(0, 0, 0.0))
            lines.append(f"- {a.what} {kind_check_text(kind, a.fix)}")
        elif checked:
            lines.append(f"- {a.what} **Fix:** being checked by a dry run...")
        else:
            lines.append(f"- {a.what}" + (f" **Change:** {a.fix}" if a.fix else ""))
    if len(advice) > limit:
        lines.append(f"- ... and {len(advice) - limit} more kinds of warning")
    return "\n".join(lines)


def slow_settings_caution(settings: DisplaySettings) -> str | None:
    """A caution when the settings make a slow re-plan (None when they do not)."""
    count = settings.chains * settings.particles_per_chain
    if count <= SLOW_PARTICLES:
        return None
    return (
        f"{settings.chains} chains × {settings.particles_per_chain} particles = {count:,} "
        "particles: planning takes from seconds to minutes. The previous plan stays "
        "on screen and the Summary shows the progress; Undo goes back."
    )


#: A model smaller or larger than this (mm) in assumed units probably has other units.
TINY_MM, HUGE_MM = 5.0, 20_000.0

_UNITS_FROM = {
    "file": "from the file",
    "option": "chosen here",
    "default": "assumed: the file does not say",
}


def model_size_line(
    extent_file_units: Sequence[float], units: str, unit_scale: float, units_from: str
) -> str:
    """The model's bounding box in mm, where its units came from, and a hint when implausible.

    >>> model_size_line((12, 8, 20), "cm", 10.0, "option")
    'Size: 120 × 80 × 200 mm (units: cm, chosen here)'
    """
    mm = [float(v) * unit_scale for v in extent_file_units]
    size = " × ".join(f"{v:.0f}" if v >= 100 else f"{v:.3g}" for v in mm)
    line = f"Size: {size} mm (units: {units}, {_UNITS_FROM.get(units_from, units_from)})"
    largest = max(mm, default=0.0)
    if units_from != "file" and 0 < largest < TINY_MM:
        line += ". Tiny: if the file is in metres, choose Units: m"
    elif units_from != "file" and largest > HUGE_MM:
        line += ". Huge: if the file is in another unit, choose it in Units"
    return line
