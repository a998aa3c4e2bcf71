"""Hostile inputs, built the way an attacker or an unlucky user would build them.

Each case is a family, a name, the ``chainfold`` arguments and what must happen: "refused"
(exit 2, one line, no traceback), "ok" (exit 0), "invalid" (``validate``'s verdict, exit 1)
or "safe" (ok or refused). ``build_cases(folder)`` writes the files a case needs into
``folder``. tests/app/commands/test_hostile.py runs two cases of every
family (the slow tier); ``python3 dev.py bench hostile`` runs them all and prints the table
of outcomes, times and peak memory (docs/limits.md).
"""

from __future__ import annotations

import json
import os
import resource
import struct
import subprocess
import sys
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Case:
    family: str
    name: str
    args: list
    expect: str = "refused"  # "ok", "invalid" (validate's exit 1), or "safe": ok or refused
    env: dict = field(default_factory=dict)
    needle: str = ""  # a word the refusal's one line must hold


def _write(folder: Path, name: str, data: bytes | str) -> Path:
    path = folder / name
    if isinstance(data, str):
        path.write_text(data)
    else:
        path.write_bytes(data)
    return path


def _gltf(doc: dict) -> str:
    return json.dumps({"asset": {"version": "2.0"}, **doc})


def _tree_bomb() -> str:
    """Each of 12 levels lists the next one ten times: 10^12 placements of one triangle."""
    nodes = [{"mesh": 0}] + [{"children": [k] * 10} for k in range(12)]
    return _gltf(
        {
            "accessors": [{"count": 3}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "nodes": nodes,
            "scenes": [{"nodes": [12]}],
        }
    )


def _primitive_bomb() -> str:
    """One mesh of 100,000 primitives over one accessor of 20,000 triangles."""
    return _gltf(
        {
            "accessors": [{"count": 60_000}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}] * 100_000}],
            "nodes": [{"mesh": 0}],
            "scenes": [{"nodes": [0]}],
        }
    )


def _binary_stl(triangles: np.ndarray) -> bytes:
    count = len(triangles)
    records = np.zeros(count, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    records["v"] = triangles
    return b"\0" * 80 + struct.pack("<I", count) + records.tobytes()


def _slivers(count: int) -> bytes:
    """``count`` needle-thin triangles, each across the whole model (every chain plane
    cuts every one of them)."""
    z = np.arange(count, dtype=np.float32) * (100.0 / count)
    tri = np.zeros((count, 3, 3), dtype=np.float32)
    tri[:, 1, 0] = 500.0  # from x = 0 to 500 mm
    tri[:, :, 2] = z[:, None]
    tri[:, 2, 2] += 1e-3
    tri[:, 2, 1] = 1.0
    return _binary_stl(tri)


def _fan_obj(points: int) -> str:
    """One polygon of ``points`` corners: a fan a reader triangulates."""
    angle = np.linspace(0, 2 * np.pi, points, endpoint=False)
    lines = [f"v {np.cos(a) * 100:.4f} {np.sin(a) * 100:.4f} 0" for a in angle]
    lines.append("f " + " ".join(str(i + 1) for i in range(points)))
    return "\n".join(lines) + "\n"


def _3mf_items(items: int) -> bytes:
    """A 3MF whose build places one 12-triangle box ``items`` times."""
    vertices = "".join(
        f'<vertex x="{x}" y="{y}" z="{z}"/>' for x in (0, 10) for y in (0, 10) for z in (0, 10)
    )
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1)]
    faces += [(2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    triangles = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in faces)
    build = '<item objectid="1"/>' * items
    model = (
        '<?xml version="1.0" encoding="UTF-8"?><model unit="millimeter" '
        'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources>'
        f'<object id="1" type="model"><mesh><vertices>{vertices}</vertices>'
        f"<triangles>{triangles}</triangles></mesh></object></resources>"
        f"<build>{build}</build></model>"
    )
    rels = (
        '<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats'
        '.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="r0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>'
    )
    types = (
        '<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.openxmlformats.org/'
        'package/2006/content-types"><Default Extension="rels" ContentType="application/vnd.'
        'openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType='
        '"application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>'
    )
    import io

    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("[Content_Types].xml", types)
        archive.writestr("_rels/.rels", rels)
        archive.writestr("3D/3dmodel.model", model)
    return out.getvalue()


def _cyclic_ifc() -> str:
    """An IFC4 wall whose local placement is placed relative to itself."""
    return (
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('ViewDefinition [DesignTransferView]'),'2;1');\n"
        "FILE_NAME('cycle.ifc','2026-01-01T00:00:00',(''),(''),'','','');\n"
        "FILE_SCHEMA(('IFC4'));\nENDSEC;\nDATA;\n"
        "#1=IFCPROJECT('0YvctVUKr0kugbFTf53O9L',$,'P',$,$,$,$,(#7),#8);\n"
        "#2=IFCCARTESIANPOINT((0.,0.,0.));\n#3=IFCDIRECTION((0.,0.,1.));\n"
        "#4=IFCDIRECTION((1.,0.,0.));\n#5=IFCAXIS2PLACEMENT3D(#2,#3,#4);\n"
        "#7=IFCGEOMETRICREPRESENTATIONCONTEXT($,'Model',3,1.E-05,#5,$);\n"
        "#8=IFCUNITASSIGNMENT((#9));\n#9=IFCSIUNIT(*,.LENGTHUNIT.,$,.METRE.);\n"
        "#10=IFCLOCALPLACEMENT(#11,#5);\n#11=IFCLOCALPLACEMENT(#10,#5);\n"
        "#12=IFCCARTESIANPOINT((0.,0.));\n#13=IFCCARTESIANPOINT((5.,0.));\n"
        "#14=IFCCARTESIANPOINT((5.,0.2));\n#15=IFCCARTESIANPOINT((0.,0.2));\n"
        "#16=IFCPOLYLINE((#12,#13,#14,#15,#12));\n"
        "#17=IFCARBITRARYCLOSEDPROFILEDEF(.AREA.,$,#16);\n"
        "#18=IFCEXTRUDEDAREASOLID(#17,#5,#3,3.);\n"
        "#19=IFCSHAPEREPRESENTATION(#7,'Body','SweptSolid',(#18));\n"
        "#20=IFCPRODUCTDEFINITIONSHAPE($,$,(#19));\n"
        "#21=IFCWALL('2O2Fr$t4X7Zf8NOew3FLOH',$,'W',$,$,#10,#20,$,$);\n"
        "ENDSEC;\nEND-ISO-10303-21;\n"
    )


