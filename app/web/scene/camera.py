"""The camera: Front / Side / Fit / Viewer views framed on what is drawn, and re-framing that
respects a camera the user moved.

``frame(...)`` is pure: the camera pose that shows a box (the display and whatever
hangs below it) as large as the canvas allows, in the part of the canvas the
control panel does not cover (the panel floats over the canvas's right side). The
display frame is docs/frames.md's: the wall is Y = 0, the viewer is at +Y, X runs
to the viewer's left, Z is up. viser's camera is a perspective one only, so the two
front views use long lenses (``VIEW_FOV``):

- Front puts the eye at the rail's height (``EYE_Z``), looking down at the display's
  middle: the rail's plane Z = 0 then projects to one line of the image (the horizon),
  and every point below the rail, however far it stands out from the wall, is drawn
  below that line. (An eye below the rail lifts a relief near the rail above it by its
  depth times the lens's slope: the bundled building's 105 mm relief rose 31 px above
  the rail at 1400 x 900 with the browser's 75 degree lens, from the display's middle.)
  The 20 degree lens keeps the display's bottom edge within 5 % of its top's width.
- Viewer is what a viewer standing back sees: the eye level with the middle of what
  hangs, looking straight at the wall through a 0.5 degree lens (about 130 framed
  heights away), so the view is orthographic to within a pixel: a relief D deep at
  the framing's edge is drawn at most D tan(fov / 2) FILL = 0.004 D from where an
  orthographic view puts it (under a pixel for a relief a third of the framed height
  at 900 px; 0.2 px for the bundled building).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import viser

from chainfold.app.web.scene import geometry as geo
from chainfold.planner.plan_model import DisplayPlan, DisplaySettings

__all__ = [
    "CameraDirector",
    "Pose",
    "View",
    "drawn_box",
    "drawn_points",
    "frame",
    "VIEW_DIRECTIONS",
    "VIEW_FOV",
    "EYE_Z",
    "clip_planes",
    "project",
]


class View(StrEnum):
    FRONT = "front"
    SIDE = "side"
    FIT = "fit"
    VIEWER = "viewer"


#: From the box's centre towards the camera, per view (display frame).
VIEW_DIRECTIONS = {
    View.FRONT: np.array([0.0, 1.0, 0.0]),
    View.SIDE: np.array([-1.0, 0.0, 0.0]),  # from the viewer's right, chain 0's side
    View.FIT: np.array([-0.8, 1.0, 0.35]),  # in front, to the right and above
    View.VIEWER: np.array([0.0, 1.0, 0.0]),
}
#: The lens (vertical field of view, rad) of a view; the others keep the browser's default.
VIEW_FOV = {View.FRONT: np.deg2rad(20.0), View.VIEWER: np.deg2rad(0.5)}
#: The eye's height (mm, Z) of a view that fixes it: Front looks from the rail's height
#: (or the framed box's nearest height, for a box that does not reach the rail).
EYE_Z = {View.FRONT: 0.0}
#: The control panel's width in CSS px (viser's "large" control width plus its margin).
PANEL_PX = 400.0
#: Share of the free canvas the framed box may fill (the rest is a margin).
FILL = 0.9
#: A camera differing from the app's last pose by more than this share of the framed
#: box's size was moved by the user.
MOVED_SHARE = 0.02
#: How close (relative) ``frame``'s distance from the nearest point is to the smallest
#: that holds the points: a tenth of a millimetre a metre, in a dozen or so bisection
#: steps (the app frames on every display change).
FRAME_PRECISION = 1e-4

#: Camera reports this soon after the app placed the camera are its echo, not the user.
ECHO_S = 1.5


@dataclass(frozen=True)
class Pose:
    position: tuple[float, float, float]
    look_at: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(8, 3) corners of the box [lo, hi]."""
    return np.array([[(lo, hi)[i >> k & 1][k] for k in range(3)] for i in range(8)], float)


