"""Running ``chainfold`` in a child process with its memory and time capped.

A case about memory runs under ``resource.setrlimit(RLIMIT_AS)``: without its limit it would
allocate far past the cap and die (or be killed), with it it ends in one line. A case about
time runs under a timeout well below what the unbounded work took.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys

GB = 2**30


def run_capped(args, *, memory_gb: float = 2.0, seconds: float = 60.0, env=None, cwd=None):
    """CompletedProcess of ``chainfold ARGS`` under an address-space cap and a timeout."""
    limit = int(memory_gb * GB)

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    full_env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "chainfold.app", *map(str, args)],
        preexec_fn=cap,
        capture_output=True,
        text=True,
        timeout=seconds,
        env=full_env,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
    )


def one_line_error(result, *needles: str, status: int = 2) -> str:
    """The single stderr line of a refused run; every needle must be in it."""
    lines = result.stderr.strip().splitlines()
    assert result.returncode == status, (result.returncode, result.stderr[-2000:])
    assert len(lines) == 1, result.stderr[-2000:]
    assert "Traceback" not in result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]
