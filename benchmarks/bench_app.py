"""Benchmark: from a display field's change in a browser to the updated scene in that browser.

Run with ``python3 dev.py bench app`` (``--profile``: also cProfile's top functions of the
plan; ``--budget``: keep the fit to the particle budget).
A 100k-face model (a bumpy relief, written as STL and read like an upload) on a display of
32 chains. One browser tab is connected: a websocket client speaking viser's protocol, so
the server serialises and sends every message as it does for a browser. The clock starts
when the tab sends the field's new value (the message a browser sends when a number field
changes) and stops when the tab has received everything the server queued for the new plan:
the scene, the labels, the selection and every panel (a marker value the benchmark sets at
the end of the app's publish, after all of them and before the app sends them, arrives
last). Each change is split into
its stages: the field's message to ``Session.change`` (the settle: a typed number is
committed once it has rested, app/web/number_field.py), the plan (``MeshPipeline.compute``:
place, section, plan, fidelity figures), ``SceneView.show_plan``, the rest of the publish
(labels, selection, panels), and the sending to the tab. The target's span is from
``Session.change`` (the committed change) to the tab's having it all.

Changes measured: particles per chain (curves cached, only re-planning), pitch (the model
is sectioned again: every chain is new) and a brush stroke (``session.change`` as the brush's
scene callback calls it; curves cached). The baseline, measured in the same run, is the same
change with the planner's memo and the pipeline's caches emptied first (what it costs
uncached). The fidelity figures of the pitch change's plan are also timed against the
straightforward reference implementation (tests/planner/display/fidelity_reference.py), asserting
the same figures. The target is under 150 ms for the whole change.

Printed besides the wall times: the CPU time of the plan, of the publish, of viser's network
thread and of the whole server process (what the machine's load does not lengthen), the load
average, and where the re-planner's CPU time goes by stage of the plan (sectioning, regions,
gap closing, the strip planner, walks, fidelity figures, kinematics, relief) and of the
publish (chains, labels, camera framing, selection, panels), over as many changes again.
"""

from __future__ import annotations

import cProfile
import io
import multiprocessing
import os
import pstats
import statistics
import sys
import threading
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import msgspec
import numpy as np
import trimesh
import viser
import zstandard
from websockets.sync.client import connect

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "planner" / "display"))

from fidelity_reference import reference_fidelity  # noqa: E402

from chainfold.app.web.app import WebApp  # noqa: E402
from chainfold.planner.display import chain_plans, sections, stages  # noqa: E402
from chainfold.planner.display.chain_memo import MEMO  # noqa: E402
from chainfold.planner.display.edits import BrushStroke  # noqa: E402
from chainfold.planner.display.fidelity import chain_fidelity  # noqa: E402
from chainfold.planner.files.models import read_model  # noqa: E402
from chainfold.planner.plan_model import DisplaySettings  # noqa: E402

FACES = 100_000
CHAINS = 32
REPEATS = 5
TARGET_MS = 150.0
STAGES = ("plan", "show_plan", "panels", "send")


def relief_stl() -> bytes:
    """A 100k-face closed bumpy blob, as binary STL bytes."""
    count = int(np.sqrt(FACES / 4)) + 1
    sphere = trimesh.creation.uv_sphere(radius=100.0, count=[count, count])
    v = sphere.vertices
    bumps = 1 + 0.15 * np.sin(v[:, 0] / 9) * np.cos(v[:, 2] / 13)
    mesh = trimesh.Trimesh(v * bumps[:, None] * [1.0, 0.6, 1.3], sphere.faces, process=False)
    out = io.BytesIO()
    mesh.export(out, file_type="stl")
    return out.getvalue()


class BrowserTab:
    """A browser tab in a process of its own (as a browser is: its decoding does not
    take the server's interpreter lock): a ``TabClient`` driven through a pipe."""

    def __init__(self, url: str) -> None:
        context = multiprocessing.get_context("spawn")
        self._pipe, child = context.Pipe()
        self._process = context.Process(target=_tab_process, args=(url, child), daemon=True)
        self._process.start()
        if self._pipe.recv() != "connected":
            raise SystemExit("the benchmark's tab could not connect")

    def send_value(self, uuid: str, value) -> float:
        """Send a field's new value; returns the time it was sent (perf_counter)."""
        self._pipe.send(("send", uuid, value))
        return self._pipe.recv()

    def wait_for(self, uuid: str, value: str, timeout: float = 120.0) -> float:
        """The time (perf_counter, one clock for every process) ``value`` arrived."""
        self._pipe.send(("wait", uuid, value, timeout))
        answer = self._pipe.recv()
        if isinstance(answer, str):
            raise TimeoutError(answer)
        return answer

    def close(self) -> None:
        self._pipe.send(("close",))
        self._process.join(5)