def _mapped_ifc(wide: int, deep: int) -> str:
    """An IFC4 proxy whose body maps a map ``wide`` times, ``deep`` levels: wide**deep walls."""
    head = _cyclic_ifc().split("#10=IFCLOCALPLACEMENT")[0]  # project, context, units, points
    lines = [
        "#12=IFCCARTESIANPOINT((0.,0.));\n#13=IFCCARTESIANPOINT((5.,0.));",
        "#14=IFCCARTESIANPOINT((5.,0.2));\n#15=IFCCARTESIANPOINT((0.,0.2));",
        "#16=IFCPOLYLINE((#12,#13,#14,#15,#12));",
        "#17=IFCARBITRARYCLOSEDPROFILEDEF(.AREA.,$,#16);",
        "#18=IFCEXTRUDEDAREASOLID(#17,#5,#3,3.);",
        "#19=IFCCARTESIANTRANSFORMATIONOPERATOR3D($,$,#2,$,$);",
        "#100=IFCSHAPEREPRESENTATION(#7,'Body','SweptSolid',(#18));",
        "#101=IFCREPRESENTATIONMAP(#5,#100);",
    ]
    below, n = 101, 200
    for _ in range(deep):
        items = []
        for _ in range(wide):
            lines.append(f"#{n}=IFCMAPPEDITEM(#{below},#19);")
            items.append(f"#{n}")
            n += 1
        lines.append(
            f"#{n}=IFCSHAPEREPRESENTATION(#7,'Body','MappedRepresentation',({','.join(items)}));"
        )
        lines.append(f"#{n + 1}=IFCREPRESENTATIONMAP(#5,#{n});")
        below, n = n + 1, n + 2
    lines.append(f"#{n}=IFCMAPPEDITEM(#{below},#19);")
    lines.append(f"#{n + 1}=IFCSHAPEREPRESENTATION(#7,'Body','MappedRepresentation',(#{n}));")
    lines.append(f"#{n + 2}=IFCPRODUCTDEFINITIONSHAPE($,$,(#{n + 1}));")
    lines.append(f"#{n + 3}=IFCLOCALPLACEMENT($,#5);")
    guid = "1O2Fr$t4X7Zf8NOew3FLOH"
    lines.append(f"#{n + 4}=IFCBUILDINGELEMENTPROXY('{guid}',$,'P',$,$,#{n + 3},#{n + 2},$,$);")
    return head + "\n".join(lines) + "\nENDSEC;\nEND-ISO-10303-21;\n"


