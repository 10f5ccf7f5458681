"""The README's demo command: robot and backend come up, the URL and the demo operator's
one-time password are printed (no token in a URL), Ctrl-C stops all."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import signal
import subprocess
import sys
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import httpx
import pytest

import inspection_db as db
from backend.auth_crypto import verify_password
from tests.utils.backend_process import free_port

ROOT = Path(__file__).resolve().parents[2]


def test_demo_prints_the_url_and_a_demo_operator_and_stops_cleanly_on_ctrl_c(tmp_path):
    port, robot_port, viser_port = free_port(), free_port(), free_port()
    proc = subprocess.Popen(
        [sys.executable, "scripts/demo.py", "--port", str(port), "--robot-port",
         str(robot_port), "--viser-port", str(viser_port), "--data-dir", str(tmp_path)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        url = sign_in = None
        deadline = time.monotonic() + 90
        while sign_in is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if line.startswith("Dashboard: "):
                url = line.split(" ", 1)[1].strip()
            if line.startswith("Sign in: "):
                sign_in = line.removeprefix("Sign in: ").split()
        assert url == f"http://127.0.0.1:{port}/", "the demo printed no dashboard URL"
        assert sign_in is not None, "the demo printed no sign-in"
        name, _, password = sign_in[:3]
        assert name == "demo" and len(password) >= 20
        base = url.rstrip("/")

        client = httpx.Client(base_url=base, headers={"Origin": base}, timeout=10)
        me = client.post("/api/auth/login", json={"name": name, "password": password}).json()
        assert me["role"] == "operator"
        deadline = time.monotonic() + 20
        while not client.get("/api/robots").json()[0]["connected"]:
            assert time.monotonic() < deadline, "the demo robot never connected"
            time.sleep(0.2)
        assert client.get("/api/viser").json()["url"] == "/viser/"
        assert client.get("/viser/").status_code == 200  # Viser, through the console
        # The simulated road's survey is in the register: its 400 m left curve from K12+600
        # turns the line by 1 rad, its 3 % climb from K13+100 raises it 9 m.
        stations = client.get("/api/assets/alignment", params={"highway": "G30"}).json()
        (s, e, n, z) = (list(c) for c in zip(*stations["stations"], strict=True))
        at = {round(c): (e[i], n[i], z[i]) for i, c in enumerate(s)}
        before = (at[12_595][0] - at[12_590][0], at[12_595][1] - at[12_590][1])
        after = (at[13_010][0] - at[13_005][0], at[13_010][1] - at[13_005][1])
        turn = math.atan2(after[1], after[0]) - math.atan2(before[1], before[0])
        assert turn == pytest.approx(1.0, abs=0.01)
        assert at[13_400][2] - at[13_100][2] == pytest.approx(9.0, abs=0.01)
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0
    assert "demo stopped" in out
    with httpx.Client() as client:
        for p in (port, robot_port):
            try:
                client.get(f"http://127.0.0.1:{p}/", timeout=1)
                raise AssertionError(f"port {p} still answers after Ctrl-C")
            except httpx.ConnectError:
                pass


def test_a_second_demo_start_gives_the_demo_operator_a_new_password(tmp_path):
    spec = importlib.util.spec_from_file_location("demo", ROOT / "scripts" / "demo.py")
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    url = f"sqlite:///{tmp_path / 'archive.sqlite'}"
    env = os.environ | {"GUARDRAIL_ARCHIVE_URL": url}
    first, second = demo._demo_operator(env), demo._demo_operator(env)
    assert first != second
    engine = db.make_engine(url)
    try:
        account, password_hash = db.account_with_hash(engine, "demo")
    finally:
        engine.dispose()
    assert account.role == "operator"
    assert verify_password(password_hash, second) and not verify_password(password_hash, first)


KINDS = {"plate_thickness", "coating_thickness", "centre_height", "post_tilt", "post_detected"}


SUMMARY_KEYS = {"session_status", "end_cause", "length_m", "measurements_by_kind",
                "rejected_records", "defects_open", "alarms_raised"}  # fmt: skip


def _headless(tmp_path, *extra: str) -> subprocess.CompletedProcess:
    ports = [str(free_port()) for _ in range(2)]
    return subprocess.run(
        [sys.executable, "scripts/demo.py", "--headless", "--length", "200", "--speed", "20",
         "--json", "--port", ports[0], "--robot-port", ports[1], "--data-dir", str(tmp_path),
         *extra],
        cwd=ROOT, capture_output=True, text=True, timeout=400,
    )  # fmt: skip


def _summary_line(proc: subprocess.CompletedProcess) -> dict:
    lines = proc.stdout.splitlines()
    assert len(lines) == 1, f"expected one JSON line, got {proc.stdout!r}; {proc.stderr[-2000:]}"
    line = json.loads(lines[0])
    # Issue 16's keys, as it names them; besides them only what says which session it was.
    assert set(line) - {"session_id", "started_at", "distance_m"} == SUMMARY_KEYS, line
    assert line["session_status"] in {"completed", "stopped", "aborted"}
    assert line["end_cause"] in {"route_end", "operator_stop", "estop", "fault", "robot_restart"}
    assert set(line["measurements_by_kind"]) == KINDS
    assert line["length_m"] == 200.0
    for key in ("rejected_records", "defects_open", "alarms_raised"):
        assert isinstance(line[key], int) and line[key] >= 0, key
    return line


def test_headless_demo_runs_a_whole_session_that_ends_by_itself_at_its_length(tmp_path):
    proc = _headless(tmp_path)
    line = _summary_line(proc)
    assert (line["session_status"], line["end_cause"]) == ("completed", "route_end"), line
    assert proc.returncode == 0
    assert line["distance_m"] == pytest.approx(200.0, abs=2.0)
    assert all(n > 0 for n in line["measurements_by_kind"].values()), line  # all five
    assert line["rejected_records"] == 0  # nothing past the stretch's end
    # The demo shows coating defects too: the thin zinc the demo road has at K12+160.
    engine = db.make_engine(f"sqlite:///{tmp_path / 'archive.sqlite'}")
    try:
        found = db.list_defects(engine, session_id=line["session_id"], limit=1000).items
    finally:
        engine.dispose()
    assert "thin_coating" in {d.kind for d in found}, [d.kind for d in found]
    assert len([d for d in found if d.state == "open"]) >= line["defects_open"] > 0


def test_headless_demo_stops_a_session_still_running_at_its_deadline_and_exits_1(tmp_path):
    proc = _headless(tmp_path, "--timeout", "4")
    line = _summary_line(proc)
    assert line["session_status"] == "stopped"
    assert 0.0 < line["distance_m"] < 200.0
    assert proc.returncode == 1
    assert "did not end within 4 s" in proc.stderr


def test_headless_demo_inspects_one_stretch_years_apart_and_the_zinc_wears_between(tmp_path):
    proc = subprocess.run(
        [sys.executable, "scripts/demo.py", "--headless", "--length", "100", "--speed", "20",
         "--json", "--port", str(free_port()), "--robot-port", str(free_port()),
         "--data-dir", str(tmp_path), "--inspections", "2", "--years-apart", "10"],
        cwd=ROOT, capture_output=True, text=True, timeout=400,
    )  # fmt: skip
    lines = [json.loads(text) for text in proc.stdout.splitlines()]
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert [line["session_status"] for line in lines] == ["completed", "completed"]
    first, last = (datetime.fromisoformat(line["started_at"]) for line in lines)
    assert last - first == pytest.approx(timedelta(days=3652.5), abs=timedelta(hours=1))
    assert abs(datetime.now(UTC) - last) < timedelta(minutes=10)  # the last is today

    engine = db.make_engine(f"sqlite:///{tmp_path / 'archive.sqlite'}")
    try:
        panels = db.list_assets(engine, highway_code="G30", direction="up", kind="panel",
                                limit=1000).items  # fmt: skip
        zinc = [k.points for a in panels for k in db.asset_history(engine, a.id).kinds
                if k.kind == "coating_thickness"]  # fmt: skip
    finally:
        engine.dispose()
    # The coating stop at K12+080 gauged the same panel both times, ten years of zinc apart.
    twice = [points for points in zinc if len(points) == 2]
    assert twice, zinc
    assert all(later.mean < earlier.mean - 5.0 for earlier, later in twice)
