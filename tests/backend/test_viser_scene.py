"""The Viser 3D view over a real archive: a curved, graded stretch imported as an alignment,
sessions on it, defects from real inspection passes; checked through Viser's server-side
handles of a real Viser server on a free port."""

from __future__ import annotations

import math
from datetime import UTC, datetime, timedelta

import httpx
import numpy as np
import pydantic
import pytest
from sqlalchemy import insert

import inspection_db as db
from backend.scene_source import ArchiveSceneSource
from backend.stretch_meshes import LEADER_LATERAL_M, MEDIAN_FACE_M
from backend.viser_defects import SEVERITY_COLOURS, defect_text
from backend.viser_robots import LINK_LOST_COLOUR, LINK_STALE_COLOUR, MODE_COLOURS
from backend.viser_scene import FREE_CAMERA, SceneView
from inspection_db.models import TelemetrySample
from robot_api import Mode
from tests.utils.curved_stretch import R, alignment_csv, beside, heading
from tests.utils.inspections import inspection_pass

HANG_M = MEDIAN_FACE_M + 0.25
T0 = datetime(2026, 5, 4, 9, 0, tzinfo=UTC)


def telemetry(**overrides):
    frame = {
        "session_id": "up-1",
        "mode": "tracking",
        "chainage_m": 100.0,
        "speed_mps": 0.45,
        "speed_cmd_mps": 0.5,
        "range_m": 29.0,
        "control_distance_m": 25.0,
        "control_distance_target_m": 25.0,
        "motor_current_a": 3.2,
        "battery_soc": 0.8,
    }
    return frame | overrides


@pytest.fixture(scope="module")
def engine(tmp_path_factory):
    url = f"sqlite:///{tmp_path_factory.mktemp('scene') / 'archive.sqlite'}"
    engine = db.make_engine(url)
    db.upgrade(engine)
    db.import_alignment(engine, "G30", alignment_csv())
    up = db.ensure_route(engine, highway_code="G30", direction="up", chainage_origin_m=1200.0,
                         length_m=400.0)  # fmt: skip
    down = db.ensure_route(engine, highway_code="G30", direction="down",
                           chainage_origin_m=1600.0, length_m=400.0)  # fmt: skip
    plain = db.ensure_route(engine, highway_code="G99", direction="up", chainage_origin_m=0.0,
                            length_m=300.0)  # fmt: skip
    db.create_session(engine, robot_id="r-up", route_id=up.id, session_id="up-1", started_at=T0)
    db.create_session(engine, robot_id="r-down", route_id=down.id, session_id="down-1")
    db.create_session(engine, robot_id="r-plain", route_id=plain.id, session_id="plain-1")
    # Post 19's panel (K1+276) has thin plate: a defect with its evidence.
    thin = {19: {"plate_thickness": 3.2}}
    db.ingest(engine, inspection_pass("up-1", T0, 40, robot_id="r-up",
                                      values=lambda p: thin.get(p, {})))  # fmt: skip
    with engine.begin() as conn:
        conn.execute(insert(TelemetrySample), [
            {"robot_id": "r-up", "boot_id": "boot-up-1", "session_id": "up-1",
             "t": T0 + timedelta(seconds=i), "t_second": int(T0.timestamp()) + i,
             "mode": "tracking", "chainage_m": 2.0 * i, "speed_mps": 2.0, "speed_cmd_mps": 2.0,
             "range_m": 29.0, "control_distance_m": 25.0, "control_distance_target_m": 25.0,
             "motor_current_a": 3.0, "battery_soc": 0.8}
            for i in range(120)
        ])  # fmt: skip
    yield engine
    engine.dispose()


@pytest.fixture(scope="module")
def scene(engine):
    view = SceneView("127.0.0.1", 0, ArchiveSceneSource(engine))  # port 0: the OS picks one
    view.start()
    yield view
    view.stop()


def show(scene, robot_id: str, **overrides) -> dict:
    """Feed one frame, let the loader place its session, draw, and read the handles back."""
    scene.on_frame({"type": "telemetry", "robot_id": robot_id, "data": telemetry(**overrides)})
    scene.flush()
    scene.render()
    return scene.describe(robot_id)


def test_viewer_page_is_served_on_the_reported_url(scene):
    response = httpx.get(scene.url, timeout=5)
    assert response.status_code == 200
    assert "<html" in response.text.lower()


def test_robot_follows_its_telemetry_along_the_curve_and_the_climb(scene):
    for chainage in (10.0, 150.0, 240.0, 380.0):  # K1+210 in the arc … K1+580 past it
        shown = show(scene, "r-up", chainage_m=chainage)
        s = 1200.0 + chainage
        assert (shown["highway"], shown["direction"]) == ("G30", "up")
        np.testing.assert_allclose(shown["position"], beside(s, HANG_M), atol=0.02)
        assert shown["yaw"] == pytest.approx(heading(s), abs=0.01)


