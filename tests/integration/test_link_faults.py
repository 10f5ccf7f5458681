"""The link between robot and console cut, stalled and slowed at random moments (a TCP proxy
between the two real processes), and the backend and the robot killed at random moments:
the archive still holds every record and event the robot emitted, by boot and seq, once,
its telemetry track has no gap but the breaks, and the robot is in the state
docs/robot-api.md gives it (held, e-stopped, idle after a restart). The moments come from a
seeded generator (``SEED``)."""

from __future__ import annotations

import itertools
import random
import time
from dataclasses import dataclass
from datetime import datetime, timedelta

import httpx

from tests.utils.backend_process import BackendProcess
from tests.utils.console import ROUTE, command, one_robot, robot_status, shared_alarms, wait_for
from tests.utils.emissions import (
    archived_by_boot,
    archived_events,
    archived_seqs,
    emitted_by_boot,
    journal_emissions,
    outbox_unacked,
    telemetry_by_boot,
)
from tests.utils.fault_session import start_session, stop_and_catch_up
from tests.utils.robot_process import RobotProcess
from tests.utils.tcp_fault_proxy import TcpFaultProxy

FAULTS = ["cut", "stall", "slow"] * 3
SEED = 22


def test_cuts_stalls_and_slowness_of_the_link_lose_and_double_nothing(tmp_path):
    rng = random.Random(SEED)
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot,
        TcpFaultProxy(robot.port) as proxy,
    ):
        robots = [{"robot_id": "R1", "url": proxy.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots) as backend:
            _session_id, boot_id = start_session(backend, robot)
            faults = rng.sample(FAULTS, len(FAULTS))
            for fault in faults:
                time.sleep(rng.uniform(0.3, 2.0))  # a random moment of the session
                if fault == "cut":
                    proxy.cut()
                elif fault == "stall":
                    proxy.stall(rng.uniform(0.5, 2.5))  # under the robot's 60 s heartbeat
                else:
                    proxy.slow(rng.uniform(0.01, 0.2), for_s=2.0)
            last, seqs = stop_and_catch_up(backend, robot, boot_id)
    assert proxy.connections > 1, "the console reconnected after the cuts"
    assert seqs == list(range(1, last + 1)), f"faults {faults}: lost or doubled"


def test_the_backend_killed_at_random_moments_loses_and_doubles_nothing(tmp_path):
    rng = random.Random(SEED)
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        backend = BackendProcess(tmp_path / "backend", robots=robots).start()
        try:
            _session_id, boot_id = start_session(backend, robot)
            for _ in range(3):
                time.sleep(rng.uniform(0.5, 3.0))  # mid-replay, mid-batch, whenever
                backend.kill9()
                time.sleep(rng.uniform(0.0, 1.5))
                backend.start()
            last, seqs = stop_and_catch_up(backend, robot, boot_id)
        finally:
            backend.stop()
    assert seqs == list(range(1, last + 1)), "lost or doubled across three kill -9s"


# -- the robot killed, and the heartbeat outlasted --------------------------------------------

SPEED = 10.0
"""The robot's clock against the wall's, in the tests below."""
START = {"type": "start_session", "scenario": "paper", "route": ROUTE}
ROBOT_KILLS = 5
TRACK_GAP_S = 10.0
"""The widest gap allowed inside an archived telemetry track where the link was up, in the
robot's seconds (1 s of the wall at ×10). The archive keeps a frame a robot second and the
robot sends one every 0.1 s of the wall, so a gap of 2 s is the normal; the rest is room
for processes starved by a loaded machine (5.7 s seen at a load of 27 on 2 cores)."""
TRACK_TAIL_S = 10.0
"""How far before a kill, in the robot's seconds (1 s of the wall at ×10), a killed
boot's archived track may end: frames in flight when a process dies are gone (telemetry is
never replayed), those the console received are written."""
STANDSTILL_MPS = 0.02


@dataclass(frozen=True)
class Kill:
    """One boot ended by ``kill -9``: its session, and the robot's time at the kill (a lower
    bound: the ack's ``t`` plus the wall time since the ack came, at the clock's speed)."""

    boot_id: str
    session_id: str
    robot_t: datetime
    estopped: bool


def _ack(reply: httpx.Response, status: str = "accepted") -> dict:
    ack = reply.json()["ack"]
    assert ack["status"] == status, reply.text
    return ack


def _telemetry(backend: BackendProcess) -> dict:
    return robot_status(backend)["telemetry"] or {}


def _gaps(track: list[tuple]) -> list[float]:
    return [(b[0] - a[0]).total_seconds() for a, b in itertools.pairwise(track)]


def _after_restart(backend: BackendProcess, robot: RobotProcess, *, estopped: bool) -> None:
    """The robot of the new boot, as docs/robot-api.md §5.1 and §6.1 have it after a restart:
    no session; idle, or e-stopped with the latch kept, refusing motion until a reset."""
    mode = "estop" if estopped else "idle"
    wait_for(
        lambda: robot_status(backend)["boot_id"] == robot.boot_id and _telemetry(backend),
        what="the console on the new boot",
        timeout_s=60,
    )
    wait_for(
        lambda: len(telemetry_by_boot(backend.database_url, "R1").get(robot.boot_id, [])) >= 3,
        what="the new boot's first frames archived",
    )
    first = telemetry_by_boot(backend.database_url, "R1")[robot.boot_id]
    assert {(m, sid) for _, m, _, sid in first} == {(mode, None)}, first
    frame = _telemetry(backend)
    assert (frame["mode"], frame["estop_latched"], frame["session_id"]) == (mode, estopped, None)
    assert frame["hold_cause"] == ("estop" if estopped else None), frame
    if not estopped:
        return
    for refused in (START, {"type": "resume"}):
        assert _ack(command(backend, refused), "refused")["reason_code"] == "estop_latched"
    _ack(command(backend, {"type": "reset_estop"}))  # a restarted robot stands still
    wait_for(lambda: _telemetry(backend).get("estop_latched") is False, what="the reset")
    assert _telemetry(backend)["mode"] == "idle"  # §4.1: reset without a session


def test_the_robot_killed_at_random_moments_loses_and_doubles_nothing(tmp_path):
    """Kills at random moments of sessions at ×10 (as a session starts, while records come),
    one of them while e-stopped; restarts on the same outbox after 0–1 s; the backend runs
    throughout. Every boot is checked."""
    rng = random.Random(SEED)
    estopped_kill = rng.randrange(ROBOT_KILLS)
    robot = RobotProcess(tmp_path / "robot", robot_id="R1", speed=SPEED)
    journal_emissions(robot.outbox, robot_id="R1")
    kills: list[Kill] = []
    with (
        robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as backend,
    ):
        wait_for(lambda: robot_status(backend)["connected"], what="robot link")
        for i in range(ROBOT_KILLS):
            reply = command(backend, START)
            ack, acked_at = _ack(reply), time.monotonic()
            time.sleep(rng.uniform(1.0, 6.0))  # as the session starts, or records come
            estopped = i == estopped_kill
            if estopped:
                _ack(command(backend, {"type": "estop", "reason": "fault injection"}))
                time.sleep(rng.uniform(0.0, 1.5))  # braking, or standing
            robot_t = datetime.fromisoformat(ack["t"]) + timedelta(
                seconds=SPEED * (time.monotonic() - acked_at)
            )
            robot.kill9()
            kills.append(Kill(robot.boot_id, reply.json()["session_id"], robot_t, estopped))
            time.sleep(rng.uniform(0.0, 1.0))
            robot.restart()
            _after_restart(backend, robot, estopped=estopped)

        last_boot = robot.boot_id
        emitted = wait_for(
            lambda: _caught_up(robot, backend), what="the archive to catch up", timeout_s=90
        )
        held = archived_by_boot(backend.database_url, "R1")
        wait_for(lambda: outbox_unacked(robot.outbox) == 0, what="every envelope acked")
        tracks = telemetry_by_boot(backend.database_url, "R1")
        events = {b: archived_events(backend.database_url, "R1", b) for b in emitted}
        ended = {k.session_id: _session(backend, k.session_id)["status"] for k in kills}

    assert len(emitted) == ROBOT_KILLS + 1, "one boot a start"
    for boot, seqs in emitted.items():
        assert seqs == list(range(1, len(seqs) + 1)), f"the robot numbered {boot} with gaps"
    assert held == emitted, "lost or doubled: " + ", ".join(
        f"{b}: {len(held.get(b, []))} held of {len(s)}" for b, s in emitted.items()
    )
    boots = list(emitted)
    for kill, next_boot in zip(kills, boots[1:], strict=True):
        # §5.1: the new boot's first durable envelope ends the session the kill cut short
        seq, event, session_id, data = events[next_boot][0]
        assert (seq, event, session_id) == (1, "session_ended", kill.session_id)
        assert data == {"cause": "robot_restart", "aborted": True, "distance_m": None,
                        "chainage_m": None}  # fmt: skip
        assert ended[kill.session_id] == "aborted"
        # §6.1: a latch outlives the restart and is not announced twice
        if kill.estopped:
            names = [e[1] for e in events[next_boot]]
            assert [e[1] for e in events[kill.boot_id]].count("estop") == 1
            assert "estop" not in names and "estop_reset" in names, names
        # the track: written up to the break, no gap inside it
        track = tracks[kill.boot_id]
        assert max(_gaps(track), default=0.0) <= TRACK_GAP_S, (kill, _gaps(track))
        tail = (kill.robot_t - track[-1][0]).total_seconds()
        assert tail <= TRACK_TAIL_S, f"{kill}: the track ends {tail:.1f} s before the kill"
    assert max(_gaps(tracks[last_boot]), default=0.0) <= TRACK_GAP_S


def _caught_up(robot: RobotProcess, backend: BackendProcess) -> dict[str, list[int]] | None:
    """What each boot emitted, once the archive holds all of it."""
    emitted = emitted_by_boot(robot.outbox)
    held = archived_by_boot(backend.database_url, "R1")
    done = all(set(seqs) <= set(held.get(boot, [])) for boot, seqs in emitted.items())
    return emitted if done else None


def _session(backend: BackendProcess, session_id: str) -> dict:
    reply = httpx.get(f"{backend.url}/api/sessions/{session_id}", headers=backend.auth, timeout=5)
    reply.raise_for_status()
    return reply.json()


HEARTBEAT_TIMEOUT_S = 2.5
"""The robot's heartbeat timeout in these tests (``--heartbeat-timeout``, /v1/info
``heartbeat_timeout_s``): the console beats every 0.5 s, a stall silences it."""


def test_a_stall_past_the_heartbeat_timeout_holds_the_robot_until_resume(tmp_path):
    """docs/robot-api.md §6: a console silent for the heartbeat timeout brakes and holds a
    robot in session, with its events; the hold ends only on ``resume``. The console shows
    the link stale, then lost with an alarm, then back."""
    rng = random.Random(SEED)
    robot = RobotProcess(
        tmp_path / "robot", robot_id="R1", speed=SPEED, heartbeat_timeout_s=HEARTBEAT_TIMEOUT_S
    )
    journal_emissions(robot.outbox, robot_id="R1")
    with robot, TcpFaultProxy(robot.port) as proxy:
        info = httpx.get(f"{robot.url}/v1/info", headers=robot.headers).json()
        assert info["heartbeat_timeout_s"] == HEARTBEAT_TIMEOUT_S
        with BackendProcess(
            tmp_path / "backend", robots=one_robot(proxy.url, robot.token)
        ) as backend:
            wait_for(lambda: robot_status(backend)["link_state"] == "live", what="a live link")
            reply = command(backend, START)
            _ack(reply)
            session_id = reply.json()["session_id"]
            wait_for(lambda: _telemetry(backend).get("mode") == "tracking", what="tracking")
            time.sleep(rng.uniform(0.5, 2.0))
            with proxy.stalled():
                stalled_at = time.monotonic()
                wait_for(lambda: robot_status(backend)["link_state"] == "stale", what="stale")
                wait_for(lambda: robot_status(backend)["link_state"] == "lost", what="lost")
                wait_for(lambda: _robot_held(robot), what="the robot's hold, in its log")
                assert time.monotonic() - stalled_at > HEARTBEAT_TIMEOUT_S
            wait_for(lambda: robot_status(backend)["link_state"] == "live", what="live again")
            held = wait_for(
                lambda: (
                    (f := _telemetry(backend)).get("hold_cause") == "heartbeat_lost"
                    and abs(f["speed_mps"]) < STANDSTILL_MPS
                    and f
                ),
                what="the robot held at standstill, seen by the console",
            )
            assert (held["mode"], held["speed_cmd_mps"]) == ("safety_hold", 0.0), held
            time.sleep(2.0)  # heartbeats again, four of them: no motion without resume
            still = _telemetry(backend)
            assert (still["mode"], still["hold_cause"]) == ("safety_hold", "heartbeat_lost")

            _ack(command(backend, {"type": "resume"}))
            wait_for(lambda: _telemetry(backend).get("hold_cause") is None, what="hold ended")
            wait_for(lambda: _telemetry(backend).get("mode") == "tracking", what="tracking")
            _ack(command(backend, {"type": "stop"}))
            wait_for(lambda: _telemetry(backend).get("mode") == "idle", what="idle", timeout_s=60)
            emitted = emitted_by_boot(robot.outbox)[robot.boot_id]
            wait_for(
                lambda: (
                    len(archived_seqs(backend.database_url, "R1", robot.boot_id)) >= len(emitted)
                ),
                what="the archive to catch up",
                timeout_s=60,
            )
            emitted = emitted_by_boot(robot.outbox)
            held_seqs = archived_by_boot(backend.database_url, "R1")
            events = archived_events(backend.database_url, "R1", robot.boot_id)
            track = telemetry_by_boot(backend.database_url, "R1")[robot.boot_id]
            alarms = shared_alarms(backend, robot_id="R1")

    assert held_seqs == emitted, "lost or doubled across the stall"
    session = [(e, d) for _, e, sid, d in events if sid == session_id]
    holds = [d for e, d in session if e == "safety_hold"]
    assert holds == [{"cause": "heartbeat_lost", "active": True},
                     {"cause": "heartbeat_lost", "active": False}]  # fmt: skip
    modes = [(d["from"], d["to"], d["cause"]) for e, d in session if e == "mode_changed"]
    into = [i for i, m in enumerate(modes) if m[1:] == ("safety_hold", "heartbeat_lost")]
    assert len(into) == 1, modes
    # out of the hold once, by the resume (its cause is text for people, §7, not checked)
    assert [m[0] for m in modes].count("safety_hold") == 1, modes
    assert modes[into[0] + 1][0] == "safety_hold", modes
    # the track: the frames of the stall came late, not never; the hold is in it
    assert max(_gaps(track)) <= TRACK_GAP_S, _gaps(track)
    assert any(m == "safety_hold" and abs(v) < STANDSTILL_MPS for _, m, v, _ in track)
    history = [(a["kind"], a["severity"], a["state"], a["cleared_by"]) for a in alarms]
    assert ("link_stale", "warning", "cleared", "link_lost") in history, history
    assert ("link_lost", "alarm", "cleared", "link_restored") in history, history


def _robot_held(robot: RobotProcess) -> bool:
    return any(
        line.get("msg") == "safety hold" and line.get("cause") == "heartbeat_lost"
        for line in robot.log_lines()
    )
