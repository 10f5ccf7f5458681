"""The README's demo command: robot and backend come up, the URL is printed, Ctrl-C stops all."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx

from tests.utils.backend_process import free_port

ROOT = Path(__file__).resolve().parents[2]


def test_demo_prints_the_dashboard_url_and_stops_cleanly_on_ctrl_c(tmp_path):
    port, robot_port, viser_port = free_port(), free_port(), free_port()
    proc = subprocess.Popen(
        [sys.executable, "scripts/demo.py", "--port", str(port), "--robot-port",
         str(robot_port), "--viser-port", str(viser_port), "--data-dir", str(tmp_path)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        url = None
        deadline = time.monotonic() + 60
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if line.startswith("Dashboard: "):
                url = line.split(" ", 1)[1].strip()
        assert url is not None, "the demo printed no dashboard URL"
        base, token = url.split("/#token=")
        assert base == f"http://127.0.0.1:{port}"
        assert len(token) >= 24

        deadline = time.monotonic() + 20
        while not httpx.get(f"{base}/api/robots").json()[0]["connected"]:
            assert time.monotonic() < deadline, "the demo robot never connected"
            time.sleep(0.2)
        assert httpx.get(f"{base}/api/viser").json()["url"].endswith(f":{viser_port}")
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
