"""The 3D view through the console: Viser's page and socket at /viser/, for the signed-in."""

from __future__ import annotations

import asyncio
import ipaddress
from datetime import UTC, datetime, timedelta

import httpx
import pytest
import viser
from sqlalchemy import insert
from websockets.asyncio.client import connect
from websockets.exceptions import InvalidStatus

import inspection_db as db
from inspection_db.models import TelemetrySample
from tests.utils.backend_process import BackendProcess, free_port

T0 = datetime(2026, 6, 1, 8, tzinfo=UTC)


def seed(url: str) -> None:
    """A session with a minute of archived track, and one without any."""
    engine = db.make_engine(url)
    db.upgrade(engine)
    route = db.ensure_route(engine, highway_code="G30", direction="up", chainage_origin_m=0.0,
                            length_m=100.0)  # fmt: skip
    for sid in ("tracked", "untracked"):
        db.create_session(engine, robot_id="R1", route_id=route.id, session_id=sid)
    with engine.begin() as conn:
        conn.execute(insert(TelemetrySample), [
            {"robot_id": "R1", "boot_id": "b", "session_id": "tracked",
             "t": T0 + timedelta(seconds=i), "t_second": int(T0.timestamp()) + i,
             "mode": "tracking", "chainage_m": 0.5 * i, "speed_mps": 0.5, "speed_cmd_mps": 0.5,
             "range_m": None, "control_distance_m": None, "control_distance_target_m": 25.0,
             "motor_current_a": 3.0, "battery_soc": 0.9}
            for i in range(61)
        ])  # fmt: skip
    engine.dispose()


@pytest.fixture(scope="module")
def backend(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("viser")
    url = f"sqlite:///{workdir / 'archive.sqlite'}"
    seed(url)
    with BackendProcess(workdir, robots=[], database_url=url, viser_port=free_port()) as b:
        yield b


def listening_addresses(port: int) -> set[str]:
    """The local addresses this machine's sockets listen on at ``port``, from the kernel's
    own tables (no traffic: nothing is sent to any address)."""
    found = set()
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with open(table) as f:
            next(f)
            for line in f:
                local, _remote, state = line.split()[1:4]
                address, _, hex_port = local.partition(":")
                if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                    raw = bytes.fromhex(address)
                    words = [raw[i : i + 4][::-1] for i in range(0, len(raw), 4)]
                    found.add(ipaddress.ip_address(b"".join(words)).compressed)
                    assert len(address) == width
    return found


def test_viser_listens_on_loopback_only(backend):
    """No side door: Viser's own port is reachable from this machine alone."""
    assert listening_addresses(backend.viser_port) == {"127.0.0.1"}
    assert listening_addresses(backend.port) == {"127.0.0.1"}  # the console's, as configured


def test_the_page_is_viser_s_own_through_the_console(backend):
    page = httpx.get(f"{backend.url}/viser/", headers=backend.auth_as("viewer"), timeout=10)
    direct = httpx.get(f"http://127.0.0.1:{backend.viser_port}/", timeout=10)
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert page.content == direct.content
    assert httpx.get(f"{backend.url}/viser/", timeout=10).status_code == 401


def test_the_socket_passes_viser_s_messages_both_ways(backend):
    url = backend.url.replace("http", "ws") + "/viser"
    protocol = f"viser-v{viser.__version__}"

    async def first_messages() -> tuple[str | None, list[bytes]]:
        headers = {**backend.auth_as("viewer"), "Origin": backend.url}
        async with connect(url, additional_headers=headers, subprotocols=[protocol]) as ws:
            got = [await asyncio.wait_for(ws.recv(), 10)]
            return ws.subprotocol, got

    subprotocol, messages = asyncio.run(first_messages())
    assert subprotocol == protocol
    assert messages and isinstance(messages[0], bytes)  # Viser's msgpack frames


def test_the_socket_refuses_nobody_and_a_foreign_page(backend):
    url = backend.url.replace("http", "ws") + "/viser"

    async def status(headers: dict) -> int:
        try:
            async with connect(url, additional_headers=headers):
                return 101
        except InvalidStatus as exc:
            return exc.response.status_code

    assert asyncio.run(status({})) == 401
    foreign = {**backend.auth_as("viewer"), "Origin": "http://elsewhere.test"}
    assert asyncio.run(status(foreign)) == 403


def test_a_session_s_replay_opens_in_the_view_for_a_viewer(backend):
    viewer = backend.auth_as("viewer")
    reply = httpx.post(f"{backend.url}/api/viser/replay/tracked", headers=viewer, timeout=20)
    assert reply.status_code == 200, reply.text
    assert reply.json() == {"session_id": "tracked", "duration_s": 60.0, "url": "/viser/"}
    none = httpx.post(f"{backend.url}/api/viser/replay/untracked", headers=viewer, timeout=20)
    assert (none.status_code, none.json()["detail"]) == (
        404, "session_id: session 'untracked' has no archived track to replay",
    )  # fmt: skip
