"""``chainfold plan-curve --svg`` draws every planned particle."""

import json

from chainfold.app.cli import main


def test_svg_has_one_polygon_per_particle(tmp_path):
    curve = tmp_path / "c.csv"
    curve.write_text("u,v\n10,0\n14,-12\n22,-20\n20,-34\n16,-60\n")
    out, svg = tmp_path / "p.json", tmp_path / "p.svg"
    assert main(["plan-curve", str(curve), "--edge", "10", "-o", str(out), "--svg", str(svg)]) == 0
    particles = json.loads(out.read_text())["chains"][0]["particles"]
    text = svg.read_text()
    assert text.startswith("<svg") and text.count("<polygon") == len(particles) > 0
