"""The fan-out: how late live telemetry reaches 50 dashboards, and how fast an e-stop acts.

Three ``python -m sim_robot serve`` robots at ×1 send telemetry at 10 Hz while tracking, one
``python -m backend serve`` (Viser on) fans it out on ``WS /api/live`` to 50 dashboards,
and every few seconds an operator presses E-STOP for one robot (then, at standstill,
``reset_estop`` and ``resume``), while the fan-out runs.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import threading
import time
from datetime import datetime
from pathlib import Path
from typing import Any

import httpx

from bench._fleet import ROUTE, ConsoleUnderLoad, CpuShares, LiveClients, wait_for

NAME = "fanout"
SUMMARY = (
    "live telemetry from 3 robots at 10 Hz to 50 dashboards: robot send → dashboard receipt; "
    "E-STOP API call → torque cut in the robot's telemetry"
)
NOTES = """\
Everything runs on one machine, so the robot's and the dashboards' wall clocks are the
same clock. `live_*_ms` is, for every telemetry frame every dashboard received, its arrival
(`time.time()` in the dashboard's process) less the robot's own stamp `t` of the frame,
which the robot takes just before sending it. At ×1 the robot's stamps are wall time (its
clock starts at the wall time and runs at the monotonic rate); the residual offset is
measured before and after the run with heartbeats sent straight to each robot (an ack's
stamp against the midpoint of its round trip, `robot_clock_offset_ms_max`, a few ms at
most), and subtracted. `live_frames_missed_pct` is the share of the telemetry frames the
robots sent (10 Hz each) that a dashboard never got (a slow dashboard loses frames, never
the robots). `estop_*_ms`: from the E-STOP API call (`POST /api/robots/{id}/commands`, no
token, as any crew member may) to the robot's stamp of its first telemetry frame that shows
the torque cut (`estop_latched` and a motor current of 0 A); the robot sends telemetry at
10 Hz, so up to 100 ms of it is the wait for the next frame (the simulated drives' current
is 0 A from the moment the robot accepts the e-stop, so the first latched frame shows the
cut). `estop_latch_*_ms` is to the first
frame that shows the latch (`estop_latched`, mode `estop`), `estop_ack_*_ms` the API call's
own answer (the robot took the latch), `estop_seen_*_ms` the first dashboard's receipt of
the cut frame. `*_cpu_pct` are each process's share of one core over the run (the
robots' mean): a low share with a long tail means the process waited for a core. The 50
dashboards share one asyncio loop in the benchmark's process, so their own scheduling is
in the figures, as a browser's would be. The load averages and the reference loop say how
busy the shared 2-core machine was. A latency benchmark, it runs at normal priority (it
takes about a fifth of a core): reproduce with `python -m bench fanout --json`."""

_ESTOP_PERIOD_S = 3.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--minutes", type=float, default=5.0, help="wall minutes (default 5)")
    parser.add_argument("--clients", type=int, default=50, help="live dashboards")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--scenario", default="demo")


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


def _clock_offsets_s(console: ConsoleUnderLoad, rounds: int = 20) -> dict[str, float]:
    """Each robot's clock less the wall clock: an ack's stamp against its round trip's midpoint,
    from the round with the shortest trip."""
    offsets = {}
    for robot in console.robots:
        best = (float("inf"), 0.0)
        with httpx.Client(base_url=robot.url, headers=robot.headers, timeout=10) as http:
            for i in range(rounds):
                body = {"type": "heartbeat", "command_id": f"bench-clock-{time.time_ns()}-{i}"}
                sent = time.time()
                ack = http.post("/v1/commands", json=body).raise_for_status().json()
                received = time.time()
                stamp = datetime.fromisoformat(ack["t"]).timestamp()
                best = min(best, (received - sent, stamp - (sent + received) / 2))
        offsets[robot.robot_id] = best[1]
    return offsets


class _Watch:
    """What the dashboards received: telemetry delays, and each e-stop's first cut frame."""

    def __init__(self, robots: list[str]) -> None:
        self.offsets: dict[str, float] = dict.fromkeys(robots, 0.0)
        self.delays_s: list[float] = []
        self.telemetry_frames = 0
        self._lock = threading.Lock()
        self._pressed: dict[str, float] = {}
        self._latched: dict[str, float] = {}
        self.estops: list[dict[str, float]] = []

    def press(self, robot_id: str, at: float) -> None:
        with self._lock:
            self._pressed[robot_id] = at
            self._latched.pop(robot_id, None)

    def on_frame(self, client: int, frame: dict[str, Any], received: float) -> None:
        if frame.get("type") != "telemetry":
            return
        rid = frame["robot_id"]
        stamp = datetime.fromisoformat(frame["t"]).timestamp() - self.offsets.get(rid, 0.0)
        self.delays_s.append(received - stamp)
        self.telemetry_frames += 1
        data = frame["data"]
        if not data["estop_latched"]:
            return
        with self._lock:
            pressed = self._pressed.get(rid)
            if pressed is None:
                return
            self._latched.setdefault(rid, stamp - pressed)
            if data["motor_current_a"] != 0.0:
                return
            del self._pressed[rid]
            latched = self._latched.pop(rid)
        self.estops.append(
            {"latch_s": latched, "cut_s": stamp - pressed, "seen_s": received - pressed}
        )


