"""The soak: a console under a field day's load for half an hour, and what it costs over time.

Three ``python -m sim_robot serve`` robots at ×100 run one simulated-hour session after
another behind one ``python -m backend serve`` (Viser on); ten dashboards read ``WS
/api/live`` throughout; once a minute an engineer lists the sessions, opens the latest
finished session's report and exports its CSV. The backend's resident memory and file
descriptors are sampled every few seconds; at the end every session is stopped, the archive
is left to catch up, and what each robot emitted (boot and seq, ``/v1/info`` and its outbox)
is compared with what the archive holds.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import threading
import time
from collections import Counter
from datetime import datetime
from pathlib import Path
from typing import Any

import httpx

from bench._fleet import (
    ROUTE,
    ConsoleUnderLoad,
    LiveClients,
    archive_rows,
    process_figures,
    tally,
    wait_for,
)

NAME = "soak"
SUMMARY = (
    "backend memory, file descriptors and the archive over a long run: 3 robots at ×100, "
    "10 live dashboards, an engineer's reads every minute"
)
NOTES = """\
`max_rss_growth_pct` is the largest resident set of the backend after the warm-up over its
resident set at the warm-up's end (`rss_warm_mib`); `rss_slope_*` are least-squares slopes
after the warm-up and over the run's last half (a bounded process has a last-half slope
near 0). The warm-up (`warmup_minutes`) is 5 minutes, or a sixth of a shorter run: the
archive's SQLite page caches, the interpreter's and Viser's first allocations fill in it.
`fd_growth` is the backend's open descriptors at the end less at the warm-up's end.
`records_lost` and `records_doubled` count durable envelopes (records and events): a robot
numbers them 1..`last_seq` in a boot, so what it emitted is that range (`/v1/info`), and
`outbox_unacked` is what its outbox still held at the end (0: everything was acked after
commit). `sim_hours` is one robot's clock (wall × speed); `physics_share` is how much of it
the simulation actually stepped (the latest `t_s` of each session's events over the
session's clock span): on a shared 2-core machine three ×100 robots cannot all keep up,
and then fewer records arrive per hour than in the field, which the figures say
(`records_per_minute`). The engineer's reads are timed (`export_s_max`, `report_s_max`) on
the latest finished session, which grows to one simulated hour (`export_rows_last`).
Reproduce with `nice -n 10 python -m bench soak --json` (`--minutes` for a shorter run;
`--trace DIR` serves the backend under `bench.traced_backend` to find where memory goes)."""

SESSION_SIM_S = 3600.0
"""Each session is one simulated hour, then stopped and the next started."""
_READ_PERIOD_S = 60.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--minutes", type=float, default=30.0, help="wall minutes (default 30)")
    parser.add_argument(
        "--warmup-minutes", type=float, help="default 5, or a sixth of a shorter run"
    )
    parser.add_argument("--speed", type=float, default=100.0, help="robots' time scale")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--clients", type=int, default=10, help="live dashboards")
    parser.add_argument("--scenario", default="demo")
    parser.add_argument("--sample-s", type=float, default=5.0, help="memory sampling period")
    parser.add_argument(
        "--trace", type=Path, help="serve the backend under bench.traced_backend, writing here"
    )
    parser.add_argument(
        "--trace-frames", type=int, default=0, help="with --trace: tracemalloc frames (0: off)"
    )


class _Engineer(threading.Thread):
    """Once a minute: the session list, the latest finished session's report and CSV."""

    def __init__(self, base_url: str, headers: dict[str, str]) -> None:
        super().__init__(name="engineer", daemon=True)
        self._base = base_url
        self._headers = headers
        self._done = threading.Event()
        self.reads = 0
        self.failures: list[str] = []
        self.export_s: list[float] = []
        self.report_s: list[float] = []
        self.export_rows = 0

    def stop(self) -> None:
        self._done.set()
        self.join(300)

    def run(self) -> None:
        with httpx.Client(base_url=self._base, headers=self._headers, timeout=300) as http:
            while not self._done.wait(_READ_PERIOD_S):
                try:
                    self._read(http)
                except httpx.HTTPError as exc:
                    self.failures.append(repr(exc))

    def _read(self, http: httpx.Client) -> None:
        listed = http.get("/api/sessions", params={"limit": 50})
        listed.raise_for_status()
        self.reads += 1
        finished = [s for s in listed.json()["data"] if s["ended_at"]]
        if not finished:
            return
        session_id = max(finished, key=lambda s: s["ended_at"])["id"]
        start = time.perf_counter()
        report = http.get(f"/api/sessions/{session_id}/report.html")
        self.report_s.append(time.perf_counter() - start)
        if report.status_code != 200:
            self.failures.append(f"report {report.status_code}")
        start, lines = time.perf_counter(), 0
        with http.stream("GET", f"/api/sessions/{session_id}/measurements.csv") as export:
            if export.status_code != 200:
                self.failures.append(f"export {export.status_code}")
            for _line in export.iter_lines():
                lines += 1
        self.export_s.append(time.perf_counter() - start)
        self.export_rows = lines - 1


class _Operator:
    """Keeps every robot in a session; stops each after one simulated hour.

    Its own client with a generous timeout: on a loaded machine a command may wait, and a
    slow answer is counted (``command_errors``), not a reason to end the soak.
    """

    def __init__(self, console: ConsoleUnderLoad, scenario: str, speed: float) -> None:
        self._robots = [r.robot_id for r in console.robots]
        backend = console.backend
        self._http = httpx.Client(base_url=backend.url, headers=backend.auth, timeout=30)
        self._scenario = scenario
        self._session_wall_s = SESSION_SIM_S / speed
        self._started: dict[str, float] = {}
        self._stopping: set[str] = set()
        self.sessions = 0
        self.refusals: list[str] = []
        self.refusal_codes: Counter[str] = Counter()
        """Refusals by command and the robot's ``reason_code`` (``http_N``: the console's)."""
        self.errors: list[str] = []

    def _command(self, robot_id: str, body: dict[str, Any]) -> dict[str, Any] | None:
        try:
            reply = self._http.post(f"/api/robots/{robot_id}/commands", json=body)
        except httpx.HTTPError as exc:
            self.errors.append(f"{body['type']}: {exc!r}")
            return None
        if reply.status_code != 200 or reply.json()["ack"]["status"] != "accepted":
            self.refusals.append(reply.text[:200])
            ack = reply.json().get("ack") if reply.status_code == 200 else None
            code = ack.get("reason_code") if ack else f"http_{reply.status_code}"
            self.refusal_codes[f"{body['type']}:{code}"] += 1
            return None
        return reply.json()

    def _status(self, robot_id: str) -> dict[str, Any] | None:
        try:
            return self._http.get(f"/api/robots/{robot_id}").raise_for_status().json()
        except httpx.HTTPError as exc:
            self.errors.append(f"status: {exc!r}")
            return None

    def step(self) -> None:
        for rid in self._robots:
            status = self._status(rid)
            if status is None:
                continue
            session = status["session_id"]
            mode = (status["telemetry"] or {}).get("mode")
            now = time.monotonic()
            if session is None and mode == "idle" and now - self._started.get(rid, -1e9) > 10:
                body = {"type": "start_session", "scenario": self._scenario, "route": ROUTE}
                if self._command(rid, body) is not None:
                    self._started[rid] = now
                    self._stopping.discard(rid)
                    self.sessions += 1
            elif (
                session is not None
                and rid not in self._stopping
                and now - self._started.get(rid, now) > self._session_wall_s
            ):
                self._command(rid, {"type": "stop"})
                self._stopping.add(rid)

    def stop_all(self) -> None:
        for rid in self._robots:
            if (self._status(rid) or {}).get("session_id") is not None:
                self._command(rid, {"type": "stop"})
        for rid in self._robots:
            wait_for(
                lambda r=rid: (self._status(r) or {"session_id": 1})["session_id"] is None,
                timeout_s=180,
                what=f"{rid} to end its session",
            )
        self._http.close()


def _slope(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of (minute, MiB) points, MiB a minute."""
    if len(points) < 2:
        return 0.0
    return statistics.linear_regression([p[0] for p in points], [p[1] for p in points]).slope


def _physics_share(database_url: str) -> float:
    """Simulated time the robots' simulations stepped over their sessions' clock spans."""
    rows = archive_rows(
        database_url,
        "select s.started_at, s.ended_at, max(json_extract(e.data, '$.t_s'))"
        " from inspection_sessions s join events e on e.session_id = s.id"
        " where s.ended_at is not null group by s.id",
    )
    stepped = sum(float(t or 0.0) for _start, _end, t in rows)
    spans = sum((_as_datetime(end) - _as_datetime(start)).total_seconds() for start, end, _ in rows)
    return stepped / spans if spans else 0.0


def _as_datetime(value: Any) -> datetime:
    return value if isinstance(value, datetime) else datetime.fromisoformat(str(value))


def run(options: argparse.Namespace) -> dict:
    minutes = options.minutes
    warmup = options.warmup_minutes
    if warmup is None:
        warmup = min(5.0, minutes / 6)
    if not 0 <= warmup < minutes:
        raise SystemExit(f"--warmup-minutes must be in 0..{minutes}, got {warmup}")
    load_before = os.getloadavg()[0]
    samples: list[tuple[float, float, int]] = []  # (minute, rss MiB, fds)
    with tempfile.TemporaryDirectory(prefix="bench-soak-") as tmp:
        console = ConsoleUnderLoad(
            Path(tmp),
            robots=options.robots,
            speed=options.speed,
            scenario=options.scenario,
            trace_dir=options.trace,
            trace_frames=options.trace_frames,
        )
        with (
            console,
            LiveClients(
                console.live_url, options.clients, headers=console.viewer_headers
            ) as clients,
        ):
            backend = console.backend
            pid = backend.proc.pid
            operator = _Operator(console, options.scenario, options.speed)
            engineer = _Engineer(backend.url, backend.auth_as("viewer"))
            engineer.start()
            start = time.monotonic()
            next_sample = start
            while (now := time.monotonic()) - start < minutes * 60:
                operator.step()
                if now >= next_sample:
                    samples.append(((now - start) / 60, *process_figures(pid)))
                    next_sample += options.sample_s
                time.sleep(1.0)
            wall_minutes = (time.monotonic() - start) / 60
            engineer.stop()
            operator.stop_all()
            counts = tally(console)
            physics = _physics_share(backend.database_url)
            drops = sum(c.drops for c in clients.counts)
            frames = [c.frames for c in clients.counts]
    after = [(m, rss, fds) for m, rss, fds in samples if m >= warmup]
    warm_m, rss_warm, fds_warm = after[0]
    last_half = [(m, rss) for m, rss, _ in after if m >= minutes / 2]
    return {
        "sim_hours": round(wall_minutes / 60 * options.speed, 2),
        "wall_minutes": round(wall_minutes, 2),
        "warmup_minutes": round(warm_m, 2),
        "max_rss_growth_pct": round(100 * (max(r for _, r, _ in after) - rss_warm) / rss_warm, 2),
        "fd_growth": after[-1][2] - fds_warm,
        "records_lost": counts.lost,
        "records_doubled": counts.doubled,
        "records_emitted": counts.emitted,
        "records_never_emitted": counts.never_emitted,
        "outbox_unacked": counts.outbox_unacked,
        "robot_restarts": counts.boots - options.robots,
        "records_per_minute": round(counts.emitted / wall_minutes),
        "physics_share": round(physics, 3),
        "rss_start_mib": round(samples[0][1], 1),
        "rss_warm_mib": round(rss_warm, 1),
        "rss_end_mib": round(after[-1][1], 1),
        "rss_max_mib": round(max(r for _, r, _ in samples), 1),
        "rss_slope_mib_per_min": round(_slope([(m, r) for m, r, _ in after]), 3),
        "rss_slope_last_half_mib_per_min": round(_slope(last_half), 3),
        "fd_warm": fds_warm,
        "fd_max": max(f for _, _, f in after),
        "robots": options.robots,
        "speed": options.speed,
        "sessions": operator.sessions,
        "session_refusals": len(operator.refusals),
        "first_refusal": operator.refusals[0][:120] if operator.refusals else "",
        "refusals_by_code": dict(sorted(operator.refusal_codes.items())),
        "command_errors": len(operator.errors),
        "live_clients": options.clients,
        "live_frames_per_client_min": min(frames),
        "live_drops": drops,
        "engineer_reads": engineer.reads,
        "engineer_failures": len(engineer.failures),
        "export_rows_last": engineer.export_rows,
        "export_s_max": round(max(engineer.export_s, default=0.0), 2),
        "report_s_max": round(max(engineer.report_s, default=0.0), 2),
        "load_1m_before": round(load_before, 2),
        "load_1m_after": round(os.getloadavg()[0], 2),
    }
