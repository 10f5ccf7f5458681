"""A PostgreSQL server of the test's own, to stop, crash and restart without touching the
shared one at 127.0.0.1:5432.

    with PrivatePostgres() as pg:              # initdb + pg_ctl start on a free port
        url = pg.url                           # postgresql+psycopg://postgres@127.0.0.1:PORT/postgres
        pg.restart("fast")                     # pg_ctl restart -m fast
        pg.restart("immediate", down_s=1.0)    # a crash: no shutdown checkpoint, WAL replayed
    # stopped (-m immediate) and its directory removed, also when the test failed

The binaries are found in ``GUARDRAIL_TEST_PG_BINDIR``, else beside an ``initdb`` on PATH,
else in the newest ``/usr/lib/postgresql/<version>/bin`` (Debian's packages put them there,
off PATH). ``initdb`` refuses to run as root, and CI runs the tests as root: then every
server command runs as the ``postgres`` OS user (which Debian's packages create) through
``runuser``, in a directory under the system's temporary directory that user owns (a
pytest ``tmp_path`` is root's, mode 700). The server listens on 127.0.0.1 only, on a free
port, with a socket directory of its own, and trusts every local connection; its cluster
is initialised with the C locale, which every machine has (a CI container's ``LANG``
may name one that is not generated).
"""

from __future__ import annotations

import os
import pwd
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Literal, Self

import pytest

from tests.utils.backend_process import free_port

__all__ = ["PrivatePostgres", "postgres_bindir"]

_OS_USER = "postgres"
_GLOB = "/usr/lib/postgresql/*/bin"


def postgres_bindir() -> Path:
    """Where ``initdb`` and ``pg_ctl`` are (see the module's docstring); fails the test if
    nowhere: CI installs PostgreSQL, and a skip would hide a broken setup."""
    chosen = os.environ.get("GUARDRAIL_TEST_PG_BINDIR")
    if chosen:
        return Path(chosen)
    on_path = shutil.which("initdb")
    if on_path:
        return Path(on_path).resolve().parent
    found = [p for p in Path("/").glob(_GLOB.lstrip("/")) if (p / "initdb").exists()]
    if not found:
        pytest.fail(f"no initdb on PATH nor in {_GLOB}: install PostgreSQL's server package")

    def version(path: Path) -> tuple[int, ...]:
        return tuple(int(n) for n in re.findall(r"\d+", path.parent.name)) or (0,)

    return max(found, key=version)


class PrivatePostgres:
    def __init__(self, *, startup_timeout_s: float = 60.0) -> None:
        self.bindir = postgres_bindir()
        self.port = free_port()
        self.startup_timeout_s = startup_timeout_s
        self.as_postgres = os.geteuid() == 0
        self.root: Path | None = None
        self.url = f"postgresql+psycopg://postgres@127.0.0.1:{self.port}/postgres"
        self.restarts = 0

    # -- where it is ----------------------------------------------------------------------

    @property
    def data_dir(self) -> Path:
        assert self.root is not None, "not set up"
        return self.root / "data"

    @property
    def socket_dir(self) -> Path:
        assert self.root is not None, "not set up"
        return self.root / "socket"

    @property
    def log_path(self) -> Path:
        assert self.root is not None, "not set up"
        return self.root / "server.log"

    def log(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except (AssertionError, OSError):
            return ""

    # -- life cycle -----------------------------------------------------------------------

    def start(self) -> Self:
        """initdb on the first start, then ``pg_ctl start`` and wait until it takes
        connections."""
        if self.root is None:
            self._init()
        self._pg_ctl("start", "-l", str(self.log_path), "-o", self._server_options())
        return self

    def stop(self, mode: Literal["smart", "fast", "immediate"] = "fast") -> None:
        """``pg_ctl stop -m mode``; ``immediate`` is a crash (the next start replays WAL)."""
        self._pg_ctl("stop", "-m", mode)

    def restart(self, mode: Literal["fast", "immediate"] = "fast", *, down_s: float = 0.0) -> None:
        """Stop with ``mode``, stay down ``down_s`` (connections refused), start again."""
        self.stop(mode)
        time.sleep(down_s)
        self.start()
        self.restarts += 1

    def running(self) -> bool:
        if self.root is None or not self.data_dir.exists():
            return False
        return self._run([str(self.bindir / "pg_ctl"), "status", "-D", str(self.data_dir)],
                         check=False).returncode == 0  # fmt: skip

    def close(self) -> None:
        """Stop the server if it runs (as a crash: nothing of it is kept) and remove its
        directory. Safe to call more than once, and after a failed start."""
        root, self.root = self.root, None
        if root is None:
            return
        try:
            if (root / "data" / "postmaster.pid").exists():
                self._run([str(self.bindir / "pg_ctl"), "stop", "-D", str(root / "data"),
                           "-m", "immediate", "-w", "-t", "30"], check=False)  # fmt: skip
        finally:
            shutil.rmtree(root, ignore_errors=True)

    def __enter__(self) -> Self:
        try:
            return self.start()
        except BaseException:
            self.close()
            raise

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- how --------------------------------------------------------------------------------

    def _init(self) -> None:
        self.root = Path(tempfile.mkdtemp(prefix="guardrail-private-pg-"))
        self.socket_dir.mkdir()
        if self.as_postgres:
            try:
                user = pwd.getpwnam(_OS_USER)
            except KeyError:
                self.close()
                pytest.fail(f"running as root and there is no {_OS_USER!r} OS user for initdb")
            for path in (self.root, self.socket_dir):
                os.chown(path, user.pw_uid, user.pw_gid)
        options = ["--username=postgres", "--auth=trust", "--encoding=UTF8", "--locale=C"]
        self._run([str(self.bindir / "initdb"), "-D", str(self.data_dir), *options,
                   "--no-instructions"])  # fmt: skip

    def _server_options(self) -> str:
        return (
            f"-c port={self.port} -c listen_addresses=127.0.0.1 "
            f"-c unix_socket_directories={self.socket_dir}"
        )

    def _pg_ctl(self, action: str, *options: str) -> None:
        argv = [str(self.bindir / "pg_ctl"), action, "-D", str(self.data_dir), "-w"]
        argv += ["-t", str(int(self.startup_timeout_s)), *options]
        result = self._run(argv, check=False)
        if result.returncode != 0:
            raise RuntimeError(
                f"pg_ctl {action} failed ({result.returncode}): {result.stdout}{result.stderr}\n"
                f"server log:\n{self.log()[-3000:]}"
            )

    def _run(self, argv: list[str], *, check: bool = True) -> subprocess.CompletedProcess[str]:
        if self.as_postgres:
            argv = ["runuser", "-u", _OS_USER, "--", *argv]
        result = subprocess.run(
            argv, capture_output=True, text=True, timeout=self.startup_timeout_s + 30, cwd="/"
        )
        if check and result.returncode != 0:
            raise RuntimeError(f"{argv} failed ({result.returncode}): {result.stderr[-3000:]}")
        return result
