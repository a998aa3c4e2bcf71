"""The "View" panel: Front / Side / Fit / Viewer camera buttons, the model beside the display,
scene labels, and the colour legend.

The camera itself is ``scene.camera.CameraDirector``'s: the app re-frames after a
load or a display change unless the user moved the camera; a button here always
applies and hands the camera back to the app. *Viewer* also switches the scene to
what a viewer in the room sees (``SceneView.set_viewer``); any other button switches
it back. viser's scene is one for every browser, so the Viewer scene is too.
"""

from __future__ import annotations

import viser

from chainfold.app.web.context import AppContext
from chainfold.app.web.scene.camera import CameraDirector, View
from chainfold.app.web.scene.labels import SceneLabels
from chainfold.app.web.scene.legend import legend_html

__all__ = ["ViewPanel", "CAMERA_BUTTONS"]

#: Button label -> view.
CAMERA_BUTTONS = {"Front": View.FRONT, "Side": View.SIDE, "Fit": View.FIT, "Viewer": View.VIEWER}


class ViewPanel:
    def __init__(self, ctx: AppContext, camera: CameraDirector, labels: SceneLabels) -> None:
        self.ctx = ctx
        self.camera = camera
        self.labels = labels
        camera.viewer_points = ctx.view.viewer_points
        gui = ctx.server.gui
        with gui.add_folder("View"):
            self.buttons = gui.add_button_group(
                "Camera",
                list(CAMERA_BUTTONS),
                hint="Front: straight at the wall, from the rail's height. Side: the chains' "
                "profiles. Fit: the whole display, from the front right. Viewer: what a viewer "
                "standing back sees (a long lens at the display's mid-height), the display's "
                "surface shaded, the model hidden. Each frames what is drawn.",
            )
            self.beside = gui.add_checkbox(
                "Model beside",
                initial_value=False,
                hint="Viewer camera: the model itself beside the display, at the same scale "
                "(the same mm), to compare the two from the front",
            )
            self.show_labels = gui.add_checkbox(
                "Labels",
                initial_value=True,
                hint="Name the tails below the display and the chains that overflow",
            )
            with gui.add_folder("Legend"):
                self.legend = gui.add_html(legend_html())
        self.buttons.on_click(self._clicked)
        self.beside.on_update(self._beside_toggled)
        self.show_labels.on_update(self._labels_toggled)
        # what is redrawn after a plan or its analysis (labels, selection, outlines) stays
        # hidden in the Viewer scene
        ctx.on_result(lambda _result: ctx.view.hide_for_viewer())
        ctx.on_analysis(lambda _result: ctx.view.hide_for_viewer())

    def _clients(self, event: viser.GuiEvent):
        if event.client is not None:
            return [event.client]
        return list(self.ctx.server.get_clients().values())

    def _clicked(self, event: viser.GuiEvent) -> None:
        view = CAMERA_BUTTONS[event.target.value]
        was = self.ctx.view.options.viewer
        self.ctx.view.set_viewer(view == View.VIEWER)
        result = self.ctx.session.result
        if was and view != View.VIEWER and result is not None:
            self.ctx.view.show_selection(result.plan, self.ctx.selected)
        for client in self._clients(event):
            self.camera.show(client, view)

    def _beside_toggled(self, event: viser.GuiEvent) -> None:
        self.ctx.view.set_beside(bool(self.beside.value))
        if self.ctx.view.options.viewer:  # frame the display and the model together
            for client in self._clients(event):
                self.camera.show(client, View.VIEWER)

    def _labels_toggled(self, event: viser.GuiEvent) -> None:
        self.labels.visible = bool(self.show_labels.value)
        result = self.ctx.session.result
        self.labels.show(result.plan if result else None)
        self.ctx.view.hide_for_viewer()
