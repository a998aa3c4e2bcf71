"""Localization and fold times on the virtual chain (simulated device clock).

1. Localizing one chain of N particles (N + 1 rungs) by a change of current: the
   paper's sequential walk (the baseline, "pairwise") against group testing: probes
   (power phases), switch writes and device time, as ratios to the baseline measured in
   the same run, and the hottest strap's peak heat (the state file's ``heat_peak``,
   1.0 = unlocks). N = 30, 84 and 160 on the Python controller; with ``--firmware``
   also N = 30 and 84 through the reference firmware in simavr (its clock).
2. Fold operations of N particles per chain with k switch writes: the simulated
   time against the paper's model T(N, k) = t_setup + k t_config + t_SMA + N t_mot,
   at the measured and the nominal motor speed (ratio sim / model).

3. The virtual chain's own speed (wall and CPU time of this process): discover and
   localize the app's default display (24 chains of 160 particles) on the fast path (the
   default: transaction-level 1-Wire buses, OW_ACCESS, the in-process direct path)
   against the path it replaced (bit-level buses, protocol 3's single 1-Wire commands,
   bytes in process), both in this run: the old one on 24 x 40 and 24 x 80 (24 x 160
   with ``--full``: minutes) and scaled to 24 x 160 by its switch writes, the
   ratio measured where both ran.

Run: python3 dev.py bench localize [N ...]           (the Python controller)
     python3 dev.py bench localize --firmware [N ...]  (both; with N: the firmware only)
     python3 dev.py bench localize --speed [--full]    (section 3 only)

docs/hardware.md holds the measured tables between ``<!-- BEGIN measured:NAME -->`` and
``<!-- END measured:NAME -->``: "localize" (section 1, the rows of ``DOC_ROWS``: written
by a run with ``--firmware`` and no N) and "fold-times" (section 2: written by every run
without N). A run that measured a table in part only prints it.
"""

from __future__ import annotations

import contextlib
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.driver.timing import fold_time_model
from chainfold.hardware.settings import DriverSettings, MotorSpeed
from chainfold.planner.lattice.kinematics import particle_vertices
from chainfold.planner.mechanics.profile import HardwareProfile
from chainfold.planner.plan_model import ChainPlan, DisplayPlan, DisplaySettings, MotorRun

ROOT = Path(__file__).resolve().parents[1]
FIRMWARE = ROOT / "hardware" / "firmware"
ELF = FIRMWARE / "build" / "chainfold.elf"
DOC = ROOT / "docs" / "hardware.md"

sys.path.insert(0, str(ROOT / "docs" / "figures"))  # generated_blocks.py: the marked blocks
import generated_blocks  # noqa: E402

#: The controllers as the page names them.
CONTROLLERS = {"python": "Python", "firmware": "firmware in simavr"}
#: (controller, N) of the page's localization rows, in order: the default runs.
DOC_ROWS = (("python", 30), ("python", 84), ("python", 160), ("firmware", 30), ("firmware", 84))
#: The page's localization table: its header and rule (the rows follow, one per DOC_ROWS).
LOCALIZE_HEADER = (
    "| controller | N | paper's walk: probes / writes / device s "
    "| group testing: probes / writes / device s | group / walk: probes, writes, time "
    "| peak heat (walk / group) |\n|---|---|---|---|---|---|"
)
#: (chains, particles per run) of the fold plans: two runs each, at most
#: profile.max_particles_for_edge(EDGE) per chain and run (the straps' heat).
FOLD_CASES = ((1, 1), (1, 2), (2, 1), (3, 2))
#: The page's fold-time table: header and rule (a row per motor speed and FOLD_CASES).
FOLD_HEADER = (
    "| motor | chains | N | k | model T(N, k) ms | simulated ms | simulated / model |\n"
    "|---|---|---|---|---|---|---|"
)

#: The fold plans use the paper's particle (the edge its t_mot and counts were measured
#: with), so that its T(N, k) applies unscaled.
EDGE = HardwareProfile().measured_edge_mm


def url(chains: int, particles: int, seed: int = 1, edge: float | None = None, state="") -> str:
    extra = ("" if edge is None else f"&edge={edge}") + (f"&state={state}" if state else "")
    return f"chainfoldsim://?chains={chains}&particles={particles}&seed={seed}&speed=max{extra}"


@contextlib.contextmanager
def port(kind: str, particles: int, state: str):
    """A port to one chain of ``particles``: the Python controller (in-process URL) or
    the firmware in simavr (``chainfold virtual-chain --firmware`` on a pty)."""
    if kind == "python":
        yield url(1, particles, state=state)
        return
    with firmware_pty(particles, ["--seed", "1", "--state-file", state]) as pty:
        yield pty


