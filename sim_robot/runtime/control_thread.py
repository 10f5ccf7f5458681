"""The robot's control thread: ticks paced by the clock, telemetry, and commands between ticks.

:class:`RuntimeLoop` runs a :class:`~sim_robot.runtime.RobotRuntime` on its own
thread. Control ticks follow the runtime's clock (scaled or paused), telemetry
frames go out at their own rate in wall time, and commands are executed
between ticks the moment they arrive. An ``estop`` does not come this way: the server
hands it to the runtime on its own thread (under the runtime's lock, which every tick
and command holds), so it never waits behind a queued command; it cuts torque there
and then, and the runtime counts its ticks again from that moment. A session's world is
built before its ``start_session`` is queued here (:meth:`MotionCore.prepare`), so no
command holds this thread for long.
"""

from __future__ import annotations

import concurrent.futures
import queue
import threading
from collections.abc import Callable
from typing import TypeVar

from sim_robot.runtime.robot_runtime import RobotRuntime

__all__ = ["RuntimeLoop"]

T = TypeVar("T")


class RuntimeLoop:
    """Runs a :class:`RobotRuntime` on its own thread, paced by the runtime's clock."""

    def __init__(self, runtime: RobotRuntime, on_error: Callable[[BaseException], None]) -> None:
        self.runtime = runtime
        self._on_error = on_error
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="robot-runtime", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop.set()
        self._inbox.put(None)
        self._thread.join(timeout_s)

    def wake(self) -> None:
        """Have the loop look at the clock and the runtime again (after an e-stop handled
        on another thread, or a clock change)."""
        self._inbox.put((lambda rt: None, concurrent.futures.Future()))

    def call(self, fn: Callable[[RobotRuntime], T]) -> concurrent.futures.Future[T]:
        """Run ``fn(runtime)`` on the control thread before the next tick."""
        future: concurrent.futures.Future[T] = concurrent.futures.Future()
        self._inbox.put((fn, future))
        return future

    def _run(self) -> None:
        rt, clock = self.runtime, self.runtime.clock
        rt.align_ticks()
        next_frame_s = clock.link_s()
        try:
            while not self._stop.is_set():
                tick_in = clock.wall_delay_s(rt.next_tick_s)
                frame_in = max(0.0, next_frame_s - clock.link_s())
                timeout = frame_in if tick_in is None else min(tick_in, frame_in)
                try:
                    item = (
                        self._inbox.get(timeout=timeout)
                        if timeout > 0
                        else self._inbox.get_nowait()
                    )
                except queue.Empty:
                    item = None
                if item is not None:
                    self._execute(*item)
                    continue
                rt.tick_if_due()
                now = clock.link_s()
                if now >= next_frame_s:
                    rt.hub.publish_live(rt.telemetry().model_dump_json())
                    next_frame_s = max(next_frame_s + 1.0 / rt.telemetry_hz, now)
        except BaseException as exc:  # the loop must never die silently
            self._on_error(exc)
            raise

    def _execute(
        self, fn: Callable[[RobotRuntime], T], future: concurrent.futures.Future[T]
    ) -> None:
        if not future.set_running_or_notify_cancel():
            return
        try:
            future.set_result(fn(self.runtime))
        except Exception as exc:
            future.set_exception(exc)