def test_a_down_robot_hangs_on_the_other_face_facing_down_the_chainage(scene):
    shown = show(scene, "r-down", session_id="down-1", chainage_m=250.0)  # K1+350
    np.testing.assert_allclose(shown["position"], beside(1350.0, -HANG_M), atol=0.02)
    assert math.cos(shown["yaw"] - heading(1350.0)) == pytest.approx(-1.0, abs=1e-3)


def test_leader_is_placed_by_its_chainage_where_the_robot_reports_it(scene):
    shown = show(scene, "r-up", chainage_m=50.0, leader_chainage_m=80.0)
    leader = np.array(shown["leader"]) - [0.0, 0.0, 0.85]
    np.testing.assert_allclose(leader, beside(1280.0, LEADER_LATERAL_M), atol=0.03)


def test_leader_is_placed_from_the_uwb_range_and_the_lateral_distance_otherwise(scene):
    shown = show(scene, "r-up", chainage_m=50.0, range_m=25.0)
    ahead = math.sqrt(25.0**2 - LEADER_LATERAL_M**2)  # 20 m
    leader = np.array(shown["leader"]) - [0.0, 0.0, 0.85]
    np.testing.assert_allclose(leader, beside(1250.0 + ahead, LEADER_LATERAL_M), atol=0.03)
    y, x, d = (np.linalg.norm(np.subtract(*seg)) for seg in shown["triangle"])
    assert x == pytest.approx(ahead, rel=0.01)  # along the curved rail: the chord
    assert d == pytest.approx(LEADER_LATERAL_M - HANG_M, abs=0.02)
    assert y == pytest.approx(25.0, rel=0.01)  # the range, give or take the curve's error


def test_leader_and_triangle_are_hidden_when_the_leader_is_unknown(scene):
    shown = show(scene, "r-up", range_m=None, control_distance_m=None)
    assert (shown["leader"], shown["triangle"]) == (None, None)


def test_body_colour_and_label_follow_the_mode_the_estop_and_the_advisory(scene):
    assert show(scene, "r-up", mode="tracking")["body_colour"] == MODE_COLOURS[Mode.TRACKING]
    advice = {"hold_kmh": 2, "message": "ask the driver to hold ≤ 2 km/h"}
    scene.on_frame({"type": "advisory", "robot_id": "r-up", "advisory": advice})
    estop = telemetry(mode="estop", estop_latched=True, speed_mps=0.0)
    shown = show(scene, "r-up", **estop)
    assert shown["body_colour"] == MODE_COLOURS[Mode.ESTOP]
    assert shown["label"] == "r-up · estop · 0.00 m/s · E-STOP · ask the driver to hold ≤ 2 km/h"
    scene.on_frame({"type": "advisory", "robot_id": "r-up", "advisory": None})
    assert show(scene, "r-up")["label"] == "r-up · tracking · 0.45 m/s"


def test_the_stretch_is_the_alignment_with_the_register_and_labels(scene):
    show(scene, "r-up")
    drawn = scene.describe_stretch("G30")
    assert drawn["surveyed"] is True
    assert drawn["chunks"] == 1  # K1+000 to K1+800: one kilometre's chunk
    assert drawn["labels"] == 9  # every 100 m, K1+000 … K1+800
    assert drawn["posts"] == 40  # the register the inspection built: 40 posts, up side
    assert drawn["splices"] == 40
    handles = {h.name: h for h in scene._highways["G30"].stretch.handles}
    assert handles["/stretch/G30/labels/k1300"].text == "K1+300.0"
    posts = np.asarray(handles["/stretch/G30/km1/posts"].batched_positions)
    np.testing.assert_allclose(posts[18, :2], beside(1276.0, MEDIAN_FACE_M - 0.1)[:2], atol=0.02)
    beams = np.asarray(handles["/stretch/G30/km1/beams"].vertices)
    assert beams[:, 1].max() > R * (1 - math.cos(1.0))  # the beams follow the curve round


def test_a_highway_without_an_alignment_is_drawn_straight_and_says_so(scene):
    shown = show(scene, "r-plain", session_id="plain-1", chainage_m=120.0)
    assert scene.describe_stretch("G99")["surveyed"] is False
    assert "G99: no alignment imported, drawn straight" in scene._status.content
    np.testing.assert_allclose(shown["position"][1:], (-HANG_M, 0.0), atol=1e-6)


def test_open_defects_are_markers_coloured_by_severity_with_their_story(scene, engine):
    show(scene, "r-up")
    scene.refresh_defects("G30")
    (defect,) = scene.defect_markers("G30").shown
    assert (defect.kind, defect.chainage_m) == ("thin_plate", 1276.0)
    (marker,) = scene.defect_markers("G30").handles
    assert tuple(int(c) for c in marker.color) == SEVERITY_COLOURS[defect.severity]
    text = defect_text(*ArchiveSceneSource(engine).defect(defect.id))
    assert f"panel {defect.asset_id} at K1+276.0 (G30 up)" in text
    assert "plate_thickness: worst 3.2 mm" in text
    assert f"threshold {defect.threshold:g} mm" in text and f"rule `{defect.rule_id}`" in text
    assert "| up-1 | 3.2 mm |" in text  # its evidence, reading by reading


