"""Admins add, change and remove robots of a running console (``/api/fleet/robots``), over
a real backend and a real ``python -m sim_robot serve`` robot: the link opens, a session
runs, disabling and removing close the link (the robot sees every connection closed), the
archive stays; every change is audited; no answer and no log line holds the robot's token.
"""

from __future__ import annotations

import httpx
import pytest

import inspection_db as db
from tests.utils.backend_process import BackendProcess, free_port
from tests.utils.console import ROUTE, command, wait_for
from tests.utils.postgres import fresh_schema_url
from tests.utils.robot_process import RobotProcess
from tests.utils.tcp_fault_proxy import TcpFaultProxy

REGISTER = "/api/fleet/robots"
DEPLOYED = "D1"
"""The deployment's robot (GUARDRAIL_ROBOTS), at a port where nothing listens."""
DEPLOYED_TOKEN = "deployment-token-0d5e7a1b"


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("register-robot")
    with RobotProcess(workdir, robot_id="R7", scenario="demo", speed=4.0) as proc:
        yield proc


@pytest.fixture(scope="module")
def proxy(robot):
    """The console reaches R7 through this, so the test sees the connections it holds."""
    with TcpFaultProxy(robot.port) as proxy:
        yield proxy


@pytest.fixture(scope="module")
def archive_url(request, tmp_path_factory):
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path_factory.mktemp('register-archive') / 'archive.sqlite'}"
        return
    with fresh_schema_url("register") as url:
        yield url


@pytest.fixture(scope="module")
def backend(tmp_path_factory, robot, archive_url):
    workdir = tmp_path_factory.mktemp("register")
    deployed = [{"robot_id": DEPLOYED, "url": f"http://127.0.0.1:{free_port()}",
                 "token": DEPLOYED_TOKEN}]  # fmt: skip
    with BackendProcess(workdir, robots=deployed, database_url=archive_url) as proc:
        proc.robot_tokens.add(robot.token)  # the added robot's token: never in the log either
        yield proc
        assert proc.secrets_in_log() == []


def pytest_generate_tests(metafunc):
    if "archive_url" in metafunc.fixturenames:
        engines = ["sqlite", pytest.param("postgresql", marks=pytest.mark.postgres)]
        metafunc.parametrize("archive_url", engines, indirect=True, scope="module")


class Answers:
    """Every answer a test got, so it can say no token was in any of them."""

    def __init__(self, backend: BackendProcess) -> None:
        self.backend = backend
        self.texts: list[str] = []

    def __call__(self, method: str, path: str, role: str | None = "admin", **kw) -> httpx.Response:
        headers = self.backend.auth_as(role) if role else {}
        token = (kw.get("json") or {}).get("token")
        if isinstance(token, str) and len(token) >= 8:
            self.backend.robot_tokens.add(token)  # no log line may show it
        reply = httpx.request(method, self.backend.url + path, headers=headers, timeout=15, **kw)
        self.texts.append(reply.text)
        return reply

    def holding(self, secret: str) -> list[str]:
        return [t for t in self.texts if secret in t]


@pytest.fixture
def api(backend, robot):
    answers = Answers(backend)
    yield answers
    assert answers.holding(robot.token) == []
    assert answers.holding(DEPLOYED_TOKEN) == []


def status(api, robot_id: str) -> dict | None:
    reply = api("GET", f"/api/robots/{robot_id}", role="viewer")
    return reply.json() if reply.status_code == 200 else None


def entry(api, robot_id: str) -> dict | None:
    listed = api("GET", REGISTER).json()["data"]
    return next((e for e in listed if e["robot_id"] == robot_id), None)


def actions(backend, action: str) -> list[db.ActionAuditRow]:
    engine = db.make_engine(backend.database_url)
    try:
        return [a for a in db.list_action_audit(engine, limit=1000) if a.action == action]
    finally:
        engine.dispose()


