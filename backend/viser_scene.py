"""The Viser 3D view of the real stretch: the highway as surveyed, each robot and its
leader where they are on it, open defects you can click, and replays of archived sessions.

The backend starts one :class:`SceneView` on its own port and feeds it every live frame
(:meth:`SceneView.on_frame`); the dashboard shows it in an iframe (``/viser/``).

- **The stretch.** A robot's telemetry names its session; the session's route (highway,
  direction, start chainage) places the robot's odometry on the road. The highway's
  alignment and register come from the archive (:class:`backend.scene_source.
  ArchiveSceneSource`) and are drawn once per highway (:mod:`backend.viser_stretch`). A
  highway without an imported alignment is drawn straight and level, and says so in the
  panel; a robot with no session yet stands on a straight stand-in road.
- **Live poses** (:mod:`backend.viser_robots`): each frame moves robot, leader and the
  tracking triangle in one ``atomic()`` group; colour by mode; a silent link greys the
  robot (``stale``, then ``lost``) until its next frame; a robot an admin disabled or
  removed (a ``fleet`` frame without it) leaves the view.
- **Defects** (:mod:`backend.viser_defects`), refreshed when a session is placed and,
  debounced, after a failing reading; **replay** (:mod:`backend.viser_replay`).
- **Camera**: free, or following the robot picked in the panel (or clicked in the scene);
  the first view looks along the first robot's road, or the first stretch drawn.

Archive reads and stretch builds run on one loader thread, never in the caller (the live
hub calls :meth:`on_frame` from the event loop); :meth:`flush` waits for it (tests).

Memory: Viser keeps, for browsers that connect later, the last message of every node name,
and a removed node's removal for good, so every name here comes from a bounded set: per
robot, per highway kilometre, per defect slot, one replay.

Axes: x east, y north, z up, metres from the first highway's first station
(:mod:`backend.stretch_path`).
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser

import inspection_db as db
from backend import viser_camera, viser_wire
from backend.scene_source import SceneSource, SessionRoute
from backend.stretch_meshes import LEADER_LATERAL_M
from backend.stretch_path import StretchPath
from backend.viser_defects import DefectMarkers
from backend.viser_replay import Replay
from backend.viser_robots import LINK_LOOKS, RobotMarker, RobotPose
from backend.viser_stretch import SIDES, StretchNodes, draw_stretch
from robot_api import Telemetry

log = logging.getLogger("backend.viser_scene")

__all__ = ["FREE_CAMERA", "SceneView"]

FREE_CAMERA = "free camera"
STAND_IN = SessionRoute("", "up", 0.0, 1000.0)
"""Where a robot stands before its session is known: a straight 1 km stand-in road."""
DEFECT_REFRESH_S = 2.0
RENDER_HZ = 20.0
"""How often the render thread draws the robots' latest frames (robots send 10 Hz or more;
frames between two renders are coalesced, the latest drawn)."""


@dataclass
class _Robot:
    marker: RobotMarker
    route: SessionRoute = STAND_IN
    session_id: str | None = None
    advisory: str | None = None
    last: Telemetry | None = None
    dirty: bool = False


@dataclass
class _Highway:
    stretch: StretchNodes
    defects: DefectMarkers | None = None
    defects_due: bool = False
    sessions: set[str] = field(default_factory=set)


class SceneView:
    """One Viser server showing every robot of this backend on its stretch.

    ``start()`` binds the port (Viser may pick the next free one: read :attr:`port` /
    :attr:`url` after starting); :meth:`update` is cheap enough for every telemetry frame
    and safe from any thread.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        source: SceneSource | None = None,
        *,
        lateral_m: float = LEADER_LATERAL_M,
    ) -> None:
        if not 0 <= port <= 65535:
            raise ValueError(f"port must be in 0..65535, got {port}")
        if not 0.5 <= lateral_m <= 50.0:
            raise ValueError(f"lateral_m must be in 0.5..50 m, got {lateral_m}")
        self._host = host
        self._port = port
        self._source = source
        self.lateral_m = lateral_m
        self._server: viser.ViserServer | None = None
        self._robots: dict[str, _Robot] = {}
        self._highways: dict[str, _Highway] = {}
        self._origin: tuple[float, float, float] | None = None
        self._lock = threading.RLock()
        self._loader: ThreadPoolExecutor | None = None
        self._followed: str | None = None
        self._camera_set = False
        self._replay: Replay | None = None
        self._stopping = threading.Event()
        self._renderer: threading.Thread | None = None

    # -- lifecycle -----------------------------------------------------------------

    def start(self) -> None:
        if self._server is not None:
            return
        server = viser.ViserServer(host=self._host, port=self._port, verbose=False)
        server.scene.set_up_direction("+z")
        # Viser's default fog suits a room; a stretch is kilometres long.
        server.scene.configure_fog(1500.0, 6000.0)
        server.gui.configure_theme(control_width="small", show_share_button=False)
        self._status = server.gui.add_markdown(
            "Robots on the median guardrail, their leaders in the emergency lane. "
            "Drag to orbit, scroll to zoom; click a robot to follow it, a defect for its story."
        )
        self._camera = server.gui.add_dropdown("camera", (FREE_CAMERA,), initial_value=FREE_CAMERA)
        self._camera.on_update(
            lambda _: self.follow(None if self._camera.value == FREE_CAMERA else self._camera.value)
        )
        server.gui.main_panel.minimize()
        server.initial_camera.position = (-9.0, 6.5, 4.5)
        server.initial_camera.look_at = (7.0, -3.0, 0.6)
        self._server = server
        self._loader = ThreadPoolExecutor(1, thread_name_prefix="viser-loader")
        self._stopping.clear()
        self._renderer = threading.Thread(
            target=self._render_loop, name="viser-render", daemon=True
        )
        self._renderer.start()

    def stop(self) -> None:
        with self._lock:
            server, self._server = self._server, None
            loader, self._loader = self._loader, None
            replay, self._replay = self._replay, None
            self._robots.clear()
            self._highways.clear()
        self._stopping.set()
        if self._renderer is not None:
            self._renderer.join(timeout=5)
        if replay is not None:
            replay.close()
        if loader is not None:
            loader.shutdown(wait=True, cancel_futures=True)
        if server is not None:
            server.stop()

    def flush(self, timeout_s: float = 30.0) -> None:
        """Wait until every archive read and stretch build queued so far is done."""
        if self._loader is not None:
            self._loader.submit(lambda: None).result(timeout=timeout_s)

    @property
    def port(self) -> int:
        return self._require_server().get_port()

    @property
    def url(self) -> str:
        """Where a browser on this machine finds the view (the backend's /api/viser)."""
        host = "127.0.0.1" if self._host in ("0.0.0.0", "") else self._host
        return f"http://{host}:{self.port}"

    @property
    def robot_ids(self) -> list[str]:
        return list(self._robots)

    # -- live frames ---------------------------------------------------------------

    def on_frame(self, frame: Mapping[str, Any]) -> None:
        """Live-hub listener. Never raises: a frame the view cannot show is logged and
        skipped, so the 3D view can never disturb the robot links or the dashboards."""
        if self._server is None:
            return
        try:
            kind = frame.get("type")
            if kind == "telemetry":
                self.update(frame["robot_id"], frame["data"])
            elif kind == "advisory":  # backend.leader_advisory: {"message", …} or None
                advice = frame.get("advisory")
                self.show_advisory(frame["robot_id"], advice["message"] if advice else None)
            elif kind == "record" and frame.get("verdict") in ("warning", "fail"):
                self._defects_due(frame["robot_id"])
            elif kind == "link":
                state = frame.get("link_state") if frame.get("connected") else "lost"
                if state in LINK_LOOKS:
                    self.show_link_state(frame["robot_id"], state)
            elif kind == "fleet":  # an admin disabled or removed robots: they leave the view
                linked = {robot["robot_id"] for robot in frame["robots"]}
                for robot_id in set(self.robot_ids) - linked:
                    self.remove(robot_id)
        except Exception:  # the view is best effort; the archive and dashboard have the data
            log.warning("3D view skipped a %s frame", frame.get("type"), exc_info=True)

    def update(self, robot_id: str, telemetry: Telemetry | Mapping[str, Any]) -> None:
        """Place the robot, its leader and their triangle by one telemetry frame."""
        t = telemetry if isinstance(telemetry, Telemetry) else Telemetry.model_validate(telemetry)
        with self._lock:
            robot = self._robots.get(robot_id) or self._add_robot(robot_id)
            robot.last = t
            robot.dirty = True
            if t.session_id is not None and t.session_id != robot.session_id:
                robot.session_id = t.session_id
                self._queue(self._place_session, robot_id, t.session_id)

    def render(self) -> int:
        """Draw every robot whose frame came since the last render, all in one atomic group;
        returns how many. The render thread calls it :data:`RENDER_HZ` times a second."""
        with self._lock:
            due = [(i, r) for i, r in self._robots.items() if r.dirty]
            if not due or self._server is None:
                return 0
            with self._server.atomic():
                for robot_id, robot in due:
                    self._draw(robot_id, robot)
            return len(due)

    def show_advisory(self, robot_id: str, text: str | None) -> None:
        """The leader advisory's text (the hub's ``advisory`` frames of
        ``backend.leader_advisory``) on the robot's label from its next frame on; None
        clears it."""
        if text is not None and not isinstance(text, str):
            raise ValueError(f"advisory must be text or None, got {type(text).__name__}")
        with self._lock:
            robot = self._robots.get(robot_id) or self._add_robot(robot_id)
            robot.advisory = text

    def show_link_state(self, robot_id: str, state: str) -> None:
        """Grey the robot out where it was last seen, its label saying why (``stale`` or
        ``lost``): the view is not live for it any more, until its next frame."""
        if state not in LINK_LOOKS:
            raise ValueError(f"state must be one of {sorted(LINK_LOOKS)}, got {state!r}")
        colour, words = LINK_LOOKS[state]
        with self._lock:
            robot = self._robots.get(robot_id)
            if robot is None:
                return
            robot.dirty = False  # a frame not drawn yet is older than the silence
            robot.marker.paint(colour, f"{robot_id} · {words}")

    def remove(self, robot_id: str) -> None:
        with self._lock:
            robot = self._robots.pop(robot_id, None)
            if robot is not None:
                robot.marker.remove()
                self._camera_options()

    # -- stretches, defects, replay ------------------------------------------------

    def show_stretch(self, highway: str) -> StretchNodes:
        """Draw (or redraw, with the register as it now is) a highway; returns its nodes."""
        alignment = self._source.alignment(highway) if self._source and highway else None
        with self._lock:
            if alignment is not None and self._origin is None:
                self._origin = (
                    float(alignment.easting_m[0]),
                    float(alignment.northing_m[0]),
                    float(alignment.height_m[0]),
                )
            origin = self._origin
        if alignment is not None and origin is not None:
            path = StretchPath(
                alignment.chainage_m,
                alignment.easting_m,
                alignment.northing_m,
                alignment.height_m,
                origin,
            )
        else:
            if highway:
                log.warning("no alignment imported for highway %r: drawn straight", highway)
            path = self._stand_in_path(highway)
        registers = (
            {d: self._source.register(highway, d) for d in SIDES}
            if self._source and highway
            else {}
        )
        old = self._highways.get(highway)
        with self._require_server().atomic():  # one wake of Viser's loop, not one per node
            if old is not None:
                old.stretch.remove()
            stretch = draw_stretch(
                self._scene, highway, path, registers, surveyed=alignment is not None
            )
        with self._lock:
            entry = self._highways.setdefault(highway, _Highway(stretch))
            entry.stretch = stretch
            self._status_text()
            if not self._camera_set and not self._robots:
                self._first_view(path, path.start_m, 1.0, SIDES["up"])
        return stretch

    def refresh_defects(self, highway: str) -> list[db.DefectRow]:
        """Redraw a drawn highway's open defects from the archive; returns those shown."""
        entry = self._highways.get(highway)
        if entry is None or self._source is None or not highway:
            return []
        rows = self._source.open_defects(highway)
        with self._lock:
            entry.defects_due = False
            if entry.defects is None:
                entry.defects = DefectMarkers(self._scene, highway, self._source.defect)
            entry.defects.show(entry.stretch.path, rows)
            return entry.defects.shown

    def open_replay(self, session_id: str) -> Replay:
        """Replay an archived session in the view (closing any replay before it)."""
        if self._source is None:
            raise LookupError("the view has no archive to replay from")
        route = self._source.session_route(session_id)
        track = self._source.session_track(session_id)
        if route is None or track is None:
            raise LookupError(f"session {session_id!r} has no archived track to replay")
        path = self._path_of(route.highway)
        with self._lock:
            if self._replay is not None:
                self._replay.close()
            replay = Replay(self._require_server(), track, route, path, self.lateral_m, self._lock)
            replay.on_close = lambda: setattr(self, "_replay", None)
            self._replay = replay
        return replay

    # -- camera --------------------------------------------------------------------

    def follow(self, robot_id: str | None) -> None:
        """Keep every browser's camera on ``robot_id`` (None: free camera)."""
        with self._lock:
            if robot_id is not None and robot_id not in self._robots:
                raise KeyError(f"robot {robot_id!r} is not in the scene")
            self._followed = robot_id
            wanted = FREE_CAMERA if robot_id is None else robot_id
            if self._camera.value != wanted:
                self._camera.value = wanted
            if robot_id is not None:
                self._move_cameras(self._robots[robot_id], fresh=True)

    @property
    def followed(self) -> str | None:
        return self._followed

    # -- inspection (tests, benchmark) ----------------------------------------------

    def describe(self, robot_id: str) -> dict[str, Any]:
        """What the view shows for one robot, read back from its scene handles."""
        with self._lock:
            robot = self._robots.get(robot_id)
            if robot is None:
                raise KeyError(f"robot {robot_id!r} is not in the scene")
            m = robot.marker
            w, _, _, z = (float(v) for v in m.frame.wxyz)
            return {
                "highway": robot.route.highway,
                "direction": robot.route.direction,
                "position": tuple(float(v) for v in m.frame.position),
                "yaw": 2 * math.atan2(z, w),
                "body_colour": tuple(int(c) for c in m.body.color),
                "label": m.text,
                "leader": tuple(float(v) for v in m.leader.position) if m.leader.visible else None,
                "triangle": np.asarray(m.triangle.points).tolist() if m.triangle.visible else None,
            }

    def describe_stretch(self, highway: str) -> dict[str, Any]:
        with self._lock:
            entry = self._highways[highway]
            return {
                "surveyed": entry.stretch.surveyed,
                "nodes": len(entry.stretch.handles),
                **entry.stretch.counts,
                "defects": len(entry.defects.shown) if entry.defects else 0,
            }

    def defect_markers(self, highway: str) -> DefectMarkers | None:
        entry = self._highways.get(highway)
        return None if entry is None else entry.defects

    def buffered_messages(self) -> int:
        """How many scene messages Viser holds to replay to the next browser that connects."""
        return len(viser_wire.buffered(self._scene))

    def scene_bytes(self) -> int:
        """What a browser that connects now downloads for the scene (:mod:`backend.viser_wire`)."""
        return viser_wire.download_bytes(self._scene)

    # -- internals -----------------------------------------------------------------

    @property
    def _scene(self) -> viser.SceneApi:
        return self._require_server().scene

    def _require_server(self) -> viser.ViserServer:
        if self._server is None:
            raise RuntimeError("SceneView is not started")
        return self._server

    def _queue(self, job: Any, *args: Any) -> None:
        if self._loader is not None:
            self._loader.submit(self._guarded, job, *args)

    def _render_loop(self) -> None:
        while not self._stopping.wait(1.0 / RENDER_HZ):
            try:
                self.render()
            except Exception:  # never let the view die of one bad frame
                log.warning("3D view could not render", exc_info=True)

    @staticmethod
    def _guarded(job: Any, *args: Any) -> None:
        try:
            job(*args)
        except Exception:
            log.warning("3D view could not %s", job.__name__, exc_info=True)

    def _add_robot(self, robot_id: str) -> _Robot:
        marker = RobotMarker(self._scene, robot_id, robot_id)
        marker.body.on_click(lambda _: self.follow(robot_id))
        robot = _Robot(marker)
        self._robots[robot_id] = robot
        self._camera_options()
        return robot

    def _camera_options(self) -> None:
        self._camera.options = (FREE_CAMERA, *self._robots)
        if self._followed is not None and self._followed not in self._robots:
            self._followed = None

    def _draw(self, robot_id: str, robot: _Robot) -> None:
        t = robot.last
        if t is None:
            return
        path = self._path_of(robot.route.highway)
        pose = RobotPose(
            chainage_m=t.chainage_m,
            mode=t.mode,
            label=_label_text(robot_id, t, robot.advisory),
            range_m=t.range_m,
            control_distance_m=t.control_distance_m,
            leader_chainage_m=t.leader_chainage_m,
        )
        robot.dirty = False
        robot.marker.place(path, robot.route, pose, self.lateral_m)
        placed = robot.route is not STAND_IN or self._source is None
        if not self._camera_set and placed:  # not on the stand-in while its session loads
            s = robot.route.road_chainage_m(t.chainage_m)
            self._first_view(path, s, robot.route.sign, SIDES[robot.route.direction])
        if self._followed == robot_id:
            self._move_cameras(robot)

    def _path_of(self, highway: str) -> StretchPath:
        entry = self._highways.get(highway)
        if entry is not None:
            return entry.stretch.path
        return self.show_stretch(highway).path

    def _stand_in_path(self, highway: str) -> StretchPath:
        routes = [r.route for r in self._robots.values() if r.route.highway == highway]
        if not routes:
            return StretchPath.straight(0.0, STAND_IN.length_m)
        ends = [e for r in routes for e in (r.origin_m, r.road_chainage_m(r.length_m))]
        return StretchPath.straight(min(ends), max(max(ends) - min(ends), 1.0))

    def _place_session(self, robot_id: str, session_id: str) -> None:
        """Loader job: find the session's route, draw its highway (again, when the session
        is new to it: the register may have grown), then move the robot onto it."""
        route = self._source.session_route(session_id) if self._source else None
        if route is None:
            return
        entry = self._highways.get(route.highway)
        if entry is None or session_id not in entry.sessions:
            self.show_stretch(route.highway)
            self._highways[route.highway].sessions.add(session_id)
            self.refresh_defects(route.highway)
        with self._lock:
            robot = self._robots.get(robot_id)
            if robot is not None and robot.session_id == session_id:
                robot.route = route
                robot.dirty = True

    def _defects_due(self, robot_id: str) -> None:
        """A failing reading came: redraw its highway's defects once the archive has them
        (:data:`DEFECT_REFRESH_S` later; one refresh however many readings come meanwhile)."""
        robot = self._robots.get(robot_id)
        entry = self._highways.get(robot.route.highway) if robot else None
        if entry is None or entry.defects_due:
            return
        entry.defects_due = True
        timer = threading.Timer(
            DEFECT_REFRESH_S, self._queue, (self.refresh_defects, entry.stretch.highway)
        )
        timer.daemon = True
        timer.start()

    def _first_view(self, path: StretchPath, chainage_m: float, sign: float, side: float) -> None:
        viser_camera.first_view(self._require_server(), path, chainage_m, sign, side)
        self._camera_set = True

    def _move_cameras(self, robot: _Robot, *, fresh: bool = False) -> None:
        w, _, _, qz = robot.marker.frame.wxyz
        heading = 2 * math.atan2(qz, w)
        viser_camera.follow(self._require_server(), robot.marker.position, heading, fresh=fresh)

    def _status_text(self) -> None:
        drawn = [
            f"{h or 'stand-in road'}: "
            + ("surveyed" if e.stretch.surveyed else "no alignment imported, drawn straight")
            for h, e in self._highways.items()
        ]
        self._status.content = (
            "Highways: "
            + "; ".join(drawn)
            + ". Click a robot to follow it, a defect for its story."
        )


def _label_text(robot_id: str, t: Telemetry, advisory: str | None) -> str:
    text = f"{robot_id} · {t.mode.value.replace('_', ' ')} · {t.speed_mps:.2f} m/s"
    if t.estop_latched:
        text += " · E-STOP"
    if advisory:
        text += f" · {advisory}"
    return text
