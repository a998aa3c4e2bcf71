"""The "Display" panel: the physical display's settings, each with its unit; a change re-plans.

The numbers are checked fields (number_field): a text that is not a number is refused
there. A number the planner refuses (DisplaySettings raises InputError, a limit of
docs/limits.md included) gives a notification and the field goes back to the design's
value. Settings that make a slow re-plan (hundreds of chains) are asked about first, in a
dialog. The fields are shared by every browser (docs/app.md "Several browsers"):

- a committed field changes only its own setting of the current design (read under the
  session's lock), never the values other fields happen to hold, so two changes at once
  both count and the one committed last wins;
- every change, undo, redo and published plan is followed by ``show_design``, which
  reads the current design under this panel's lock and shows it to every client, so a
  snapshot taken before a newer change can never be shown after it.
"""

from __future__ import annotations

import threading

import viser

from chainfold.app.web.context import AppContext, Tone
from chainfold.app.web.design.session import PlanResult
from chainfold.app.web.number_field import add_number_field
from chainfold.app.web.panels.guidance import slow_settings_caution
from chainfold.app.web.shared_fields import show
from chainfold.planner import limits
from chainfold.planner.display.design import Design
from chainfold.planner.display.regions import FillMode
from chainfold.planner.errors import InputError

__all__ = ["DisplayPanel"]

FILL = "fill"


def changed(design: Design, name: str, value) -> Design:
    """``design`` with one display setting (a DisplaySettings field name, or "fill") set to
    ``value``; the same object when nothing changes. InputError for a refused value.

    A standoff equal to the one the edge length gives (l/2) keeps following the edge length.
    """
    if name == FILL:
        fill = FillMode.parse(value).value
        return design if fill == design.fill else design.with_fill(fill)
    current = design.settings
    if name == "standoff" and current.standoff is None and value == current.bracket_standoff:
        return design
    settings = current.with_(**{name: value})
    return design if settings == current else design.with_settings(settings)


