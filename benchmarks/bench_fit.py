"""Benchmark: the fit to the particle budget (docs/frames.md "Fit") against the fit to size.

    python3 dev.py bench fit

Two cases, each measured with ``--fit size`` (the baseline, the placement before the
budget fit) and with the default ``--fit budget`` in the same run, printing the ratio:

1. the app: a 100k-face model (bench_app's bumpy blob, read like an upload) into 24
   chains, ``MeshPipeline.compute`` on a fresh pipeline (place, section, plan; no cache);
   target under 1 s with the fit;
2. the command line: ``chainfold plan`` of the 1.3M-face slicing benchmark mesh
   (bench_slicing's subdivided head, as a binary PLY) into 64 chains, the whole process
   (start, load, place, plan, write) timed from outside; target under 3 s.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_app import relief_stl
from bench_slicing import big_mesh
from timing import CHILD_ENV, best  # noqa: E402  (benchmarks/timing.py)

from chainfold.app.web.design.pipeline import MeshPipeline
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.files.models import read_model
from chainfold.planner.plan_model import DisplaySettings

APP_TARGET_S = 1.0
CLI_TARGET_S = 3.0


def app_case() -> None:
    model = read_model(relief_stl(), "blob.stl")
    settings = DisplaySettings(chains=24)
    print(f"app: {len(model.loaded.mesh.faces):,} faces into {settings.chains} chains")
    results = {}
    for fit in ("size", "budget"):
        design = Design(model, Placement(fit=fit), settings=settings)
        seconds, result = best(lambda design=design: MeshPipeline().compute(design))
        plan = result.plan
        overflows = sum(c.status == "overflow" for c in plan.chains)
        results[fit] = seconds
        print(
            f"  fit {fit:6s} {seconds:6.3f} s   overflows {overflows:2d}   "
            f"scale {plan.fit.scale:.3f}   {plan.fit.note}"
        )
    ratio = results["budget"] / results["size"]
    verdict = "ok" if results["budget"] < APP_TARGET_S else "OVER"
    print(f"  budget / size = {ratio:.2f} x; budget {verdict} against {APP_TARGET_S:.0f} s")


def cli_case() -> None:
    mesh, name = big_mesh()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.ply"
        mesh.export(path)
        print(f"\nchainfold plan: {name}, {len(mesh.faces):,} faces, into 64 chains")
        chainfold = Path(sys.executable).with_name("chainfold")
        command = [str(chainfold)] if chainfold.exists() else [sys.executable, "-m", "chainfold"]
        results = {}
        for fit in ("size", "budget"):
            args = [*command, "plan", str(path), "--chains", "64", "--pitch", "7.5"]
            args += ["--fit", fit, "-o", os.devnull]

            def run(args=args):
                done = subprocess.run(
                    args, capture_output=True, text=True, check=False, env=CHILD_ENV
                )
                if done.returncode != 0:
                    raise SystemExit(f"chainfold plan failed: {done.stderr.strip()}")
                return done.stderr

            seconds, err = best(run)
            results[fit] = seconds
            fit_line = next((ln.strip() for ln in err.splitlines() if "fit " in ln), "")
            overflow = next((ln.strip() for ln in err.splitlines() if "overflows" in ln), "")
            print(f"  fit {fit:6s} {seconds:6.3f} s   {overflow}")
            print(f"    {fit_line}")
    ratio = results["budget"] / results["size"]
    verdict = "ok" if results["budget"] < CLI_TARGET_S else "OVER"
    print(f"  budget / size = {ratio:.2f} x; budget {verdict} against {CLI_TARGET_S:.0f} s")


def main() -> int:
    app_case()
    cli_case()
    return 0


if __name__ == "__main__":
    sys.exit(main())