def _tab_process(url: str, pipe) -> None:
    """The tab's process: connect, then answer the benchmark's requests."""
    tab = TabClient(url)
    pipe.send("connected")
    while True:
        request = pipe.recv()
        if request[0] == "send":
            pipe.send(tab.send_value(request[1], request[2]))
        elif request[0] == "wait":
            try:
                pipe.send(tab.wait_for(*request[1:]))
            except TimeoutError as error:
                pipe.send(str(error))
        else:
            tab.close()
            return


class TabClient:
    """A websocket client of the app's viser server: receives what a browser tab receives
    and sends a field's change as a browser does (a GuiUpdateMessage)."""

    def __init__(self, url: str) -> None:
        self._socket = connect(
            url.replace("http", "ws", 1),
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
        )
        self._unzip = zstandard.ZstdDecompressor()
        self._seen: dict[tuple[str, str], float] = {}
        self._arrived = threading.Condition()
        self._thread = threading.Thread(target=self._receive, daemon=True)
        self._thread.start()
        # a browser counts as connected once it has sent its camera
        self._send(
            {
                "type": "ViewerCameraMessage",
                "wxyz": (1.0, 0.0, 0.0, 0.0),
                "position": (0.0, -1000.0, 0.0),
                "fov": 0.9,
                "near": 0.01,
                "far": 1e5,
                "image_height": 900,
                "image_width": 1400,
                "look_at": (0.0, 0.0, 0.0),
                "up_direction": (0.0, 0.0, 1.0),
            }
        )

    def send_value(self, uuid: str, value) -> float:
        """Send a field's new value; returns the time it was sent."""
        sent = time.perf_counter()
        self._send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
        return sent

    def _send(self, message: dict) -> None:
        self._socket.send(msgspec.msgpack.encode(message))

    def wait_for(self, uuid: str, value: str, timeout: float = 120.0) -> float:
        """The time the GUI value ``value`` of ``uuid`` arrived (waiting for it)."""
        with self._arrived:
            if not self._arrived.wait_for(lambda: (uuid, value) in self._seen, timeout):
                raise TimeoutError(f"the tab did not receive {value!r} within {timeout} s")
            return self._seen[(uuid, value)]

    def close(self) -> None:
        self._socket.close()

    def _receive(self) -> None:
        try:
            for raw in self._socket:
                now = time.perf_counter()
                size = int.from_bytes(raw[:8], "little")
                packed = int.from_bytes(raw[8:16], "little")
                inner = self._unzip.decompress(raw[16 : 16 + packed], max_output_size=size)
                for message in msgspec.msgpack.decode(inner)["messages"]:
                    if message.get("type") == "GuiUpdateMessage":
                        value = message["updates"].get("value")
                        if isinstance(value, str):
                            with self._arrived:
                                self._seen[(message["uuid"], value)] = now
                                self._arrived.notify_all()
        except Exception:  # the socket closes at the end of the run
            return