class DisplayPanel:
    def __init__(self, ctx: AppContext) -> None:
        self.ctx = ctx
        s = ctx.session.design.settings
        gui = ctx.server.gui
        with gui.add_folder("Display"):
            self.chains = add_number_field(
                ctx,
                "Chains",
                s.chains,
                whole=True,
                low=1,
                high=512,
                hint="Chains hanging from the rail, side by side; the display's width is "
                "chains × pitch",
            )
            self.pitch = add_number_field(
                ctx, "Pitch (mm)", s.pitch, low=0.1, hint="Distance between chains"
            )
            self.edge = add_number_field(
                ctx,
                "Edge length (mm)",
                s.edge_length,
                low=0.1,
                hint="Length l of a particle's rigid edge: the size of one fold",
            )
            self.particles = add_number_field(
                ctx,
                "Particles per chain",
                s.particles_per_chain,
                whole=True,
                low=1,
                high=int(limits.PARTICLES.value()),  # docs/limits.md
                hint="Particles in each chain; a curve that needs more overflows",
            )
            self.height = add_number_field(
                ctx,
                "Height (mm)",
                s.height,
                low=1.0,
                hint="How far below the rail the display reaches (the model is fitted into it)",
            )
            self.standoff = add_number_field(
                ctx,
                "Standoff (mm)",
                s.bracket_standoff,
                low=0.0,
                hint="Bracket distance from the wall; l/2 keeps particles in front of it",
            )
            self.mass = add_number_field(
                ctx,
                "Particle mass (g)",
                s.particle_mass_g,
                low=0.01,
                hint="Weight of one particle: the thread force a fold needs grows with it "
                "(Forces panel)",
            )
            self.fill = gui.add_dropdown(
                "Fill",
                options=[m.value for m in FillMode],
                initial_value=ctx.session.design.fill,
                hint="How pieces of a slice that do not touch the wall are handled",
            )
        self._modals: dict[int, tuple] = {}  # client id -> (open dialog, the settings it asks)
        self._show_lock = threading.Lock()
        for name, field in self._numbers().items():
            field.on_update(
                lambda event, name=name: self._changed(event.client, name, event.target.value)
            )
        self.fill.on_update(
            lambda event: event.client and self._changed(event.client, FILL, self.fill.value)
        )
        ctx.on_design(self.show_design)
        ctx.on_result(self._result_shown)

    def _numbers(self) -> dict:
        """The number fields by the DisplaySettings field each sets."""
        return {
            "chains": self.chains,
            "pitch": self.pitch,
            "edge_length": self.edge,
            "particles_per_chain": self.particles,
            "height": self.height,
            "standoff": self.standoff,
            "particle_mass_g": self.mass,
        }

    def _changed(self, client: viser.ClientHandle | None, name: str, value) -> None:
        """``client`` set the setting ``name`` to ``value``: change it in the current design."""

        def update(design: Design) -> Design:
            return changed(design, name, value)

        try:
            design = self.ctx.session.design
            target = update(design)
            caution = slow_settings_caution(target.settings)
            if caution and not slow_settings_caution(design.settings) and client:
                self._confirm(client, caution, update, (target.settings, target.fill))
            else:
                self.ctx.session.change(update)
        except (InputError, ValueError, TypeError) as error:
            self.ctx.notify(client, "Display settings not changed", str(error), Tone.ERROR)
        # Whatever won (this change, another browser's, or neither), every client shows it.
        self.show_design()

    def _result_shown(self, result: PlanResult) -> None:
        """A plan of the current design is on screen: every client's fields show its design.

        Only what differs is sent: a plan lands while someone types or picks, and their
        text or pick may still be on its way to the server; the same value sent again
        would put the old one back under their cursor."""
        design = self.ctx.session.design
        if result.design is design or result.design == design:
            self.show_design(resend=False)

    def _confirm(self, client: viser.ClientHandle, caution: str, update, key) -> None:
        """Ask before settings that make a slow re-plan (guidance.slow_settings_caution).

        The same settings asked again keep the open dialog. Until the answer, the fields
        show the current design (the dialog names what it asks)."""
        previous = self._modals.pop(client.client_id, None)
        if previous is not None:
            if previous[1] == key:
                self._modals[client.client_id] = previous
                return
            previous[0].close()
        with client.gui.add_modal("This will take a while") as modal:
            client.gui.add_markdown(caution)
            apply = client.gui.add_button("Plan it", color="orange")
            cancel = client.gui.add_button("Keep the current settings")
        self._modals[client.client_id] = (modal, key)

        @apply.on_click
        def _(event: viser.GuiEvent) -> None:
            self._modals.pop(client.client_id, None)
            modal.close()
            try:
                self.ctx.session.change(update)
            except InputError as error:
                self.ctx.notify(client, "Display settings not changed", str(error), Tone.ERROR)
            self.show_design()

        @cancel.on_click
        def _(event: viser.GuiEvent) -> None:
            self._modals.pop(client.client_id, None)
            modal.close()
            self.show_design()

    def show_design(self, design: Design | None = None, resend: bool = True) -> None:
        """Every client's fields show the session's current design.

        ``design`` (what a listener was handed) is not used: a snapshot may be older than
        the design by the time it is shown; the current one is read under the lock, so the
        last show always shows the last design. ``resend``: send Fill even when the server
        holds its value already (after a change: another client may show another; a
        number field sends what it has not shown, number_field)."""
        with self._show_lock:
            current = self.ctx.session.design
            s = current.settings
            values = {
                "chains": s.chains,
                "pitch": s.pitch,
                "edge_length": s.edge_length,
                "particles_per_chain": s.particles_per_chain,
                "height": s.height,
                "standoff": s.bracket_standoff,
                "particle_mass_g": s.particle_mass_g,
            }
            for name, field in self._numbers().items():
                field.show(values[name])
            if resend or self.fill.value != current.fill:
                show(self.fill, current.fill)