def test_an_added_robot_connects_runs_a_session_and_is_disabled_then_removed(
    api, backend, robot, proxy
):
    added = api("POST", REGISTER, json={"robot_id": "R7", "url": proxy.url, "token": robot.token})
    assert added.status_code == 201, added.text
    body = added.json()
    assert (body["robot_id"], body["url"], body["source"], body["enabled"]) == (
        "R7", proxy.url, "register", True,
    )  # fmt: skip
    assert (body["token_set"], body["token_hint"], body["added_by"]) == (
        True, robot.token[-2:], "test-admin",
    )  # fmt: skip
    assert "token" not in body
    wait_for(lambda: (status(api, "R7") or {}).get("connected"), what="R7 connected")
    robots = api("GET", "/api/robots", role="viewer").json()
    assert {r["robot_id"] for r in robots} == {DEPLOYED, "R7"}

    started = command(backend, {"type": "start_session", "route": ROUTE}, robot_id="R7")
    assert started.json()["ack"]["status"] == "accepted", started.text
    session_id = started.json()["session_id"]
    wait_for(lambda: status(api, "R7")["session_id"] == session_id, what="session running")
    wait_for(
        lambda: api("GET", f"/api/sessions/{session_id}", role="viewer").json()["measurements"],
        timeout_s=60,
        what="the session's first readings archived",
    )
    busy = api("PATCH", f"{REGISTER}/R7", json={"enabled": False})
    assert busy.status_code == 409
    assert f"robot R7 is running session {session_id}: stop it" in busy.json()["detail"]
    assert api("DELETE", f"{REGISTER}/R7").status_code == 409
    assert command(backend, {"type": "stop"}, robot_id="R7").json()["ack"]["status"] == "accepted"
    wait_for(lambda: status(api, "R7")["session_id"] is None, timeout_s=60, what="session ended")

    disabled = api("PATCH", f"{REGISTER}/R7", json={"enabled": False})
    assert disabled.status_code == 200, disabled.text
    assert (disabled.json()["enabled"], disabled.json()["linked"]) == (False, False)
    assert status(api, "R7") is None
    wait_for(lambda: proxy.open_sockets == 0, what="every connection to R7 closed")
    assert [r["robot_id"] for r in api("GET", "/api/robots", role="viewer").json()] == [DEPLOYED]

    enabled = api("PATCH", f"{REGISTER}/R7", json={"enabled": True})
    assert enabled.json()["linked"] is True
    wait_for(lambda: (status(api, "R7") or {}).get("connected"), what="R7 connected again")

    removed = api("DELETE", f"{REGISTER}/R7")
    assert removed.status_code == 200, removed.text
    assert removed.json()["removed"] is True
    assert entry(api, "R7") is None and status(api, "R7") is None
    wait_for(lambda: proxy.open_sockets == 0, what="every connection to R7 closed")
    session = api("GET", f"/api/sessions/{session_id}", role="viewer")
    assert session.status_code == 200 and session.json()["robot_id"] == "R7"
    assert session.json()["measurements"] > 0
    events = api("GET", f"/api/sessions/{session_id}/events", role="viewer").json()["data"]
    assert {"session_started", "session_ended"} <= {e["event"] for e in events}
    assert [a.outcome for a in actions(backend, "robot_removed")][:1] == ["ok"]


def test_a_new_token_reopens_the_link_and_a_wrong_one_is_refused_by_the_robot(api, backend, robot):
    added = api("POST", REGISTER, json={"robot_id": "R7", "url": robot.url, "token": robot.token})
    assert added.status_code == 201, added.text
    wait_for(lambda: (status(api, "R7") or {}).get("connected"), what="R7 connected")
    wrong = api("PATCH", f"{REGISTER}/R7", json={"token": "not-the-robots-token"})
    assert (wrong.status_code, wrong.json()["token_hint"]) == (200, "en")
    wait_for(
        lambda: (s := status(api, "R7")) and not s["connected"] and s["last_error"],
        what="the robot refusing the wrong token",
    )
    right = api("PATCH", f"{REGISTER}/R7", json={"token": robot.token, "url": robot.url + "/"})
    assert (right.status_code, right.json()["url"]) == (200, robot.url)
    wait_for(lambda: (status(api, "R7") or {}).get("connected"), what="R7 connected again")
    backend.stop()
    backend.start()  # the register outlives the process: R7 is linked again at start
    wait_for(lambda: (status(api, "R7") or {}).get("connected"), what="R7 linked after restart")
    assert api("DELETE", f"{REGISTER}/R7").status_code == 200


@pytest.mark.parametrize(
    ("body", "detail"),
    [
        ({"robot_id": "R 8", "url": "http://127.0.0.1:1", "token": "long-enough-1"},
         "robot_id must be 1..64 of A-Z"),
        ({"robot_id": "R8", "url": "ftp://127.0.0.1:1", "token": "long-enough-1"},
         "url must start with http:// or https://"),
        ({"robot_id": "R8", "url": "http://me:pw@127.0.0.1:1", "token": "long-enough-1"},
         "url must not hold a user or password"),
        ({"robot_id": "R8", "url": "http://127.0.0.1:1", "token": "short"},
         "token must be 8 characters or more"),
        ({"robot_id": "R8", "token": "long-enough-1"}, "url: Field required"),
        ({"robot_id": "R8", "url": "http://127.0.0.1:1", "token": 12345678},
         "token: Input should be a valid string"),
        ({"robot_id": "R8", "url": "http://127.0.0.1:1", "token": "long-enough-1", "x": 1},
         "x: Extra inputs are not permitted"),
    ],
)  # fmt: skip
def test_bad_input_is_a_422_naming_the_field_and_never_repeating_the_token(api, body, detail):
    reply = api("POST", REGISTER, json=body)
    assert reply.status_code == 422
    assert detail in reply.json()["detail"]
    assert str(body.get("token")) not in reply.text
    assert entry(api, "R8") is None