class Timeline:
    """Wraps the app's stages to note when each one ends, and sets a marker value at the
    end of the publish (after the scene, labels, selection and panels, before the app
    sends them) for the tab. Notes the server process's CPU time (all its threads) and
    its network thread's (viser's event loop: serialising and sending every message) at
    the change, for ``time_change`` to read again when the tab has it all."""

    def __init__(self, app: WebApp) -> None:
        self.app = app
        self.marks: dict[str, float] = {}
        self.computed = 0
        self.marker = app.server.gui.add_text("benchmark marker", "0", visible=False)
        self.analysed = threading.Event()
        self._count = 0
        session, pipeline, view = app.session, app.pipeline, app.view
        self._wrap(session, "change", "change", before=True)
        self._wrap(pipeline, "compute", "plan")
        self.network = network_clock(app)
        change = session.change

        def clocked(*args, **kwargs):
            self.marks.setdefault("change_process", time.process_time())
            self.marks.setdefault("change_network", time.clock_gettime(self.network))
            return change(*args, **kwargs)

        session.change = clocked
        compute = pipeline.compute

        def cpu_timed(*args, **kwargs):  # the plan's CPU time: what the machine's load hides
            start = time.thread_time()
            try:
                return compute(*args, **kwargs)
            finally:
                if threading.current_thread().name == "chainfold-replanner":
                    self.marks.setdefault("plan_cpu", time.thread_time() - start)
                    self.marks.setdefault("planned_cpu", time.thread_time())

        pipeline.compute = cpu_timed
        self._wrap(view, "show_plan", "show_plan")
        result_published = app.ctx.result_published  # the publish's last step: the panels

        def panels(result):
            try:
                return result_published(result)
            finally:
                if threading.current_thread().name == "chainfold-replanner":
                    self.marks.setdefault("panels", time.perf_counter())
                    self.marks.setdefault("published_cpu", time.thread_time())
                    self.marker.value = self.expected

        app.ctx.result_published = panels
        analyse = app._analyse  # called when the publish has sent everything

        def published(result):
            try:
                analyse(result)
            finally:
                self.analysed.set()

        app._analyse = published

    def arm(self) -> str:
        self._count += 1
        self.marks.clear()
        self.computed = 0
        self.analysed.clear()
        self.expected = str(self._count)
        return self.expected

    def _wrap(self, owner, name: str, label: str, before: bool = False) -> None:
        original = getattr(owner, name)

        def timed(*args, **kwargs):
            # the re-planner's own calls (the fix check's dry runs use the pipeline too)
            own = label == "change" or threading.current_thread().name == "chainfold-replanner"
            if before and own:
                self.marks.setdefault(label, time.perf_counter())
            try:
                return original(*args, **kwargs)
            finally:
                if not before and own:  # the first of each after arm(): the change's own
                    self.marks.setdefault(label, time.perf_counter())
                self.computed += own and label == "plan"

        setattr(owner, name, timed)


def field_uuid(app: WebApp, label: str) -> str:
    """The uuid of the GUI input labelled ``label`` (the Display panel's field)."""
    for uuid, handle in app.server.gui._gui_input_handle_from_uuid.items():
        if getattr(handle, "label", None) == label:
            return uuid
    raise SystemExit(f"no GUI field labelled {label!r}")


def network_clock(app: WebApp) -> int:
    """The CPU clock of viser's network thread (its event loop: it serialises, compresses
    and sends every message)."""
    thread = getattr(app.server._websock_server, "_server_thread", None)
    if thread is None or thread.ident is None:
        raise SystemExit("viser's network thread was not found")
    return time.pthread_getcpuclockid(thread.ident)


def uncached(app: WebApp) -> None:
    """Empty the planner's memo and the pipeline's caches (the baseline: a first run)."""
    MEMO.clear()
    app.pipeline._placed.clear()
    app.pipeline._curves.clear()


class DryRuns:
    """When the fix check's dry runs start and end (``MeshPipeline.compute`` in its
    thread): the "fix check on" row makes its change once one has begun, and says how
    long the stale one ran on after the change."""

    def __init__(self, app: WebApp) -> None:
        self.begun = threading.Event()
        self.ended: list[float] = []
        compute = app.pipeline.compute

        def watched(*args, **kwargs):
            if threading.current_thread().name != "chainfold-fix-check":
                return compute(*args, **kwargs)
            self.begun.set()
            try:
                return compute(*args, **kwargs)
            finally:
                self.ended.append(time.perf_counter())

        app.pipeline.compute = watched


#: How far into a dry run of the fix check the "fix check on" row makes its change (s).
INTO_DRY_RUN_S = 0.02


