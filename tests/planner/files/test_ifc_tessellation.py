"""An IFC model's tessellation is counted from its structure before the geometry iterator
starts (planner/files/ifc_cost.py, docs/limits.md): fine circles, shared fine profiles,
swept disks and boolean chains are refused in one line at once; what is within the limits
still loads, and the counts agree with what ifcopenshell makes."""

from __future__ import annotations

import time

import pytest

pytest.importorskip("ifcopenshell", reason="IFC needs the ifc extra")

from support import ifc_bombs  # noqa: E402
from support.limits_helpers import one_line_error, run_capped  # noqa: E402

from chainfold.planner import limits  # noqa: E402
from chainfold.planner.files import load_mesh  # noqa: E402
from chainfold.planner.files.ifc_cost import circle_segments, tessellation_cost  # noqa: E402

#: (name, file text, the refusal's words): each took minutes or gigabytes before.
BOMBS = [
    ("circles", lambda: ifc_bombs.circles(1000, 1e6), "needs about 397,384,000 triangles"),
    ("profile", lambda: ifc_bombs.shared_profile(20_000, 2000), "needs about 160,080,000"),
    ("disks", lambda: ifc_bombs.swept_disks(100, 100), "sweeps 9,900 path edges"),
    ("chain", lambda: ifc_bombs.boolean_chain(3000), "(boolean operations) needs about"),
    ("doubling", lambda: ifc_bombs.boolean_doubling(200), "needs more triangles"),
]


def _products(text: str):
    import ifcopenshell

    model = ifcopenshell.file.from_string(text)
    return model, [p for p in model.by_type("IfcProduct") if p.Representation is not None]


def _iterated_triangles(text: str, kernel: str) -> int:
    """Triangles ifcopenshell's iterator makes of the file with ``kernel`` (the ground truth)."""
    import ifcopenshell.geom

    model, products = _products(text)
    settings = ifcopenshell.geom.settings()
    iterator = ifcopenshell.geom.iterator(
        settings, model, 1, include=products, geometry_library=kernel
    )
    total = 0
    if iterator.initialize():
        while True:
            total += len(iterator.get().geometry.faces) // 3
            if not iterator.next():
                break
    return total


@pytest.mark.parametrize(("name", "build", "words"), BOMBS, ids=[b[0] for b in BOMBS])
def test_a_tessellation_bomb_is_refused_in_one_line_at_once(name, build, words):
    text = build()
    assert len(text) < 1_500_000  # a small file
    start = time.perf_counter()
    with pytest.raises(limits.LimitError, match="over the limit") as refused:
        load_mesh(text.encode(), name=f"{name}.ifc")
    took = time.perf_counter() - start
    line = str(refused.value)
    assert "\n" not in line and line.startswith(f"{name}.ifc") and words in line
    assert "CHAINFOLD_MAX_IFC_" in line
    assert took < 3.0, took


def test_the_command_line_refuses_a_circle_bomb_in_one_line(tmp_path):
    bomb = tmp_path / "round.ifc"
    bomb.write_text(ifc_bombs.circles(1000, 1e6))
    start = time.monotonic()
    result = run_capped(["plan", bomb, "-o", tmp_path / "p.json"], seconds=60)
    one_line_error(result, "round.ifc needs about", "CHAINFOLD_MAX_IFC_TRIANGLES")
    assert time.monotonic() - start < 20 and not (tmp_path / "p.json").exists()


@pytest.mark.parametrize("radius", [0.01, 0.04, 0.5, 20.0, 1000.0])
def test_circle_segments_are_opencascade_s_and_bound_the_hybrid_kernel_s(radius):
    """One extruded circle: 2 n side triangles and n - 2 on each cap, n its segments."""
    n = circle_segments(radius)
    assert _iterated_triangles(ifc_bombs.circles(1, radius), "opencascade") == 4 * n - 4
    made = _iterated_triangles(ifc_bombs.circles(1, radius), "hybrid-cgal-simple-opencascade")
    assert 0.45 * (4 * n - 4) < made <= 4 * n - 4  # CGAL: half as many to 1/sqrt 2


def test_small_files_of_each_kind_load_and_are_not_undercounted():
    for text in (
        ifc_bombs.circles(3, 0.5),
        ifc_bombs.shared_profile(3, 40),
        ifc_bombs.swept_disks(2, 5),
        ifc_bombs.boolean_chain(5),
    ):
        _, products = _products(text)
        cost = tessellation_cost(products)
        made = len(load_mesh(text.encode(), name="small.ifc").mesh.faces)
        assert made > 0
        assert cost.triangles >= 0.9 * made, (cost, made)
        assert cost.triangles <= 3 * made, (cost, made)


def test_the_counts_follow_the_structure():
    _, products = _products(ifc_bombs.swept_disks(3, 11))
    assert tessellation_cost(products).sweep_edges == 3 * 10
    # a chain of k cuts re-cuts the accumulated solid: its boolean work grows with k^2
    works = []
    for depth in (10, 20, 40):
        _, products = _products(ifc_bombs.boolean_chain(depth))
        works.append(tessellation_cost(products).boolean_triangles)
    assert 3.5 < works[2] / works[1] < 4.5 and 3.2 < works[1] / works[0] < 4.5


def test_a_limit_set_in_the_environment_holds(monkeypatch):
    text = ifc_bombs.swept_disks(2, 10).encode()
    assert len(load_mesh(text, name="two.ifc").mesh.faces) > 0
    monkeypatch.setenv("CHAINFOLD_MAX_IFC_SWEEP_EDGES", "10")
    with pytest.raises(limits.LimitError, match="sweeps 18 path edges: over the limit of 10"):
        load_mesh(text, name="two.ifc")
    monkeypatch.setenv("CHAINFOLD_MAX_IFC_SWEEP_EDGES", "inf")
    with pytest.raises(limits.InputError, match="positive, finite"):
        load_mesh(text, name="two.ifc")


def test_the_built_house_is_far_below_every_limit(tmp_path):
    from support.built_models import house_ifc

    model, products = _products(house_ifc(tmp_path / "house.ifc").read_text())
    cost = tessellation_cost(products, 0.001)
    assert 0 < cost.triangles < limits.IFC_TRIANGLES.default / 20
    assert cost.boolean_triangles < limits.IFC_BOOLEAN_TRIANGLES.default / 20