def _plan(chains: list) -> dict:
    return {"format": "chainfold-plan", "version": 1, "units": "mm", "edge_length": 10.0,
            "chains": chains}  # fmt: skip


def _chain(index: int, particles: list, curve=None) -> dict:
    return {"index": index, "x": 0.0, "status": "ok", "curve": curve or [[5.0, 0.0]],
            "particles": particles, "error_mm": 0.0, "warnings": []}  # fmt: skip


#: A transform whose last row is not 0 0 0 1: it would divide by the model's depth.
PROJECTIVE = ["1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1", "0", "0", "0", "0.5", "1"]


def build_cases(folder: Path) -> list[Case]:
    """Every hostile case, its files written into ``folder``."""
    f = Path(folder)
    spare = {"fold": "S", "role": "spare", "vertices": [[0, 0], [10, 0], [10, -10], [0, -10]]}
    cases = [
        # a model file that crashes or loops its reader (run in a child process)
        Case("model crash", "IFC placement that refers to itself",
             ["plan", _write(f, "cycle.ifc", _cyclic_ifc())], expect="safe"),
        Case("model crash", "a truncated binary STL",
             ["plan", _write(f, "cut.stl", _binary_stl(np.zeros((10, 3, 3)))[:200])]),
        Case("model crash", "not a model at all, named .glb",
             ["plan", _write(f, "noise.glb", bytes(range(256)) * 64)]),
        # expansion bombs: a small file, a huge expansion
        Case("expansion", "glTF node tree 10 wide, 12 deep",
             ["plan", _write(f, "tree.gltf", _tree_bomb())], needle="triangles"),
        Case("expansion", "IFC mapped items 10 wide, 8 deep",
             ["plan", _write(f, "mapped.ifc", _mapped_ifc(10, 8))], needle="items"),
        Case("expansion", "glTF 100,000 primitives over one buffer",
             ["plan", _write(f, "prims.gltf", _primitive_bomb())], needle="triangles"),
        Case("expansion", "3MF with 500,000 build items",
             ["plan", _write(f, "items.3mf", _3mf_items(500_000))], needle="triangles"),
        Case("expansion", "OBJ polygon fan of 2,000,000 corners",
             ["plan", _write(f, "fan.obj", _fan_obj(2_000_000))], expect="safe"),
        Case("expansion", "1,000,000 sliver triangles across the model",
             ["plan", _write(f, "slivers.stl", _slivers(1_000_000))], needle="crossings"),
        # big JSON
        Case("big JSON", "validate 200,000 chains",
             ["validate", _write(f, "chains.json", json.dumps(_plan([_chain(0, [])] * 200_000)))],
             needle="chains"),
        Case("big JSON", "validate 1,000,000 particles",
             ["validate", _write(f, "particles.json",
                                 json.dumps(_plan([_chain(0, [spare] * 1_000_000)])))],
             needle="particles"),
        Case("big JSON", "validate 2,000,001 curve points",
             ["validate", _write(f, "curve.json",
                                 json.dumps(_plan([_chain(0, [], [[5.0, 0.0]] * 2_000_001)])))],
             needle="points"),
        Case("big JSON", "validate 1,000,000 schedule runs",
             ["validate", _write(f, "runs.json", json.dumps(
                 {**_plan([_chain(0, [])]),
                  "schedule": {"runs": [{"particles": [[0, 0]]}] * 10**6}}))],
             needle="schedule"),
        Case("big JSON", "validate 200 KB of escaped quotes",
             ["validate", _write(f, "quotes.json", '{"w": ["' + '\\"' * 100_000 + '"]}')],
             expect="invalid"),
        Case("big JSON", "analyze a plan with a key twice",
             ["analyze", _write(f, "twice.json", '{"format": "chainfold-plan", "format": "x"}')],
             needle="twice"),
        # options outside physics
        Case("physics", "particle mass 1e30 g", ["plan", "pyramid", "--mass", "1e30"],
             needle="mass"),
        Case("physics", "edge 1e6 mm", ["plan", "pyramid", "--edge", "1e6"], needle="edge"),
        Case("physics", "edge 0.01 mm", ["plan", "pyramid", "--edge", "0.01"], needle="edge"),
        Case("physics", "height 1e-12 mm", ["plan", "pyramid", "--height", "1e-12"],
             needle="height"),
        Case("physics", "pitch 1e-7 mm, 4,096 chains",
             ["plan", "pyramid", "--pitch", "1e-7", "--chains", "4096"], needle="pitch"),
        Case("physics", "depth scale 1e-300",
             ["plan", "pyramid", "--depth-scale", "1e-300"], needle="depth"),
        Case("physics", "a projective transform",
             ["plan", "pyramid", "--transform", *PROJECTIVE],
             needle="projective"),
        # limits that must hold
        Case("limits", "--max-mb inf", ["plan", "pyramid", "--max-mb", "inf"], needle="finite"),
        Case("limits", "an infinite text limit", ["validate", _write(f, "small.json", "{}")],
             env={"CHAINFOLD_MAX_TEXT_BYTES": "inf"}, needle="finite"),
        Case("limits", "the model-size limit from the environment", ["plan", "pyramid"],
             env={"CHAINFOLD_MAX_MODEL_BYTES": "1000"}, needle="limit"),
        Case("limits", "a curve with one 300 KB line",
             ["plan-curve", "--edge", "10", _write(f, "long.csv", "1," + "2" * 300_000 + "\n")],
             needle="line 1"),
        # files named by a project, outputs where -o points
        Case("files", "a project naming /etc/passwd as its example",
             ["plan", _write(f, "p.chainfold.json", json.dumps({"format": "chainfold-project",
                  "version": 1, "model": {"name": "x", "example": "/etc/passwd"}}))]),
        Case("files", "a project naming ../ as its example",
             ["plan", _write(f, "q.chainfold.json", json.dumps({"format": "chainfold-project",
                  "version": 1, "model": {"name": "x", "example": "../../etc/hostname"}}))],
             expect="refused"),
    ]  # fmt: skip
    return cases + _ifc_tessellation_cases(f)