def time_change(app, tab, timeline, start, during_check: DryRuns | None = None) -> dict[str, float]:
    """One change: ``start()`` makes it and returns when it was made; ms per stage.

    "settle" is the field's message to ``Session.change`` (a typed number is committed
    once it has rested for number_field.SETTLE_S); "total" is from ``Session.change`` to
    the tab's receiving the marker, the target's span; "typed" adds the settle.
    ``during_check``: made INTO_DRY_RUN_S into a dry run of the fix check of the last
    plan (in the background, with the same pipeline; its settle time passed), else once
    the check is done; "stale_ran" is how long that dry run ran on after the change."""
    assert app.wait_idle(120)
    timeline.analysed.wait(120)  # the previous change's fold-time analysis is done
    checker = getattr(app, "fix_checker", None)
    if checker is not None and during_check is None:
        checker.wait_idle(120)
    elif during_check is not None:
        during_check.begun.clear()  # (the previous check's; this plan's starts after settling)
        if not during_check.begun.wait(30):
            raise SystemExit("the fix check of the last plan ran no dry run")
        time.sleep(INTO_DRY_RUN_S)
        during_check.ended.clear()
    expected = timeline.arm()
    started = start()
    arrived = tab.wait_for(timeline.marker._impl.uuid, expected)
    process, network = time.process_time(), time.clock_gettime(timeline.network)
    timeline.analysed.wait(120)
    m = timeline.marks
    out, last = {"settle": (m["change"] - started) * 1000}, m["change"]
    for name, end in zip(STAGES, [m["plan"], m["show_plan"], m["panels"], arrived], strict=True):
        out[name], last = (end - last) * 1000, end
    out["total"] = (arrived - m["change"]) * 1000
    out["typed"] = (arrived - started) * 1000
    out["plan_cpu"] = m["plan_cpu"] * 1000
    out["scene_cpu"] = (m["published_cpu"] - m["planned_cpu"]) * 1000
    out["send_cpu"] = (network - m["change_network"]) * 1000
    out["server_cpu"] = (process - m["change_process"]) * 1000
    if timeline.computed != 1:
        raise SystemExit(f"{timeline.computed} plans were computed for one change")
    if during_check is not None:
        ended = during_check.ended[0] if during_check.ended else m["change"]
        out["stale_ran"] = max(ended - m["change"], 0.0) * 1000
    return out


def main() -> int:
    data = relief_stl()
    model = read_model(data, "relief.stl")
    faces = len(model.loaded.mesh.faces)
    settings = DisplaySettings(chains=CHAINS, pitch=15.0, particles_per_chain=120, height=300.0)
    app = WebApp(port=0, model=model, settings=settings)
    assert app.wait_idle(120)
    if "--budget" not in sys.argv:
        # The targets are for the re-slice itself, the placement fixed: the fit to the
        # particle budget re-plans at several scales on a display change (--budget times that).
        app.session.change(lambda d: d.with_placement(replace(d.placement, fit="size")))
        assert app.wait_idle(120)
    timeline = Timeline(app)
    timeline.analysed.set()
    tab = BrowserTab(app.url)
    time.sleep(1.0)  # the tab receives the scene so far
    print(f"model: {faces:,} faces; display: {CHAINS} chains x {settings.particles_per_chain}")
    particles, pitch = field_uuid(app, "Particles per chain"), field_uuid(app, "Pitch (mm)")
    counter = iter(range(1, 10_000))

    def field_change(uuid: str, value):
        field = app.server.gui._gui_input_handle_from_uuid[uuid]
        return lambda: tab.send_value(uuid, type(field.value)(value))

    def brush():
        k = next(counter)
        stroke = BrushStroke(0.0, 60.0, -150.0 + 0.5 * k, radius=40.0, strength=5.0)
        started = time.perf_counter()
        app.session.change(lambda d: d.with_edit(stroke))
        return started

    def pitch_change():
        return field_change(pitch, 15.0 + 0.01 * next(counter))()

    def pitch_committed():
        """The pitch changed as its field commits it (``Session.change``): a typed value
        waits number_field.SETTLE_S before that, long enough for a dry run to end."""
        value = 15.0 + 0.01 * next(counter)
        started = time.perf_counter()
        app.session.change(lambda d: d.with_settings(d.settings.with_(pitch=value)))
        return started

    cases = {
        # a new value every time: nothing of it planned before
        "particles per chain": lambda: field_change(particles, 120 + next(counter))(),
        "pitch (re-section)": pitch_change,
        "brush stroke": brush,
    }
    failed = False
    rows = {}
    breakdown = Breakdown(profile="--profile" in sys.argv)
    load = os.getloadavg()
    for name, start in cases.items():
        runs = [time_change(app, tab, timeline, start) for _ in range(REPEATS)]
        base = []
        for _ in range(REPEATS):
            uncached(app)
            base.append(time_change(app, tab, timeline, start)["total"])
        rows[name] = (runs, statistics.median(base))
        breakdown.measure(name, app, tab, timeline, start)
    check_note = ""
    if getattr(app, "fix_checker", None) is not None:
        dry = DryRuns(app)
        runs = [time_change(app, tab, timeline, pitch_committed, dry) for _ in range(REPEATS)]
        rows["pitch, fix check on"] = (runs, rows["pitch (re-section)"][1])
        check_note = (
            f";\n fix check on: the pitch committed (Session.change) {INTO_DRY_RUN_S * 1000:.0f}"
            " ms into a dry run of the last plan's fixes (after their settle time,"
            " fixes.SETTLE_S); that stale dry run ran on for a median "
            f"{statistics.median(r['stale_ran'] for r in runs):.1f} ms after Session.change"
        )
    print(f"{'change':20s} {'total ms':>9s} " + " ".join(f"{s:>9s}" for s in STAGES), end="")
    print(f" {'uncached':>9s} {'ratio':>6s}  target    {'settle':>7s} {'typed':>7s}")
    for name, (runs, base) in rows.items():
        median = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
        ok = median["total"] < TARGET_MS
        failed |= not ok and name in cases
        stages_ms = " ".join(f"{median[s]:9.1f}" for s in STAGES)
        verdict = f"{'<' if ok else '>='} {TARGET_MS:.0f} ms"
        print(
            f"{name:20s} {median['total']:9.1f} {stages_ms} {base:9.1f} "
            f"{median['total'] / base:6.2f}  {verdict}  {median['settle']:7.1f} "
            f"{median['typed']:7.1f}"
        )
    print(
        "(medians; total: from Session.change to the tab's having it all, the target's span;"
        " uncached: the same change with the memo and caches emptied first;\n settle: the "
        "field's message to Session.change (a typed number is committed once it has rested "
        "number_field.SETTLE_S); typed: settle + total" + check_note + ")"
    )
    heads = ("plan CPU", "scene CPU", "send CPU", "server CPU")
    print(f"\n{'change':20s} " + " ".join(f"{h:>10s}" for h in heads))
    for name, (runs, _) in rows.items():
        median = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
        cpu = ("plan_cpu", "scene_cpu", "send_cpu", "server_cpu")
        print(f"{name:20s} " + " ".join(f"{median[k]:10.1f}" for k in cpu))
    print(
        "(medians, ms: CPU time, which other work on the machine does not lengthen; plan: the"
        " plan's, scene: the publish's (scene, labels, framing, panels), both in the\n"
        " re-planner's thread; send: viser's network thread (serialising, compressing,"
        " sending) from Session.change to the tab's having it all; server: the whole\n"
        " server process over that span (every thread, the fix check's first dry runs"
        f" included); load average {load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at"
        f" the end, {os.cpu_count()} cores)"
    )
    breakdown.report(app)
    fidelity_against_reference(app)
    model_scene(app)
    tab.close()
    app.stop()
    return 1 if failed else 0