@contextlib.contextmanager
def firmware_pty(particles: int, options: list[str]):
    """``chainfold virtual-chain --firmware`` at full speed; yields its pty path (also
    bench_firmware's)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "chainfold.app", "virtual-chain", "--firmware", str(ELF),
         "--particles", str(particles), "--speed", "max", *options],
        stdout=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        yield process.stdout.readline().strip()
    finally:
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=30)


def localize_once(kind: str, particles: int, method: str) -> tuple:
    """(probes, switch writes, device ms, peak heat, host s) of one localization."""
    with tempfile.TemporaryDirectory() as folder:
        state = str(Path(folder) / "state.json")
        with port(kind, particles, state) as where, DeviceSession(where) as session:
            session.discover()
            start = time.perf_counter()
            report = session.localize(method, force=True)
            wall = time.perf_counter() - start
            truth = json.loads(Path(state).read_text())
            assert session.chains()[0] == truth["chains"][0]["roms"], f"{method}: wrong order"
    peak = max(truth["chains"][0]["heat_peak"], default=0.0)
    return report.probes, report.switch_writes, report.time_ms, peak, wall


def localize_figures(kind: str, sizes: list[int]) -> dict[int, tuple]:
    """Print both methods' figures per N; {N: (walk figures, group figures)}, each the
    (probes, writes, device ms, peak heat) of ``localize_once``."""
    print(f"\nlocalizing one chain on the {kind} controller (ratios to the paper's walk)")
    print(
        f"  {'N':>4} {'method':9} {'probes':>7} {'writes':>7} {'device s':>9}"
        f"  {'probes':>6} {'writes':>6} {'time':>6}  {'peak heat':>9}  {'host s':>6}"
    )
    figures = {}
    for n in sizes:
        runs = []
        for method in ("pairwise", "group"):
            probes, writes, ms, peak, wall = localize_once(kind, n, method)
            runs.append((probes, writes, ms, peak))
            base = runs[0]
            print(
                f"  {n:4d} {method:9} {probes:7d} {writes:7d} {ms / 1000:9.1f}"
                f"  {probes / base[0]:6.3f} {writes / base[1]:6.3f} {ms / base[2]:6.3f}"
                f"  {peak:9.3f}  {wall:6.1f}",
                flush=True,
            )
        figures[n] = tuple(runs)
    return figures


def localize_row(kind: str, n: int, walk: tuple, group: tuple) -> str:
    """One row of the page's localization table from two ``localize_once`` figures."""

    def cell(probes, writes, ms, _peak) -> str:
        return f"{probes} / {writes} / {ms / 1000:.1f}"

    ratios = ", ".join(f"{g / w:.2f}" for g, w in zip(group[:3], walk[:3], strict=True))
    return (
        f"| {CONTROLLERS[kind]} | {n} | {cell(*walk)} | {cell(*group)} | {ratios} "
        f"| {walk[3]:.3f} / {group[3]:.3f} |"
    )


def localize_table(measured: dict[str, dict[int, tuple]]) -> str:
    """The page's localization block: the table of DOC_ROWS, then the firmware's device
    time against the Python controller's (the same probes and writes, checked here)."""
    rows = [localize_row(kind, n, *measured[kind][n]) for kind, n in DOC_ROWS]
    ratios = []
    for n in sorted(set(measured["python"]) & set(measured["firmware"])):
        for fw, py in zip(measured["firmware"][n], measured["python"][n], strict=True):
            assert fw[:2] == py[:2], f"N = {n}: the firmware probed or wrote differently"
            ratios.append(fw[2] / py[2])
    return (
        LOCALIZE_HEADER
        + "\n"
        + "\n".join(rows)
        + "\n\nThrough the firmware: the same probes and switch writes as on the Python "
        f"controller, in {min(ratios):.2f}–{max(ratios):.2f} × its device time."
    )


def write_block(name: str, body: str) -> None:
    """Replace docs/hardware.md's block ``measured:NAME`` by ``body``."""
    text = DOC.read_text(encoding="utf-8")
    new = generated_blocks.replace_block(text, name, body, "docs/hardware.md", kind="measured")
    DOC.write_text(new, encoding="utf-8")
    print(f"wrote docs/hardware.md block measured:{name}", file=sys.stderr)


def _plan(chains: int, per_run: int, side: str = "L") -> DisplayPlan:
    """Two runs of ``per_run`` adjacent particles per chain, bottom run first."""
    n = 2 * per_run
    display = DisplaySettings(chains=chains, edge_length=EDGE, particles_per_chain=n)
    folds = tuple(side * n)
    vertices = tuple(particle_vertices(folds, EDGE, display.start_point))
    curve = np.array([display.start_point, display.start_point - (0.0, EDGE)])
    plans = tuple(
        ChainPlan(j, float(x), "ok", curve, folds, ("curve",) * n, vertices, 0.0)
        for j, x in enumerate(display.chain_x())
    )
    runs = tuple(
        MotorRun(tuple((j, i) for j in range(chains) for i in range(lo, lo + per_run)))
        for lo in (per_run, 0)
    )
    return DisplayPlan(EDGE, plans, display=display, schedule=runs)