def _ifc_tessellation_cases(f: Path) -> list[Case]:
    """IFC files whose tessellation is huge (tests/support/ifc_bombs.py; needs ifcopenshell)."""
    try:
        import ifcopenshell  # noqa: F401

        from support import ifc_bombs
    except ImportError:
        return []
    return [
        Case("expansion", "IFC 1,000 circle profiles of 1,000 km",
             ["plan", _write(f, "round.ifc", ifc_bombs.circles(1000, 1e6))], needle="triangles"),
        Case("expansion", "IFC 100 swept disks along 99 edges",
             ["plan", _write(f, "disks.ifc", ifc_bombs.swept_disks(100, 100))], needle="edges"),
        Case("expansion", "IFC boolean chain 3,000 cuts deep",
             ["plan", _write(f, "chain.ifc", ifc_bombs.boolean_chain(3000))], needle="boolean"),
    ]  # fmt: skip


@dataclass(frozen=True)
class Outcome:
    kind: str  # ok, refused, traceback, crash, hang, or "exit N, K lines"
    seconds: float
    peak_mb: float  # largest resident size of the command (and the readers it waited for)
    line: str  # the last line it wrote to stderr

    def meets(self, case: Case) -> bool:
        if case.expect == "safe":
            return self.kind in ("ok", "refused")
        if self.kind != case.expect:
            return False
        return self.kind != "refused" or case.needle in self.line


def run_case(case: Case, *, memory_gb: float = 6.0, seconds: float = 120.0) -> Outcome:
    """``chainfold`` on one case, under an address-space cap and a wall-clock limit; its
    peak memory from the kernel's account of it (wait4), its reader child included."""
    cap = int(memory_gb * 2**30)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", **case.env}
    start = time.monotonic()
    with tempfile.TemporaryFile() as err:
        child = subprocess.Popen(
            [sys.executable, "-m", "chainfold.app", *map(str, case.args)],
            preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (cap, cap)),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=err,
            env=env,
        )
        while True:
            pid, status, usage = os.wait4(child.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() - start > seconds:
                child.kill()
                os.wait4(child.pid, 0)
                return Outcome("hang", time.monotonic() - start, 0.0, "")
            time.sleep(0.01)
        child.returncode = os.waitstatus_to_exitcode(status)  # Popen must not wait again
        took = time.monotonic() - start
        err.seek(0)
        text = err.read().decode("utf-8", errors="replace")
    lines = text.strip().splitlines()
    last = lines[-1] if lines else ""
    if child.returncode < 0:
        kind = "crash"
    elif "Traceback" in text:
        kind = "traceback"
    elif child.returncode == 0:
        kind = "ok"
    elif child.returncode == 2 and last.startswith("chainfold ") and " error: " in last:
        kind = "refused"  # one line of error (warnings before it are its own lines)
    elif child.returncode == 1 and last.endswith("problem(s))") and "INVALID" in last:
        kind = "invalid"
    else:
        kind = f"exit {child.returncode}, {len(lines)} lines"
    return Outcome(kind, took, usage.ru_maxrss / 1024, last)
