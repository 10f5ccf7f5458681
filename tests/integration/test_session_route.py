"""A session through the console: the coating spacing of its profile, and an end on its own."""

from __future__ import annotations

import httpx
import pytest

from tests.utils.backend_process import BackendProcess
from tests.utils.console import command, robot_status, wait_for
from tests.utils.robot_process import RobotProcess

SHORT = {"highway": "G30", "direction": "up", "start_chainage_m": 12000.0, "length_m": 12.0}


@pytest.fixture(scope="module")
def backend(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("route")
    with RobotProcess(workdir, robot_id="R1", scenario="demo", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(workdir, robots=robots) as proc:
            wait_for(lambda: robot_status(proc)["connected"], what="robot link")
            yield proc


def _session(backend, session_id: str) -> dict:
    return httpx.get(
        f"{backend.url}/api/sessions/{session_id}", headers=backend.auth, timeout=5
    ).json()


def _events(backend, session_id: str, kind: str) -> list[dict]:
    events = httpx.get(
        f"{backend.url}/api/sessions/{session_id}/events", headers=backend.auth, timeout=5
    ).json()
    return [e for e in events["data"] if e["event"] == kind]


def _start(backend, **fields) -> str:
    reply = command(backend, {"type": "start_session", "route": SHORT, **fields})
    assert reply.status_code == 200, reply.text
    assert reply.json()["ack"]["status"] == "accepted", reply.text
    return reply.json()["session_id"]


def _ended(backend, session_id: str) -> dict:
    return wait_for(
        lambda: (_events(backend, session_id, "session_ended") or [None])[0],
        timeout_s=60.0,
        what="the robot's session_ended in the archive",
    )


@pytest.mark.parametrize(("given", "sent"), [({}, 80.0), ({"coating_spacing_m": 40.0}, 40.0)])
def test_the_console_sends_the_profiles_coating_spacing_unless_the_operator_gives_one(
    backend, given, sent
):
    session_id = _start(backend, standard_profile="us", **given)
    assert _session(backend, session_id)["parameters"]["coating_spacing_m"] == sent
    started = wait_for(
        lambda: _events(backend, session_id, "session_started"), what="session_started"
    )
    assert started[0]["data"]["coating_spacing_m"] == sent
    _ended(backend, session_id)


def test_a_session_ends_at_its_length_on_its_own_and_nothing_it_sent_is_refused(backend):
    session_id = _start(backend)
    ended = _ended(backend, session_id)
    data = ended["data"]
    assert (data["cause"], data["aborted"]) == ("route_end", False)
    assert data["distance_m"] == pytest.approx(12.0, abs=1.0)
    assert data["chainage_m"] == pytest.approx(12000.0 + data["distance_m"])
    session = wait_for(
        lambda: (s := _session(backend, session_id))["status"] != "running" and s,
        what="the archive's session closed",
    )
    assert session["status"] == "completed"
    assert session["measurements"] > 20 and session["rejected_records"] == 0
    assert 0.0 <= session["chainage_min_m"] <= session["chainage_max_m"] <= 12.0


def _archived(backend, session_id: str) -> list[tuple]:
    """Every archived measurement of the session, page by page: what it measured, where."""
    rows, after = [], None
    while True:
        params = {"limit": 1000} | ({"after": after} if after else {})
        page = httpx.get(
            f"{backend.url}/api/sessions/{session_id}/measurements",
            params=params,
            headers=backend.auth,
            timeout=5,
        ).json()
        rows += [(m["kind"], m["value"], m["chainage_m"], m["post_number"], m["verdict"])
                 for m in page["data"]]  # fmt: skip
        if page["next"] is None:
            return rows
        after = page["next"]


def _inspected(backend, route: dict) -> tuple[dict, list[tuple]]:
    reply = command(backend, {"type": "start_session", "route": route})
    assert reply.json()["ack"]["status"] == "accepted", reply.text
    session_id = reply.json()["session_id"]
    _ended(backend, session_id)
    session = wait_for(
        lambda: (s := _session(backend, session_id))["status"] != "running" and s,
        what="the archive's session closed",
    )
    assert session["status"] == "completed", session
    return session, _archived(backend, session_id)


def test_two_stretches_give_different_archives_and_the_same_stretch_the_same(backend):
    """Issue 16's first finding: K12+000, K12+400 and K13+000 down archived one guardrail."""
    k12, first = _inspected(backend, SHORT)
    _, again = _inspected(backend, SHORT)
    _, k12_4 = _inspected(backend, SHORT | {"start_chainage_m": 12400.0})
    k13, down = _inspected(backend, SHORT | {"start_chainage_m": 13000.0, "direction": "down"})
    assert first and first == again  # the same stretch: the same archive, reading by reading

    def plates(rows: list[tuple]) -> tuple:
        return tuple(value for kind, value, *_ in rows if kind == "plate_thickness")

    assert len({plates(first), plates(k12_4), plates(down)}) == 3
    assert (k12["route"]["chainage_origin_m"], k13["route"]["chainage_origin_m"]) == (
        12000.0,
        13000.0,
    )
    assert k13["end_chainage_m"] < 13000.0  # down the road from its start