def fidelity_against_reference(app: WebApp) -> None:
    """The fidelity figures of the last pitch change's chains: the planner's
    (``chain_fidelity``) against the straightforward reference, the same figures asserted."""
    design = app.session.design
    checker = getattr(app, "fix_checker", None)
    if checker is not None:
        checker.wait_idle(120)
    calls = []

    def recorded(*args):
        calls.append(args)
        return chain_fidelity(*args)

    chain_plans.chain_fidelity = recorded
    try:
        MEMO.clear()
        app.pipeline.compute(design)
    finally:
        chain_plans.chain_fidelity = chain_fidelity
    fast_ms, got = _median_ms(lambda: [chain_fidelity(*args) for args in calls], cpu=True)
    ref_ms, want = _median_ms(lambda: [reference_fidelity(*args[:4]) for args in calls], 1, True)
    for a, b in zip(got, want, strict=True):
        assert a == b, (a, b)  # the four figures, exactly (as_dict rounds them)
    print(
        f"{'fidelity figures':20s} {fast_ms:9.1f} ms CPU for the {len(calls)} chains of a "
        f"re-section (uncached); the straightforward reference {ref_ms:.1f} ms: ratio "
        f"{fast_ms / ref_ms:.3f}, the same figures"
    )


def _median_ms(function, repeats: int = REPEATS, cpu: bool = False):
    clock = time.thread_time if cpu else time.perf_counter
    times, result = [], None
    for _ in range(repeats):
        start = clock()
        result = function()
        times.append((clock() - start) * 1000)
    return statistics.median(times), result


def model_scene(app: WebApp) -> None:
    """Placing the drawn model anew: its node pose, against re-sending the placed mesh."""
    placed = app.session.result.placed
    mesh = app.session.design.model.loaded.mesh
    view = app.view
    # the old way: the mesh placed in Python and sent again (fresh arrays, as a new placement)
    resend, _ = _median_ms(lambda: view.show_model(placed.vertices.copy(), placed.faces))
    view.show_model(mesh.vertices, mesh.faces, placed.transform)
    pose, _ = _median_ms(lambda: view.show_model(mesh.vertices, mesh.faces, placed.transform))
    print(
        f"{'model placed anew':20s} {pose:9.1f} ms (node pose); baseline: the placed mesh sent "
        f"again {resend:.1f} ms: ratio {pose / resend:.2f}"
    )


