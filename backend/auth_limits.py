"""Throttles of the sign-in and of the e-stop without one, kept in the process's memory.

:class:`FailureThrottle` slows password guessing: after ``free`` failures in a row of one
key (an account name, a source address) each further attempt must wait
``base_s · 2^(n − free)`` seconds, at most ``cap_s``; a success, or ``cap_s`` without a
failure, clears the key. The cap bounds how long someone who types another person's name
wrongly can lock them out.
:class:`WindowLimiter` allows at most ``limit`` events per key in any ``window_s``.
:class:`WindowLimiter` forgets on restart (a restart takes longer than its minute);
the sign-in throttles are rebuilt from the audit's sign-in rows when the backend starts
(:meth:`backend.accounts.Accounts.restore_throttles`), so a restart does not forgive a
password guesser.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Hashable
from dataclasses import dataclass

__all__ = ["FailureThrottle", "WindowLimiter"]

_MAX_KEYS = 10_000
"""Past this many keys the stale ones are dropped, so a flood of names cannot grow memory."""


@dataclass
class _Failures:
    count: int
    last: float


class FailureThrottle:
    def __init__(
        self,
        *,
        free: int,
        base_s: float,
        cap_s: float,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if free < 0 or base_s <= 0 or cap_s < base_s:
            raise ValueError(f"need free ≥ 0 and 0 < base_s ≤ cap_s, got {free}, {base_s}, {cap_s}")
        self.free, self.base_s, self.cap_s = free, base_s, cap_s
        self._clock = clock
        self._keys: dict[Hashable, _Failures] = {}

    def wait_s(self, key: Hashable) -> float:
        """Seconds until ``key`` may try again; 0 if it may now."""
        failures = self._live(key, self._clock())
        if failures is None or failures.count < self.free:
            return 0.0
        delay = min(self.cap_s, self.base_s * 2 ** (failures.count - self.free))
        return max(0.0, failures.last + delay - self._clock())

    def _live(self, key: Hashable, now: float) -> _Failures | None:
        failures = self._keys.get(key)
        if failures is not None and now - failures.last >= self.cap_s:
            del self._keys[key]  # quiet for as long as the longest wait: forgiven
            return None
        return failures

    def failed(self, key: Hashable, *, at: float | None = None) -> None:
        """Count a failure of ``key``, now or ``at`` (on this throttle's clock: replaying a
        recorded one, oldest first)."""
        now = self._clock() if at is None else at
        if len(self._keys) >= _MAX_KEYS:
            self._keys = {k: f for k, f in self._keys.items() if now - f.last < self.cap_s}
        failures = self._live(key, now) or self._keys.setdefault(key, _Failures(0, now))
        failures.count += 1
        failures.last = now

    def succeeded(self, key: Hashable) -> None:
        self._keys.pop(key, None)


class WindowLimiter:
    def __init__(
        self, *, limit: int, window_s: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        if limit < 1 or window_s <= 0:
            raise ValueError(f"need limit ≥ 1 and window_s > 0, got {limit}, {window_s}")
        self.limit, self.window_s = limit, window_s
        self._clock = clock
        self._events: dict[Hashable, deque[float]] = {}

    def allow(self, key: Hashable) -> float:
        """0 and count the event if ``key`` is under its limit; else seconds until it is."""
        now = self._clock()
        if len(self._events) >= _MAX_KEYS:
            self._events = {
                k: q for k, q in self._events.items() if q and now - q[-1] < self.window_s
            }
        events = self._events.setdefault(key, deque())
        while events and now - events[0] >= self.window_s:
            events.popleft()
        if len(events) >= self.limit:
            return events[0] + self.window_s - now
        events.append(now)
        return 0.0
