"""The reference firmware in simavr against the Python virtual controller (the baseline).

1. Firmware size (avr-size): flash and RAM of build/chainfold.elf, against the
   DS2480B build it replaced (the commit before onewire_ds2480b.c was removed,
   built in a temporary folder in the same run).
2. Fold operations through the firmware (DS2482-800 masters, up to 4 chains):
   simulated time against the paper's model T(N, k) = t_setup + k t_config +
   t_SMA + N t_mot (t_mot for the plans' particle, the paper's 33 mm) and against the
   Python controller on the same plan (second run of each plan, measured motor
   speed).
3. Localizing one chain of N = 84 particles through the firmware (group testing):
   probes, switch writes, simulated and wall time, as ratios to the Python
   controller in the same run.
4. Discover, localize and fold one chain of N (30 and 84 by default) through 0, 2
   and 5 % corrupt bytes (both ways) through the firmware: completed or not (the
   state file's particles against the plan), wall time against the clean line of
   the same N, device time (the firmware's clock) beside the simulated time (the
   state file's: a device clock behind it means the MCU restarted), resends.

Needs gcc-avr, avr-libc and libsimavr-dev (the firmware is built with make).
Run: python3 dev.py bench firmware [LOCALIZE_N [NOISE_N ...]]
     python3 dev.py bench firmware noise NOISE_N ...   (part 4 only)
"""

from __future__ import annotations

import contextlib
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_localize import EDGE, FOLD_CASES, _plan, firmware_pty

from chainfold.hardware.driver.session import DeviceSession
from chainfold.hardware.settings import DriverSettings, MotorSpeed
from chainfold.planner.mechanics.paper_model import fold_time_ms
from chainfold.planner.mechanics.profile import HardwareProfile

ROOT = Path(__file__).resolve().parents[1]
FIRMWARE = ROOT / "hardware" / "firmware"
ELF = FIRMWARE / "build" / "chainfold.elf"


@contextlib.contextmanager
def controller(kind: str, chains: int, particles: int, seed: int = 1, state: str = "", edge=None):
    """A port for ``kind`` = "python" (in-process URL) or "firmware" (simavr on a pty)."""
    if kind == "python":
        options = (f"&state={state}" if state else "") + (f"&edge={edge}" if edge else "")
        yield f"chainfoldsim://?chains={chains}&particles={particles}&seed={seed}&speed=max{options}"
        return
    options = ["--chains", str(chains), "--seed", str(seed)]
    options += ["--edge", str(edge)] if edge else []
    with firmware_pty(particles, [*options, *(["--state-file", state] if state else [])]) as pty:
        yield pty


