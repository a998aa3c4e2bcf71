"""Design snapshots and their undo/redo history."""

from chainfold.app.web.design.state import History
from chainfold.planner.display.design import Design
from chainfold.planner.display.placement import Placement
from chainfold.planner.plan_model import DisplaySettings


def _design(chains: int) -> Design:
    return Design(model=None, placement=PLACEMENT, settings=DisplaySettings(chains=chains))


PLACEMENT = Placement()


def test_undo_redo_walks_the_snapshots():
    h = History(_design(1))
    assert h.push(_design(2)) and h.push(_design(3))
    assert h.undo().settings.chains == 2
    assert h.undo().settings.chains == 1
    assert h.undo() is None
    assert h.redo().settings.chains == 2
    assert h.can_redo and h.can_undo


def test_pushing_after_undo_drops_the_redo_branch():
    h = History(_design(1))
    h.push(_design(2))
    h.undo()
    h.push(_design(5))
    assert not h.can_redo and h.current.settings.chains == 5


def test_an_equal_snapshot_is_not_recorded():
    h = History(_design(1))
    assert not h.push(_design(1))
    assert not h.can_undo


def test_a_new_model_clears_edits_and_adjustment():
    from chainfold.planner.display.adjust import Adjust
    from chainfold.planner.display.edits import BrushStroke

    d = (
        _design(4)
        .with_edit(BrushStroke(0, 10, -10, 5, 1))
        .with_placement(PLACEMENT, Adjust(scale=2))
    )
    fresh = d.with_model(object(), PLACEMENT)  # any model object
    assert fresh.edits == () and fresh.adjust == Adjust() and fresh.settings.chains == 4


def test_the_history_reaches_back_through_three_models_and_forgets_older_ones():
    """A model holds its mesh and bytes: steps into a fourth-newest model are dropped, so its
    memory goes; the steps between the kept models all stay."""
    import weakref

    import trimesh

    from chainfold.planner.display.design import Model
    from chainfold.planner.files.meshes import LoadedMesh

    def model(i: int) -> Model:
        loaded = LoadedMesh(
            trimesh.creation.box(), f"m{i}.stl", str(i), "stl", 1.0, "mm", "default", "+z", 1
        )
        return Model(loaded, b"")

    models = [model(i) for i in range(5)]
    gone = weakref.ref(models[0])
    h = History(_design(1))
    for m in models:
        h.push(Design(model=m, placement=PLACEMENT))
        h.push(Design(model=m, placement=PLACEMENT, settings=DisplaySettings(chains=7)))
    del m
    seen = []
    while h.can_undo:
        seen.append(h.undo().model)
    assert [x.name for x in dict.fromkeys(seen)] == ["m4.stl", "m3.stl", "m2.stl"]
    assert len(seen) == 5  # m4's first step, both of m3's and of m2's
    models.clear()
    assert gone() is None