def test_the_camera_follows_a_chosen_robot_or_stays_free(scene):
    show(scene, "r-up")
    scene.follow("r-up")
    assert (scene.followed, scene._camera.value) == ("r-up", "r-up")
    scene.follow(None)
    assert (scene.followed, scene._camera.value) == (None, FREE_CAMERA)
    with pytest.raises(KeyError, match="nobody"):
        scene.follow("nobody")


def test_a_replay_moves_a_ghost_along_the_archived_track(scene):
    replay = scene.open_replay("up-1")
    assert replay.duration_s == 119.0
    replay.seek(30.5)  # 61 m from K1+200
    ghost = scene._replay.marker
    np.testing.assert_allclose(ghost.frame.position, beside(1261.0, HANG_M), atol=0.02)
    assert ghost.text.startswith("replay up-1 · tracking · 2.00 m/s")
    replay.close()
    assert scene._replay is None
    with pytest.raises(LookupError, match="no archived track"):
        scene.open_replay("down-1")


def test_invalid_telemetry_is_refused_naming_the_field(scene):
    with pytest.raises(pydantic.ValidationError, match="battery_soc"):
        scene.update("bad", telemetry(battery_soc=1.5))


def test_live_frames_drive_the_view_and_a_bad_frame_is_skipped(scene):
    show(scene, "hub", chainage_m=20.0)
    scene.on_frame({"type": "telemetry", "robot_id": "hub", "data": {"mode": "flying"}})
    scene.render()
    np.testing.assert_allclose(scene.describe("hub")["position"], beside(1220.0, HANG_M), atol=0.02)


def test_a_robot_gone_silent_shows_stale_then_lost_until_telemetry_returns(scene):
    show(scene, "quiet", mode="tracking")
    frame = {"type": "link", "robot_id": "quiet", "connected": True, "boot_id": "b"}
    scene.on_frame(frame | {"link_state": "stale", "silent_s": 2.1})
    stale = scene.describe("quiet")
    assert (stale["body_colour"], stale["label"]) == (LINK_STALE_COLOUR, "quiet · stale, no frame")
    scene.on_frame({"type": "link", "robot_id": "quiet", "connected": False, "boot_id": None})
    lost = scene.describe("quiet")
    assert (lost["body_colour"], lost["label"]) == (LINK_LOST_COLOUR, "quiet · link lost")
    live = show(scene, "quiet", mode="tracking")
    assert live["body_colour"] == MODE_COLOURS[Mode.TRACKING]
    assert live["label"].startswith("quiet · tracking")


def test_a_robot_the_fleet_no_longer_links_leaves_the_view(scene):
    show(scene, "unlinked", mode="tracking")
    show(scene, "linked", mode="tracking")
    others = [{"robot_id": r} for r in scene.robot_ids if r != "unlinked"]
    scene.on_frame({"type": "fleet", "robots": others})
    assert "unlinked" not in scene.robot_ids and "linked" in scene.robot_ids
    assert show(scene, "unlinked", mode="tracking")["label"].startswith("unlinked · tracking")


def test_what_viser_keeps_for_late_browsers_stays_bounded(scene):
    """A removed node's name stays in Viser's replay buffer: redraws must reuse names."""
    show(scene, "r-up")
    scene.show_stretch("G30")
    scene.refresh_defects("G30")
    settled = scene.buffered_messages()
    for k in range(20):
        show(scene, "r-up", chainage_m=5.0 * k)
        scene.show_stretch("G30")
        scene.refresh_defects("G30")
    assert scene.buffered_messages() <= settled


def test_stop_releases_the_port():
    view = SceneView("127.0.0.1", 0)
    view.start()
    port = view.port
    view.stop()
    again = SceneView("127.0.0.1", port)
    again.start()
    try:
        assert again.port == port
    finally:
        again.stop()


def test_the_first_view_looks_along_the_first_robot_s_road_from_behind(engine):
    view = SceneView("127.0.0.1", 0, ArchiveSceneSource(engine))
    view.start()
    try:
        robot = np.array(show(view, "r-up", chainage_m=150.0)["position"])  # K1+350, in the arc
        camera = view._require_server().initial_camera
        look, eye = np.asarray(camera.look_at), np.asarray(camera.position)
    finally:
        view.stop()
    ahead = np.array([math.cos(heading(1350.0)), math.sin(heading(1350.0)), 0.0])
    assert np.linalg.norm(look - robot) < 25.0
    assert np.dot(look - eye, ahead) > 30.0  # looking along the travel, from behind
    assert eye[2] - robot[2] > 10.0