class Breakdown:
    """Where each change's CPU time goes in the re-planner's thread, by stage of the plan
    and of the publish (the scene, labels, framing, panels), measured over REPEATS more
    changes with those functions wrapped (each wrapper costs a microsecond a call); with
    ``--profile`` also cProfile's top functions over as many more (the profiler slows
    what it watches)."""

    PLAN = (
        (sections, "section_segments", "section the mesh"),
        (sections, "chain_curve", "regions and curves"),
        (chain_plans, "seen_region", "gap closing (seen region)"),
        (chain_plans, "strip_curve", "strip planner's region"),
        (chain_plans, "plan_curve", "walks"),
        (chain_plans, "chain_fidelity", "fidelity figures"),
        (chain_plans, "forward", "kinematics"),
        (stages, "with_relief", "visible relief"),
    )

    def __init__(self, profile: bool) -> None:
        self.profile = profile
        self.rows: dict[str, dict[str, float]] = {}
        self.top: dict[str, str] = {}

    def scene(self, app: WebApp) -> tuple:
        """The publish's stages (owner, attribute, label): what builds the scene."""
        return (
            (app.view, "show_plan", "chains, rungs, curves"),
            (app.labels, "show", "labels"),
            (app, "_frame", "camera framing"),
            (app.view, "show_selection", "selection"),
            (app.ctx, "result_published", "panels"),
        )

    def measure(self, name, app, tab, timeline, start) -> None:
        spent: dict[str, float] = defaultdict(float)
        originals = []
        for owner, function, label in (*self.PLAN, *self.scene(app)):
            original = getattr(owner, function)
            originals.append((owner, function, original))
            setattr(owner, function, self._timed(original, label, spent))
        compute = app.pipeline.compute
        profile = cProfile.Profile()
        profiling = False

        def profiled(*args, **kwargs):
            if threading.current_thread().name != "chainfold-replanner":
                return compute(*args, **kwargs)  # the fix check's dry runs
            if profiling:
                profile.enable()
                try:
                    return compute(*args, **kwargs)
                finally:
                    profile.disable()
            thread = time.thread_time()
            try:
                return compute(*args, **kwargs)
            finally:
                spent["plan"] += time.thread_time() - thread

        app.pipeline.compute = profiled
        try:
            for _ in range(REPEATS):
                time_change(app, tab, timeline, start)
            for owner, function, original in reversed(originals):
                setattr(owner, function, original)
            originals = []
            profiling = True
            for _ in range(REPEATS if self.profile else 0):
                time_change(app, tab, timeline, start)
        finally:
            app.pipeline.compute = compute
            for owner, function, original in reversed(originals):
                setattr(owner, function, original)
        self.rows[name] = {k: v * 1000 / REPEATS for k, v in spent.items()}
        if self.profile:
            text = io.StringIO()
            pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(12)
            self.top[name] = text.getvalue()

    @staticmethod
    def _timed(function, label, spent):
        def timed(*args, **kwargs):
            if threading.current_thread().name != "chainfold-replanner":
                return function(*args, **kwargs)  # the fix check's dry runs
            start = time.thread_time()
            try:
                return function(*args, **kwargs)
            finally:
                spent[label] += time.thread_time() - start

        return timed

    def report(self, app: WebApp) -> None:
        scene = [label for _, _, label in self.scene(app)]
        print("\nCPU ms per change in the re-planner's thread, by stage (means):")
        for name, row in self.rows.items():
            plan = {k: v for k, v in row.items() if k not in scene and k != "plan"}
            other = row.get("plan", 0.0) - sum(plan.values())
            parts = sorted(plan.items(), key=lambda kv: -kv[1]) + [("the rest", other)]
            print(
                f"  {name}: plan {row.get('plan', 0.0):.1f} = "
                + ", ".join(f"{k} {v:.1f}" for k, v in parts)
            )
            publish = [(k, row.get(k, 0.0)) for k in scene]
            print(
                f"  {' ' * len(name)}  publish {sum(v for _, v in publish):.1f} = "
                + ", ".join(f"{k} {v:.1f}" for k, v in publish)
            )
        for name, text in self.top.items():
            lines = [line for line in text.splitlines() if line.strip()][:18]
            print(f"\ncProfile, {name} (tottime):\n" + "\n".join(lines[3:]))


if __name__ == "__main__":
    sys.exit(main())
