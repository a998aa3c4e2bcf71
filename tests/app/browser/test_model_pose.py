"""In Chromium: the model drawn by its node pose (file-frame mesh, placement as a similarity)
looks like the same model placed in Python and sent in the display frame."""

from __future__ import annotations

import numpy as np
import pytest

from chainfold.app.web.app import WebApp
from chainfold.planner.files.models import example_names, read_example
from chainfold.planner.plan_model import DisplaySettings

from .helpers import open_app, scene_region, still_canvas_image, sync_browser


def _model_only(app: WebApp) -> None:
    """Hide everything but the model, opaque, so the pictures compare the model alone."""
    app.view.options.model_opacity = 1.0
    for name in ("/chains", "/rungs", "/curves", "/selection"):
        app.server.scene.remove_by_name(name)


def test_node_pose_draws_the_model_where_the_placed_mesh_is(page):
    if not example_names():
        pytest.skip("no bundled example models")
    app = WebApp(
        port=0,
        model=read_example(example_names()[0]),
        settings=DisplaySettings(chains=6, pitch=30.0, particles_per_chain=60, height=200.0),
    )
    try:
        assert app.wait_idle(60)
        open_app(page, f"http://localhost:{app.server.get_port()}")
        _model_only(app)
        result = app.session.result
        mesh = result.design.model.loaded.mesh
        placed = result.placed
        app.view.show_model(placed.vertices, placed.faces)  # the old way: display frame
        sync_browser(app.server, page)
        sent = scene_region(still_canvas_image(page)).astype(float)
        app.view.show_model(mesh.vertices, mesh.faces, placed.transform)  # file frame + pose
        sync_browser(app.server, page)
        posed = scene_region(still_canvas_image(page)).astype(float)
        background = np.median(sent.reshape(-1, 3), axis=0)
        model_pixels = np.linalg.norm(sent - background, axis=2) > 30
        assert model_pixels.mean() > 0.01  # the model is on screen
        differ = np.linalg.norm(sent - posed, axis=2) > 30
        assert differ.mean() < 0.002, f"{differ.mean():.4f} of the pixels differ"
    finally:
        app.stop()