def fold_figures() -> str:
    """Print the fold times against the model; the page's fold-time table."""
    profile = HardwareProfile()
    print("\nfold operations: simulated vs model T(N, k) (second run of each plan)")
    print(f"  {'speed':9} {'chains':>6} {'N':>3} {'k':>3} {'model ms':>9} {'sim ms':>9}  sim/model")
    rows = []
    for speed in (MotorSpeed.MEASURED, MotorSpeed.NOMINAL):
        for chains, per_run in FOLD_CASES:
            settings = DriverSettings(motor_speed=speed)
            where = url(chains, 2 * per_run, edge=EDGE)
            with DeviceSession(where, settings=settings) as session:
                job = session.fold(_plan(chains, per_run))
            timing = job.timings[1]
            model = fold_time_model(timing.particles, timing.switches, profile, speed)
            ratio = timing.time_ms / model
            print(
                f"  {speed.value:9} {chains:6d} {timing.particles:3d} {timing.switches:3d} "
                f"{model:9.1f} {timing.time_ms:9.1f}  {ratio:.4f}"
            )
            rows.append(fold_row(speed.value, chains, timing, model))
    print(
        "  (k counts switch writes over all chains; the motor stops on whole encoder counts,"
        " so a run takes 37 or 38 counts for 37.67 per particle)"
    )
    return FOLD_HEADER + "\n" + "\n".join(rows)


def fold_row(speed: str, chains: int, timing, model_ms: float) -> str:
    """One row of the page's fold-time table: a run's ``timing`` (particles, switches,
    time_ms) against the model's ``model_ms``."""
    return (
        f"| {speed} | {chains} | {timing.particles} | {timing.switches} | {model_ms:.1f} "
        f"| {timing.time_ms:.1f} | {timing.time_ms / model_ms:.3f} |"
    )


#: The path the fast virtual chain replaced (docs/protocol.md "The virtual chain's speed").
OLD_PATH = "&bus=bits&access=0&direct=0"


def timed_localize(chains: int, particles: int, extra: str = "") -> dict:
    """Wall and CPU seconds of discover + localize on the in-process virtual chain."""
    where = f"chainfoldsim://?chains={chains}&particles={particles}&seed=0&speed=max{extra}"
    with DeviceSession(where) as session:
        start_ms = session.rig.controller.time_ms()
        wall, cpu = time.perf_counter(), time.process_time()
        session.discover()
        report = session.localize(force=True)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        device_s = (session.rig.controller.time_ms() - start_ms) / 1000.0
        truth = [c["roms"] for c in session.rig.link.port.controller.snapshot()["chains"]]
        assert session.chains() == truth, "wrong order"
    return {"wall": wall, "cpu": cpu, "writes": report.switch_writes, "device_s": device_s}


def speed_figures(full: bool) -> None:
    print("\nthe virtual chain's speed: discover + localize, wall / CPU s of this process")
    print(f"  {'display':9} {'path':5} {'wall s':>8} {'CPU s':>8} {'device s':>9}  old/fast CPU")
    sizes = [(24, 40), (24, 80)] + ([(24, 160)] if full else [])
    old, fast = {}, {}
    for size in sizes:
        old[size] = timed_localize(*size, OLD_PATH)
        fast[size] = timed_localize(*size)
    fast.setdefault((24, 160), timed_localize(24, 160))
    for size in sorted(set(old) | set(fast)):
        label = f"{size[0]} x {size[1]}"
        for name, runs in (("old", old), ("fast", fast)):
            if size in runs:
                r = runs[size]
                ratio = (
                    f"{old[size]['cpu'] / r['cpu']:8.1f}" if name == "fast" and size in old else ""
                )
                print(
                    f"  {label:9} {name:5} {r['wall']:8.2f} {r['cpu']:8.2f} {r['device_s']:9.1f}"
                    f"  {ratio}"
                )
    if (24, 160) not in old:
        big = fast[(24, 160)]
        per_write = old[(24, 80)]["cpu"] / old[(24, 80)]["writes"]
        scaled = per_write * big["writes"]
        print(
            f"  24 x 160  old   scaled by switch writes from 24 x 80: about {scaled:.0f} s CPU"
            f" = {scaled / big['cpu']:.1f} x the fast path's {big['cpu']:.2f} s"
        )


def _doc_sizes(kind: str) -> list[int]:
    """The N the page's table holds for ``kind``: a run's default."""
    return [n for k, n in DOC_ROWS if k == kind]


def main() -> int:
    args = sys.argv[1:]
    if "--speed" in args:
        speed_figures("--full" in args)
        return 0
    firmware = "--firmware" in args
    sizes = [int(a) for a in args if a != "--firmware"]
    measured = {}
    if not (firmware and sizes):
        measured["python"] = localize_figures("python", sizes or _doc_sizes("python"))
    if firmware:
        build = subprocess.run(["make", "-C", str(FIRMWARE)], capture_output=True, text=True)
        if build.returncode != 0:
            print(build.stdout, build.stderr)
            return 1
        measured["firmware"] = localize_figures("firmware", sizes or _doc_sizes("firmware"))
    if all(n in measured.get(kind, {}) for kind, n in DOC_ROWS):
        write_block("localize", localize_table(measured))
    if not sizes:
        write_block("fold-times", fold_figures())
        speed_figures(full=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