def test_a_duplicate_a_deployment_robot_and_an_unknown_one_are_refused(api, backend):
    new = {
        "robot_id": "R9",
        "url": "http://127.0.0.1:9",
        "token": "r9-token-long",
        "enabled": False,
    }
    assert api("POST", REGISTER, json=new).status_code == 201
    again = api("POST", REGISTER, json=new)
    assert (again.status_code, again.json()["detail"]) == (
        409,
        "robot_id 'R9' is registered already",
    )
    deployed = api("POST", REGISTER, json=new | {"robot_id": DEPLOYED})
    assert deployed.status_code == 409
    assert "comes from the deployment (GUARDRAIL_ROBOTS)" in deployed.json()["detail"]
    assert api("PATCH", f"{REGISTER}/{DEPLOYED}", json={"enabled": False}).status_code == 409
    assert api("DELETE", f"{REGISTER}/{DEPLOYED}").status_code == 409
    assert api("PATCH", f"{REGISTER}/R10", json={"enabled": True}).status_code == 404
    assert api("DELETE", f"{REGISTER}/R10").status_code == 404
    listed = {e["robot_id"]: e for e in api("GET", REGISTER).json()["data"]}
    assert listed[DEPLOYED]["source"] == "deployment" and listed[DEPLOYED]["token_hint"] is None
    assert (listed["R9"]["enabled"], listed["R9"]["linked"]) == (False, False)
    assert status(api, "R9") is None  # disabled: no link, not on the dashboards
    assert api("DELETE", f"{REGISTER}/R9").status_code == 200


def test_only_an_admin_changes_the_register_and_every_change_is_audited(api, backend):
    new = {"robot_id": "R11", "url": "http://127.0.0.1:9", "token": "r11-token-long"}
    for role, code in (("viewer", 403), ("operator", 403), (None, 401)):
        assert api("POST", REGISTER, json=new, role=role).status_code == code
        assert api("GET", REGISTER, role=role).status_code == code
        assert api("DELETE", f"{REGISTER}/R11", role=role).status_code == code
    assert entry(api, "R11") is None
    assert api("POST", REGISTER, json=new | {"enabled": False}).status_code == 201
    assert api("POST", REGISTER, json=new).status_code == 409
    assert api("PATCH", f"{REGISTER}/R11", json={"enabled": "sometimes"}).status_code == 422
    assert api("PATCH", f"{REGISTER}/R11", json={"token": "r11-token-new!"}).status_code == 200
    assert api("DELETE", f"{REGISTER}/R11").status_code == 200
    rows = [a for a in actions(backend, "robot_added") + actions(backend, "robot_changed")
            + actions(backend, "robot_removed") if a.target == "robot R11"]  # fmt: skip
    seen = sorted((a.action, a.outcome, a.account, a.role, a.source) for a in rows)
    admin = ("test-admin", "admin", "127.0.0.1")
    assert seen == [
        ("robot_added", "ok", *admin),
        ("robot_added", "refused", *admin),
        ("robot_changed", "ok", *admin),
        ("robot_changed", "refused", *admin),
        ("robot_removed", "ok", *admin),
    ]
    details = " ".join(a.detail or "" for a in rows)
    assert "token set" in details and "enabled: Input should be a valid boolean" in details
    assert "r11-token" not in details


def test_a_register_robot_the_deployment_lists_too_is_the_deployments(api, backend, tmp_path):
    """Added at the console, then declared in the deployment: the deployment's URL is linked
    and the register entry is shown shadowed until an admin removes it."""
    new = {"robot_id": "R12", "url": "http://127.0.0.1:9", "token": "r12-token-long"}
    assert api("POST", REGISTER, json=new).status_code == 201
    deployed = [{"robot_id": "R12", "url": "http://127.0.0.1:10", "token": "r12-deployed-tok"}]
    with BackendProcess(tmp_path, robots=deployed, database_url=backend.database_url) as other:
        later = Answers(other)
        listed = [e for e in later("GET", REGISTER).json()["data"] if e["robot_id"] == "R12"]
        assert [(e["source"], e["url"], e["shadowed"], e["linked"]) for e in listed] == [
            ("deployment", "http://127.0.0.1:10", False, True),
            ("register", "http://127.0.0.1:9", True, False),
        ]
        assert later("GET", "/api/robots/R12", role="viewer").json()["url"] == "http://127.0.0.1:10"
        assert "register entry R12 not linked: GUARDRAIL_ROBOTS holds that id" in other.log()
        assert later.holding("r12-token-long") == [] and other.secrets_in_log() == []
    assert api("DELETE", f"{REGISTER}/R12").status_code == 200