def project(points, pose: Pose, fov: float, aspect: float) -> tuple[np.ndarray, np.ndarray]:
    """Pinhole projection of (n, 3) points by a camera at ``pose``: (NDC (n, 2), depth (n,)).

    NDC x runs to the image's right, y up, both in [-1, 1] on the canvas; depth is the
    distance along the view direction (a point behind the eye has depth <= 0).
    """
    position, target = np.asarray(pose.position, float), np.asarray(pose.look_at, float)
    forward = (target - position) / np.linalg.norm(target - position)
    right = np.cross(forward, pose.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = np.asarray(points, float).reshape(-1, 3) - position
    depth = rel @ forward
    tan_v = np.tan(fov / 2)
    safe = np.where(depth > 0, depth, np.nan)
    ndc = np.stack([rel @ right / (safe * tan_v * aspect), rel @ up / (safe * tan_v)], axis=1)
    return ndc, depth


def frame(
    lo,
    hi,
    view: View | str = View.FIT,
    fov: float = np.deg2rad(50.0),
    aspect: float = 16 / 10,
    panel_share: float = 0.0,
    points=None,
) -> Pose:
    """The pose showing the box [lo, hi] (mm, display frame) whole and large.

    fov : vertical field of view (rad); aspect : canvas width / height;
    panel_share : the share of the canvas width (from the right) the control panel
    covers, so the box is centred in the rest; points : (n, 3) optional, what must be
    in view (default the box's corners; the corners of what is drawn frame tighter
    than the box's, whose far corners can be empty). A degenerate box (a point) is
    grown to 1 mm. Every point projects within ``FILL`` of the free area's half-size
    (checked by ``project``); the distance is the smallest that holds them, to within
    FRAME_PRECISION of it (in closed form for a view without a fixed eye height, else by
    bisection).
    """
    view = View(view)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    grow = np.maximum(1.0 - (hi - lo), 0.0) / 2
    lo, hi = lo - grow, hi + grow
    centre = (lo + hi) / 2
    w = VIEW_DIRECTIONS[view]
    w = w / np.linalg.norm(w)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(-w, up)
    right /= np.linalg.norm(right)
    inside = _corners(lo, hi) if points is None else np.asarray(points, float).reshape(-1, 3)
    tan_h = np.tan(fov / 2) * max(aspect, 1e-3)
    s = float(np.clip(panel_share, 0.0, 0.8))
    size = float(np.linalg.norm(hi - lo))

    def pose_at(d: float) -> Pose:
        # the box centre lands at NDC x = -s, the free area's centre
        target = centre + right * (s * d * tan_h)
        eye = target + w * d
        if view not in EYE_Z:
            return Pose(tuple(eye), tuple(target), tuple(up))
        # the eye at a fixed height (within the box's), pitched to the middle of the
        # points' elevations
        eye[2] = np.clip(EYE_Z[view], lo[2], hi[2])
        across = eye[1] - inside[:, 1]
        rise = np.arctan2(inside[:, 2] - eye[2], np.maximum(across, 1e-9))
        pitch = (rise.max() + rise.min()) / 2
        reach = max(eye[1] - centre[1], 1.0) / np.cos(pitch)
        look = eye + reach * np.array([0.0, -np.cos(pitch), np.sin(pitch)])
        return Pose(tuple(eye), tuple(look), tuple(up))

    def fits(d: float) -> bool:
        ndc, depth = project(inside, pose_at(d), fov, max(aspect, 1e-3))
        if np.any(depth <= 0):
            return False
        half = (1.0 - s) * FILL  # the free area spans NDC x in [-1, 1 - 2 s]
        return bool(np.all(np.abs(ndc[:, 0] + s) <= half) and np.all(np.abs(ndc[:, 1]) <= FILL))

    # the precision is relative to the eye's distance from the nearest point, not from the
    # centre: a deep, narrow box seen end on is framed from just in front of its near face
    ahead = float(max(((inside - centre) @ w).max(initial=0.0), 0.0))
    if view not in EYE_Z:  # the view's direction is fixed: the least distance in closed form
        least = _least_distance(inside - centre, w, right, s, tan_h, np.tan(fov / 2))
        trial = least + FRAME_PRECISION / 2 * (least - ahead)
        if least > ahead and fits(trial):
            return pose_at(trial)
    near, far = 0.0, max(size, 1.0)
    while not fits(far):
        far *= 2
    while far - near > FRAME_PRECISION * (far - ahead):  # bisection, on distances that fit
        mid = (near + far) / 2
        near, far = (near, mid) if fits(mid) else (mid, far)
    return pose_at(far)


def _least_distance(rel, w, right, share: float, tan_h: float, tan_v: float) -> float:
    """The least distance d at which ``frame``'s pose of a view without a fixed eye height
    (the eye at centre + right share d tan_h + w d, looking along -w) holds every point,
    rel (n, 3) from the box's centre, within FILL of the free canvas: along the view a point
    lies d - rel . w in front of the eye, and its offsets on the canvas from the free area's
    centre do not change with d, so each point's least d is found in closed form."""
    up = np.cross(right, -w)
    along = rel @ w
    across = np.abs(rel @ right - share * tan_h * along)
    height = np.abs(rel @ up)
    half = (1.0 - share) * FILL
    return float(np.max(along + np.maximum(across / (half * tan_h), height / (FILL * tan_v))))


def clip_planes(pose: Pose, points, near_min: float, far_min: float) -> tuple[float, float]:
    """(near, far) mm for a camera at ``pose`` showing (n, 3) ``points``: near a fiftieth of
    the nearest point's depth (a long lens far away keeps its depth buffer fine), far three
    times the farthest; never nearer than ``near_min`` or closer than ``far_min``."""
    position, target = np.asarray(pose.position, float), np.asarray(pose.look_at, float)
    forward = (target - position) / np.linalg.norm(target - position)
    depth = (np.asarray(points, float).reshape(-1, 3) - position) @ forward
    near = max(near_min, 0.02 * float(depth.min()))
    return near, max(far_min, 3.0 * float(depth.max()), 2 * near)


def drawn_points(plan: DisplayPlan | None, settings: DisplaySettings) -> np.ndarray:
    """(n, 3) mm: the corners of the wall, the rail and each chain's drawn particles.

    Each chain lies in its plane X = x_j, so the corners of its particles' (u, v)
    bounds hold it; framing these is tighter than framing their common box.
    """
    wall, rail = geo.wall_and_rail(settings)
    out = [
        _corners(
            np.subtract(b.center, np.divide(b.size, 2)), np.add(b.center, np.divide(b.size, 2))
        )
        for b in (wall, rail)
    ]
    for chain in plan.chains if plan is not None else ():
        uv = _drawn_vertices(chain)
        if not len(uv):
            continue
        (u0, v0), (u1, v1) = uv.min(axis=0), uv.max(axis=0)
        out.append(np.array([[chain.x, u, v] for u in (u0, u1) for v in (v0, v1)]))
    return np.concatenate(out)


def _drawn_vertices(chain) -> np.ndarray:
    """(n, 2) float: the vertices of a chain's drawn (not straight) particles, stacked in
    one step (a chain holds a hundred particles and the app frames on every display change)."""
    vertices = [v for v, f in zip(chain.vertices, chain.folds, strict=True) if f != "S" and len(v)]
    if not vertices:
        return np.zeros((0, 2))
    return np.concatenate(vertices, dtype=np.float64).reshape(-1, 2)


def drawn_box(plan: DisplayPlan | None, settings: DisplaySettings) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (3,) mm: the wall and rail and every drawn (non-straight) particle of ``plan``.

    The tails folded below the display count, so a tall display's chains stay in view.
    """
    wall, rail = geo.wall_and_rail(settings)
    boxes = [
        (np.subtract(b.center, np.divide(b.size, 2)), np.add(b.center, np.divide(b.size, 2)))
        for b in (wall, rail)
    ]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    for chain in plan.chains if plan is not None else ():
        points = [np.asarray(v, float) for v, f in zip(chain.vertices, chain.folds, strict=True)]
        points = [v for v, f in zip(points, chain.folds, strict=True) if f != "S" and len(v)]
        if not points:
            continue
        uv = np.concatenate(points)
        lo = np.minimum(lo, [chain.x, uv[:, 0].min(), uv[:, 1].min()])
        hi = np.maximum(hi, [chain.x, uv[:, 0].max(), uv[:, 1].max()])
    return lo, hi


class CameraDirector:
    """Places every browser's camera; remembers who moved theirs."""

    def __init__(self, server: viser.ViserServer) -> None:
        self._server = server
        self._lock = threading.Lock()
        self._box: tuple[np.ndarray, np.ndarray] | None = None
        self._view = View.FIT
        self._placed: dict[int, tuple[Pose | None, float]] = {}
        self._moved: set[int] = set()
        self._following: float | None = None
        self._points: np.ndarray | None = None
        #: () -> (n, 3) mm or None: more to frame in the Viewer view (set by the View panel)
        self.viewer_points = None
        server.on_client_connect(self._connected)

    @property
    def box(self) -> tuple[np.ndarray, np.ndarray] | None:
        with self._lock:
            return self._box

    def user_moved(self, client: viser.ClientHandle) -> bool:
        with self._lock:
            return client.client_id in self._moved

    def content(self, lo, hi, points=None) -> None:
        """What is drawn changed (a load, a display change): re-frame unmoved cameras.

        points : (n, 3) optional, what must be in view (``drawn_points``)."""
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        with self._lock:
            old = self._box
            if old is not None and np.allclose(old[0], lo) and np.allclose(old[1], hi):
                return
            self._box = (lo, hi)
            self._points = None if points is None else np.asarray(points, float)
            view = self._view
        # Not the server's initial camera: setting it resets every browser's camera, which
        # would then look like a user's move. A new browser is framed on its first report.
        for client in list(self._server.get_clients().values()):
            if not self.user_moved(client):
                self.show(client, view, keep_view=True)

    def reframe(self) -> None:
        """Frame the drawn box again in every camera the user has not moved (after following)."""
        with self._lock:
            self._following = None
            view = self._view
        for client in list(self._server.get_clients().values()):
            if not self.user_moved(client):
                self.show(client, view, keep_view=True)

    def follow(self, v_low: float, v_high: float) -> None:
        """Keep the heights [v_low, v_high] (mm, Z) in view: the fold animation's moving
        particles. The window is as tall as the drawn box and moves only when the zone
        leaves its middle half, so the camera steps rather than jitters."""
        with self._lock:
            box, last, view = self._box, self._following, self._view
        if box is None:
            return
        lo, hi = box
        height = float(hi[2] - lo[2])
        centre = (v_low + v_high) / 2
        top = min(centre + height / 2, float(hi[2]))
        if last is not None and abs(top - last) < height / 4:
            return
        with self._lock:
            self._following = top
        window_lo = np.array([lo[0], lo[1], min(top - height, v_low)])
        window_hi = np.array([hi[0], hi[1], max(top, v_high)])
        for client in list(self._server.get_clients().values()):
            if not self.user_moved(client):
                self.show(client, view, keep_view=True, box=(window_lo, window_hi))

    def show(
        self,
        client: viser.ClientHandle,
        view: View | str,
        keep_view: bool = False,
        box: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Put ``client``'s camera on ``view`` of the drawn box (a view button).

        The Viewer view frames also ``viewer_points()`` (what the scene draws beside the
        display in that view, e.g. the model); its lens and Front's are ``VIEW_FOV``'s."""
        view = View(view)
        with self._lock:
            points = self._points if box is None else None
            box = box if box is not None else self._box
            if not keep_view:
                self._view = view
            self._moved.discard(client.client_id)
        if box is None:
            return
        extra = self.viewer_points() if view == View.VIEWER and self.viewer_points else None
        if extra is not None and len(extra):
            base = points if points is not None else _corners(*box)
            points = np.concatenate([base, np.asarray(extra, float).reshape(-1, 3)])
            box = (points.min(axis=0), points.max(axis=0))
        initial = self._server.initial_camera
        aspect, share = 16 / 10, 0.0
        try:
            aspect = float(client.camera.aspect)
            share = PANEL_PX / max(float(client.camera.image_width), 1.0)
        except (AssertionError, ZeroDivisionError):
            pass  # no camera report yet: the defaults
        fov = float(VIEW_FOV.get(view, initial.fov))
        pose = frame(box[0], box[1], view, fov, aspect, share, points)
        shown = points if points is not None else _corners(*box)
        size = float(np.linalg.norm(box[1] - box[0]))
        near, far = clip_planes(
            pose, shown, float(initial.near), max(float(initial.far), size * 50)
        )
        self.place(client, pose, fov, near, far)

    def place(
        self,
        client: viser.ClientHandle,
        pose: Pose,
        fov: float | None = None,
        near: float | None = None,
        far: float | None = None,
    ) -> None:
        """Set ``client``'s camera to ``pose`` (remembered, so its echo is not a user move),
        and its lens and clipping planes when given."""
        with self._lock:
            self._placed[client.client_id] = (pose, time.monotonic())
        with client.atomic():
            if fov is not None:
                client.camera.fov = fov
            if far is not None:
                client.camera.far = far
            if near is not None:
                client.camera.near = near
            client.camera.up_direction = pose.up
            client.camera.position = pose.position
            client.camera.look_at = pose.look_at

    def _connected(self, client: viser.ClientHandle) -> None:
        @client.camera.on_update
        def _(camera: viser.CameraHandle) -> None:
            self._reported(client, camera)

    def _reported(self, client: viser.ClientHandle, camera: viser.CameraHandle) -> None:
        with self._lock:
            first = client.client_id not in self._placed
            if first:
                self._placed[client.client_id] = (None, time.monotonic())
            pose, when = self._placed[client.client_id]
            box = self._box
        if first:  # the initial camera: framed for this canvas once its size is known
            self.show(client, self._view, keep_view=True)
            return
        if pose is None or box is None:
            return
        size = float(np.linalg.norm(box[1] - box[0])) or 1.0
        if _distance(camera, self._initial_pose()) < MOVED_SHARE * size:
            # The browser reset itself to the server's initial camera (it does so once
            # after connecting): frame it again.
            if _distance(camera, pose) > MOVED_SHARE * size and not self.user_moved(client):
                self.show(client, self._view, keep_view=True)
            return
        if time.monotonic() - when < ECHO_S:
            return  # the echo of a placement, or a step on the way to it
        if _distance(camera, pose) > MOVED_SHARE * size:
            with self._lock:
                self._moved.add(client.client_id)

    def _initial_pose(self) -> Pose:
        initial = self._server.initial_camera
        return Pose(tuple(initial.position), tuple(initial.look_at))


def _distance(camera: viser.CameraHandle, pose: Pose) -> float:
    """How far a reported camera is from ``pose``: eye and target distances, mm."""
    return float(
        np.linalg.norm(np.asarray(camera.position) - pose.position)
        + np.linalg.norm(np.asarray(camera.look_at) - pose.look_at)
    )
