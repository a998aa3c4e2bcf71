#!/usr/bin/env python3
"""One entry point for a fresh machine: set up .venv, then run the app, the tests or a benchmark.

    python3 dev.py app          install, then start the web app on a bundled example
    python3 dev.py test         install (Chromium, AVR toolchain, simavr, OWFS too when root),
                                lint, run every test in parallel (pytest-xdist)
    python3 dev.py test --quick install, lint, run the quick tier (no browser, simavr, OWFS
                                or subprocess; fewer hypothesis examples): under a minute
    python3 dev.py test -n 0    the same, in one process (pytest's own options pass through)
    python3 dev.py bench NAME   install, then run benchmarks/bench_NAME.py

Only the standard library is used here, so it runs with any Python 3.11+.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"
STAMP = VENV / ".chainfold-install"


def run(*cmd: str | os.PathLike, check: bool = True) -> int:
    print("+", " ".join(str(c) for c in cmd), file=sys.stderr, flush=True)
    return subprocess.run([str(c) for c in cmd], cwd=ROOT, check=check).returncode


def ensure_venv() -> None:
    """Create .venv and install chainfold with its test extras, once per pyproject change."""
    if sys.version_info < (3, 11):  # noqa: UP036 - dev.py runs on any python3
        sys.exit(f"chainfold needs Python 3.11 or newer, this is {sys.version.split()[0]}")
    if not PY.exists():
        print(f"creating {VENV}", file=sys.stderr, flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if STAMP.exists() and STAMP.read_text() == digest:
        return
    run(PY, "-m", "pip", "install", "--quiet", "--upgrade", "pip")
    run(PY, "-m", "pip", "install", "--quiet", "-e", ".[test]")
    STAMP.write_text(digest)


#: Debian packages the tests use, each with a file that shows it is installed: Chromium for
#: the browser tests; the AVR toolchain, simavr and OWFS for the firmware and OWFS tests
#: (tests skip with the reason when one is missing).
SYSTEM_PACKAGES = {
    "chromium": "/usr/bin/chromium",
    "gcc-avr": "/usr/bin/avr-gcc",
    "avr-libc": "/usr/lib/avr/include/avr/io.h",
    "simavr": "/usr/bin/simavr",
    "libsimavr-dev": "/usr/include/simavr/sim_avr.h",
    "owserver": "/usr/bin/owserver",
    "ow-shell": "/usr/bin/owread",
}


def ensure_system_packages() -> None:
    """Install the missing test packages from Debian in one step, when we may (root, apt)."""
    missing = [name for name, marker in SYSTEM_PACKAGES.items() if not Path(marker).exists()]
    if not missing:
        return
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        print(
            f"note: {', '.join(missing)} not installed; the tests that need them will be "
            f"skipped (install them with: sudo apt-get install {' '.join(missing)})",
            flush=True,
        )
        return
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "update", "-q"], check=True, env=env)
    subprocess.run(["apt-get", "install", "-y", "-q", *missing], check=True, env=env)


def cmd_app(extra: list[str]) -> int:
    ensure_venv()
    return run(BIN / "chainfold", "serve", *extra, check=False)


#: The quick tier: what needs none of the slow-to-start tools (tests/conftest.py marks).
QUICK = "not browser and not firmware and not owfs and not subprocess and not slow"


def workers(extra: list[str], quick: bool = False) -> list[str]:
    """pytest-xdist's worker count, unless the options name one (``-n 0``: one process).

    The full suite: one more worker than cores, as much of it waits on real time
    (browsers, the simulated chain, simavr) and a spare worker keeps the cores busy (2
    cores: 3 workers ran it in 517 s, 2 in 772 s, with the same summed test time). The
    quick tier computes in-process: one worker per core."""
    chosen = any(e.startswith(("-n", "--numprocesses")) for e in extra)
    cores = os.cpu_count() or 1
    return [] if chosen else ["-n", str(cores if quick else cores + 1)]


def cmd_test(extra: list[str]) -> int:
    ensure_venv()
    quick = "--quick" in extra
    if quick:
        extra = [e for e in extra if e != "--quick"]
        os.environ["CHAINFOLD_HYPOTHESIS"] = "quick"
    else:
        ensure_system_packages()
    run(BIN / "ruff", "check", ".")
    run(BIN / "ruff", "format", "--check", ".")
    tier = ["-m", QUICK, "-q"] if quick else []
    return run(PY, "-m", "pytest", *workers(extra, quick), *tier, *extra, check=False)


def cmd_bench(extra: list[str]) -> int:
    ensure_venv()
    if not extra:
        names = sorted(
            p.stem.removeprefix("bench_") for p in (ROOT / "benchmarks").glob("bench_*.py")
        )
        sys.exit(f"usage: python3 dev.py bench NAME [ARGS]; NAME is one of: {', '.join(names)}")
    script = ROOT / "benchmarks" / f"bench_{extra[0]}.py"
    if not script.exists():
        sys.exit(f"no benchmark named {extra[0]!r} ({script} does not exist)")
    return run(PY, script, *extra[1:], check=False)


def main() -> int:
    commands = {"app": cmd_app, "test": cmd_test, "bench": cmd_bench}
    if len(sys.argv) < 2 or sys.argv[1] not in commands:
        sys.exit(__doc__)
    try:
        return commands[sys.argv[1]](sys.argv[2:])
    except subprocess.CalledProcessError as error:
        return error.returncode or 1


if __name__ == "__main__":
    sys.exit(main())