def _size(elf: Path) -> tuple[int, int]:
    """(flash bytes, RAM bytes) of ``elf`` from avr-size."""
    out = subprocess.run(
        ["avr-size", "--format=avr", "--mcu=atmega2560", str(elf)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    numbers = [
        int(line.split()[1]) for line in out.splitlines() if line.startswith(("Program", "Data"))
    ]
    return numbers[0], numbers[1]


def _baseline_elf(folder: Path) -> Path | None:
    """The DS2480B firmware (the commit before its driver was removed), built in ``folder``."""
    git = ["git", "-C", str(ROOT)]
    removed = subprocess.run(
        [
            *git,
            "log",
            "--diff-filter=D",
            "--format=%H",
            "--",
            "hardware/firmware/src/onewire_ds2480b.c",
        ],
        capture_output=True,
        text=True,
    ).stdout.split()
    if not removed:
        return None
    archive = subprocess.run(
        [*git, "archive", f"{removed[-1]}~1", "hardware/firmware"], capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    build = folder / "hardware" / "firmware"
    subprocess.run(["make", "-C", str(build), "firmware"], capture_output=True, check=True)
    return build / "build" / "chainfold.elf"


def size_figures() -> None:
    flash, ram = _size(ELF)
    print(f"firmware size (avr-size): flash {flash} B ({flash / 262144:.1%}), ", end="")
    print(f"RAM {ram} B ({ram / 8192:.1%})")
    with tempfile.TemporaryDirectory() as folder:
        baseline = _baseline_elf(Path(folder))
        if baseline is None:
            print("  (no DS2480B baseline: not a git checkout with that history)")
            return
        base_flash, base_ram = _size(baseline)
    print(
        f"  DS2480B build it replaced: flash {base_flash} B, RAM {base_ram} B; "
        f"ratio flash {flash / base_flash:.3f} x, RAM {ram / base_ram:.3f} x"
    )


def fold_figures() -> None:
    profile = HardwareProfile()
    speed = MotorSpeed.MEASURED
    print("\nfold operations: firmware in simavr vs model T(N, k) vs Python controller")
    head = f"  {'chains':>6} {'N':>3} {'k':>3} {'model':>8} {'python':>8} {'firmware':>9}"
    print(head + "  fw/model  fw/python")
    for chains, per_run in (*FOLD_CASES, (4, 2)):  # within the straps' heat, as there
        times = {}
        for kind in ("python", "firmware"):
            with (
                controller(kind, chains, 2 * per_run, edge=EDGE) as port,
                DeviceSession(port, settings=DriverSettings(motor_speed=speed)) as session,
            ):
                job = session.fold(_plan(chains, per_run))
            times[kind] = job.timings[1]
        timing = times["firmware"]
        model = fold_time_ms(
            timing.particles,
            timing.switches,
            profile,
            nominal=speed is MotorSpeed.NOMINAL,
            edge_length=EDGE,  # the plans' particle (bench_localize._plan)
        )
        print(
            f"  {chains:6d} {timing.particles:3d} {timing.switches:3d} {model:8.1f} "
            f"{times['python'].time_ms:8.1f} {timing.time_ms:9.1f}  {timing.time_ms / model:8.4f}"
            f"  {timing.time_ms / times['python'].time_ms:9.4f}"
        )


def localize_figures(particles: int) -> None:
    print(f"\nlocalizing one chain of N = {particles} (group testing)")
    rows = {}
    for kind in ("python", "firmware"):
        with tempfile.TemporaryDirectory() as folder:
            state = str(Path(folder) / "state.json")
            with controller(kind, 1, particles, state=state) as port, DeviceSession(port) as s:
                s.discover()
                start = time.perf_counter()
                report = s.localize("group", force=True)
                wall = time.perf_counter() - start
                truth = json.loads(Path(state).read_text())["chains"][0]["roms"]
                assert s.chains()[0] == truth, f"{kind}: the order is wrong"
        rows[kind] = (report.probes, report.switch_writes, report.time_ms, wall)
    base = rows["python"]
    for kind, (probes, writes, sim_ms, wall) in rows.items():
        print(
            f"  {kind:9} probes {probes:4d}  writes {writes:5d}  sim {sim_ms / 1000:7.1f} s "
            f"({sim_ms / base[2]:.2f} x)  wall {wall:6.1f} s ({wall / base[3]:.1f} x)"
        )


def noise_figures(particles: int) -> None:
    """Discover, localize and fold N particles through corrupt bytes, firmware in simavr."""
    from bench_noisy_link import _plan as noisy_plan

    print(f"\nnoisy line through the firmware, one chain of N = {particles}")
    print("  corrupt  completed  wall s  x clean  device s  sim s  resends")
    clean = None
    plan = noisy_plan(particles)
    for rate in (0.0, 0.02, 0.05):
        with tempfile.TemporaryDirectory() as folder:
            state = str(Path(folder) / "state.json")
            options = ["--fault", f"corrupt:{rate}"] if rate else []
            started = time.perf_counter()
            error = None
            device_s, resends = float("nan"), 0
            try:
                with (
                    noisy_controller(particles, state, options) as port,
                    DeviceSession(port) as s,
                ):
                    s.discover()
                    s.localize("group", force=True)
                    s.fold(plan)
                    device_s = s.rig.controller.time_ms() / 1000
                    resends = s.rig.link.resends
            except (RuntimeError, ConnectionError, TimeoutError) as failure:
                error = failure
            wall = time.perf_counter() - started
            final = json.loads(Path(state).read_text())
            truth, sim_s = final["chains"][0]["particles"], final["sim_time_ms"] / 1000
        completed = error is None and truth == list(plan.chains[0].folds)
        clean = clean or wall
        print(
            f"  {rate:6.0%}  {'yes' if completed else 'no':>9}  {wall:6.1f}  {wall / clean:7.1f}"
            f"  {device_s:8.1f}  {sim_s:5.1f}  {resends:7d}" + (f"  ({error})" if error else "")
        )


@contextlib.contextmanager
def noisy_controller(particles: int, state: str, options: list[str]):
    with firmware_pty(particles, ["--seed", "3", "--state-file", state, *options]) as pty:
        yield pty


def main() -> int:
    build = subprocess.run(["make", "-C", str(FIRMWARE)], capture_output=True, text=True)
    if build.returncode != 0:
        print(build.stdout, build.stderr)
        return 1
    if sys.argv[1:2] == ["noise"]:
        for particles in [int(a) for a in sys.argv[2:]] or [30, 84]:
            noise_figures(particles)
        return 0
    size_figures()
    fold_figures()
    sizes = [int(a) for a in sys.argv[1:]]
    localize_figures(sizes[0] if sizes else 84)
    for particles in sizes[1:] or [30, 84]:
        noise_figures(particles)
    return 0


if __name__ == "__main__":
    sys.exit(main())
