"""Hold an SQLite archive's write lock from another OS process, as a careless tool would.

    with SqliteWriteLock(path, mode="EXCLUSIVE") as lock:   # returns once the lock is held
        time.sleep(8)                                        # the backend's writers wait
    # released: the holder rolled back and exited

The holder is ``python -c`` with its own ``sqlite3`` connection: ``BEGIN IMMEDIATE`` or
``BEGIN EXCLUSIVE`` (in WAL mode both keep every other writer out, readers still read). It
waits up to ``acquire_timeout_s`` for the lock itself (the backend may be mid-transaction),
says ``locked`` on its stdout, and holds until told to let go on stdin, or until it is
killed: either way the open transaction is rolled back and nothing of it is written.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Literal, Self

__all__ = ["SqliteWriteLock"]

_HOLDER = """
import sqlite3, sys
conn = sqlite3.connect(sys.argv[1], timeout=float(sys.argv[3]), isolation_level=None)
conn.execute("BEGIN " + sys.argv[2])
conn.execute("CREATE TABLE IF NOT EXISTS fault_lock_probe (x INTEGER)")  # a write, rolled back
print("locked", flush=True)
sys.stdin.readline()
conn.execute("ROLLBACK")
conn.close()
print("released", flush=True)
"""


class SqliteWriteLock:
    def __init__(
        self,
        path: Path | str,
        *,
        mode: Literal["IMMEDIATE", "EXCLUSIVE"] = "IMMEDIATE",
        acquire_timeout_s: float = 30.0,
    ) -> None:
        self.path = Path(path)
        self.mode = mode
        self.acquire_timeout_s = acquire_timeout_s
        self._proc: subprocess.Popen[str] | None = None

    def acquire(self) -> Self:
        self._proc = subprocess.Popen(
            [sys.executable, "-c", _HOLDER, str(self.path), self.mode, str(self.acquire_timeout_s)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self._proc.stdout is not None
        line = self._proc.stdout.readline().strip()
        if line != "locked":
            self._proc.kill()
            _, err = self._proc.communicate(timeout=10)
            raise RuntimeError(f"could not take the write lock of {self.path}: {err[-2000:]}")
        return self

    def release(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            proc.communicate("\n", timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()  # SQLite rolls a dead connection's transaction back
            proc.wait(10)

    def __enter__(self) -> Self:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
