"""A TCP proxy that cuts, stalls and slows the link between the console and a robot.

    with TcpFaultProxy(robot.port) as proxy:      # the console talks to proxy.url
        proxy.cut()                               # every connection reset at once
        proxy.stall(2.0)                          # nothing forwarded for 2 s, then all of it
    with proxy.stalled(): ...                 # the same, for as long as the block runs
        proxy.slow(0.05, for_s=3.0)               # every chunk 50 ms late for 3 s
        proxy.refuse(True)                        # new connections closed at once (down)

Bytes pass unchanged, both ways, for HTTP and the WebSocket alike: what the two real
processes see is a network misbehaving, not a different peer. Test-only.
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
import threading
import time
from collections.abc import Iterator
from typing import Self

__all__ = ["TcpFaultProxy"]


class TcpFaultProxy:
    """Listens on a free port of 127.0.0.1 and forwards to ``target_port``, in a thread."""

    def __init__(self, target_port: int) -> None:
        self.target_port = target_port
        self.port = 0
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True)
        self._writers: set[asyncio.StreamWriter] = set()
        self._open = asyncio.Event()
        self._delay_s = 0.0
        self._delay_until = 0.0
        self.connections = 0
        self.cuts = 0
        self.refusing = False

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def open_sockets(self) -> int:
        """Sockets of the proxy still open, two per connection: 0 once both peers closed
        every connection (a console that let go of the robot)."""
        return len(self._writers)

    def __enter__(self) -> Self:
        self._thread.start()
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        self.port = sock.getsockname()[1]
        self._call(self._serve(sock))
        return self

    def __exit__(self, *exc: object) -> None:
        self.cut()
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=5)

    def _call(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout=10)

    async def _serve(self, sock: socket.socket) -> None:
        self._open.set()
        self._server = await asyncio.start_server(self._accept, sock=sock)

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        if self.refusing:
            writer.transport.abort()
            return
        try:
            up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self.target_port)
        except OSError:
            writer.close()
            return
        self.connections += 1
        self._writers |= {writer, up_writer}
        await asyncio.gather(self._pipe(reader, up_writer), self._pipe(up_reader, writer))

    async def _pipe(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            while chunk := await reader.read(65536):
                await self._open.wait()
                if time.monotonic() < self._delay_until:
                    await asyncio.sleep(self._delay_s)
                writer.write(chunk)
                await writer.drain()
        except (ConnectionError, OSError):
            pass
        finally:
            self._writers.discard(writer)
            with contextlib.suppress(Exception):
                writer.close()

    def cut(self) -> None:
        """Reset every open connection, as a cable pulled out would end them."""

        async def reset() -> None:
            for writer in list(self._writers):
                with contextlib.suppress(Exception):
                    sock = writer.get_extra_info("socket")
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\1\0\0\0\0\0\0\0")
                    writer.transport.abort()
            self._writers.clear()

        self.cuts += 1
        self._call(reset())

    def refuse(self, refusing: bool) -> None:
        """While ``refusing``, every new connection is reset as it opens: the peer is down
        (cut the open ones too for that)."""
        self.refusing = refusing

    def stall(self, seconds: float) -> None:
        """Forward nothing for ``seconds`` (connections stay open), then go on."""
        with self.stalled():
            time.sleep(seconds)

    @contextlib.contextmanager
    def stalled(self) -> Iterator[None]:
        """Forward nothing while the block runs (connections stay open, new ones are
        accepted and held too), then everything held, in order."""
        self._loop.call_soon_threadsafe(self._open.clear)
        try:
            yield
        finally:
            self._loop.call_soon_threadsafe(self._open.set)

    def slow(self, delay_s: float, for_s: float) -> None:
        """Hold every chunk ``delay_s`` for the next ``for_s`` seconds."""
        self._delay_s, self._delay_until = delay_s, time.monotonic() + for_s