class _Operator(threading.Thread):
    """Every few seconds the next robot's E-STOP; at standstill reset and resume it."""

    def __init__(self, console: ConsoleUnderLoad, watch: _Watch) -> None:
        super().__init__(name="estop-operator", daemon=True)
        backend = console.backend
        self._http = httpx.Client(base_url=backend.url, timeout=30)
        self._auth = backend.auth
        self._robots = [r.robot_id for r in console.robots]
        self._watch = watch
        self._done = threading.Event()
        self.ack_s: list[float] = []
        self.errors: list[str] = []

    def stop(self) -> None:
        self._done.set()
        self.join(120)
        self._http.close()

    def _command(self, robot_id: str, body: dict, *, auth: bool = True) -> dict | None:
        try:
            reply = self._http.post(
                f"/api/robots/{robot_id}/commands", json=body, headers=self._auth if auth else {}
            )
            return reply.raise_for_status().json()["ack"]
        except httpx.HTTPError as exc:
            self.errors.append(f"{body['type']}: {exc!r}")
            return None

    def _reset_and_resume(self, robot_id: str) -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not self._done.is_set():
            ack = self._command(robot_id, {"type": "reset_estop"})
            if ack is not None and ack["status"] == "accepted":
                self._command(robot_id, {"type": "resume"})
                return
            time.sleep(0.3)  # still braking: reset waits for standstill
        self.errors.append(f"{robot_id}: no reset at standstill within 30 s")

    def run(self) -> None:
        turn = 0
        while not self._done.wait(_ESTOP_PERIOD_S):
            rid = self._robots[turn % len(self._robots)]
            turn += 1
            pressed = time.time()
            self._watch.press(rid, pressed)
            ack = self._command(rid, {"type": "estop", "reason": "fan-out bench"}, auth=False)
            if ack is not None and ack["status"] == "accepted":
                self.ack_s.append(time.time() - pressed)
            time.sleep(1.0)
            self._reset_and_resume(rid)


def _start_sessions(console: ConsoleUnderLoad, scenario: str) -> None:
    backend = console.backend
    with httpx.Client(base_url=backend.url, headers=backend.auth, timeout=30) as http:
        for robot in console.robots:
            body = {"type": "start_session", "scenario": scenario, "route": ROUTE}
            ack = http.post(f"/api/robots/{robot.robot_id}/commands", json=body).json()["ack"]
            if ack["status"] != "accepted":
                raise RuntimeError(f"{robot.robot_id} refused its session: {ack['reason']}")

        def all_tracking() -> bool:
            modes = [(r["telemetry"] or {}).get("mode") for r in http.get("/api/robots").json()]
            return all(m == "tracking" for m in modes)

        wait_for(all_tracking, timeout_s=120, what="every robot tracking")


def run(options: argparse.Namespace) -> dict:
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-fanout-") as tmp:
        console = ConsoleUnderLoad(
            Path(tmp), robots=options.robots, speed=1.0, scenario=options.scenario
        )
        with console:
            watch = _Watch([r.robot_id for r in console.robots])
            before = _clock_offsets_s(console)
            watch.offsets = before
            _start_sessions(console, options.scenario)
            with LiveClients(
                console.live_url, options.clients, watch.on_frame, console.viewer_headers
            ) as clients:
                operator = _Operator(console, watch)
                cpu = CpuShares(console)
                cpu.start()
                operator.start()
                start = time.monotonic()
                time.sleep(options.minutes * 60)
                operator.stop()
                elapsed = time.monotonic() - start
                shares = cpu.shares()
            after = _clock_offsets_s(console)
            drops = sum(c.drops for c in clients.counts)
    drift = max(abs(after[r] - before[r]) for r in before)
    delays_ms = [1e3 * d for d in watch.delays_s]
    cut_ms = [1e3 * e["cut_s"] for e in watch.estops]
    latch_ms = [1e3 * e["latch_s"] for e in watch.estops]
    seen_ms = [1e3 * e["seen_s"] for e in watch.estops]
    sent = options.robots * 10.0 * elapsed * options.clients
    return {
        "clients": options.clients,
        "robots": options.robots,
        "live_p50_ms": round(statistics.median(delays_ms), 1),
        "live_p99_ms": round(_percentile(delays_ms, 0.99), 1),
        "live_max_ms": round(max(delays_ms), 1),
        "live_frames": len(delays_ms),
        "live_frames_missed_pct": round(100 * max(0.0, 1 - watch.telemetry_frames / sent), 2),
        "live_drops": drops,
        "estop_p50_ms": round(_percentile(cut_ms, 0.5), 1),
        "estop_p99_ms": round(_percentile(cut_ms, 0.99), 1),
        "estop_max_ms": round(max(cut_ms, default=float("nan")), 1),
        "estops": len(cut_ms),
        "estop_latch_p50_ms": round(_percentile(latch_ms, 0.5), 1),
        "estop_latch_p99_ms": round(_percentile(latch_ms, 0.99), 1),
        "estop_ack_p99_ms": round(1e3 * _percentile(operator.ack_s, 0.99), 1),
        "estop_seen_p99_ms": round(_percentile(seen_ms, 0.99), 1),
        "operator_errors": len(operator.errors),
        "first_operator_error": operator.errors[0][:120] if operator.errors else "",
        **shares,
        "robot_clock_offset_ms_max": round(1e3 * max(abs(v) for v in before.values()), 2),
        "robot_clock_drift_ms": round(1e3 * drift, 2),
        "wall_minutes": round(elapsed / 60, 2),
        "load_1m_before": round(load_before, 2),
        "load_1m_after": round(os.getloadavg()[0], 2),
    }
