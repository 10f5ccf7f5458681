"""Health and readiness answer everybody; readiness is 503 while the archive does not answer.

A real backend on PostgreSQL through a TCP proxy, which is then made to drop the archive's
connections and refuse new ones: the database is away, as a failed server or network makes it.
"""

from __future__ import annotations

import httpx
import pytest
from sqlalchemy.engine import make_url

from tests.utils.backend_process import BackendProcess
from tests.utils.postgres import fresh_schema_url
from tests.utils.tcp_fault_proxy import TcpFaultProxy


@pytest.fixture
def proxied_archive():
    with fresh_schema_url("ready") as url:
        parsed = make_url(url)
        with TcpFaultProxy(parsed.port or 5432) as proxy:
            yield proxy, parsed.set(port=proxy.port).render_as_string(hide_password=False)


def test_readiness_is_503_while_the_archive_is_away_and_health_still_answers(
    tmp_path, proxied_archive
):
    proxy, url = proxied_archive
    with BackendProcess(tmp_path, robots=[], database_url=url) as backend:
        assert httpx.get(f"{backend.url}/api/ready", timeout=10).json() == {"status": "ready"}
        proxy.refuse(True)
        proxy.cut()
        away = httpx.get(f"{backend.url}/api/ready", timeout=30)
        assert (away.status_code, away.json()["detail"]) == (503, "the archive does not answer")
        health = httpx.get(f"{backend.url}/api/health", timeout=30)
        assert (health.status_code, health.json()["database"]) == (200, "unreachable")
        proxy.refuse(False)
        back = httpx.get(f"{backend.url}/api/ready", timeout=30)
        assert (back.status_code, back.json()) == (200, {"status": "ready"})
