"""UDP sensor inputs: acoustic AOA batches (JSON), VHF datagrams (JSON), NMEA 0183 sentences.

One datagram is one input (NMEA: one or more sentences). Every bad datagram
is counted and persisted with its reason; nothing here can raise into the loop.
"""

from __future__ import annotations

import asyncio
import logging
import socket
from collections.abc import Callable
from typing import Any

from rendezvous.adapters.ingest_parse import Rejected, parse_acoustic, parse_vhf
from rendezvous.adapters.nmea import NmeaAssembler, NmeaError

log = logging.getLogger(__name__)
UDP_RCVBUF = 8 * 1024 * 1024  # bytes


class _Protocol(asyncio.DatagramProtocol):
    def __init__(self, handle: Callable[[bytes], None]) -> None:
        self.handle = handle

    def datagram_received(self, data: bytes, addr: tuple[str, int]) -> None:
        try:
            self.handle(data)
        except Exception:
            log.exception("UDP handler failed")

    def error_received(self, exc: Exception) -> None:
        log.warning("UDP socket error: %s", exc)


def json_handler(runtime: Any, source: str, parse: Callable[[Any], Any]) -> Callable[[bytes], None]:
    def handle(data: bytes) -> None:
        try:
            model = runtime.admit(source, parse, data)
        except Rejected:
            return
        runtime.ingest_nowait(model)
        runtime.input_health.accept(source)

    return handle


def nmea_handler(runtime: Any, assembler: NmeaAssembler) -> Callable[[bytes], None]:
    def handle(data: bytes) -> None:
        text = data.decode("ascii", "replace")
        lines = [s.strip() for s in text.splitlines() if s.strip()]
        if not lines:
            runtime.reject("udp_nmea", "empty datagram", data[:200])
        for line in lines:
            try:
                fix = assembler.feed(line, runtime.clock.now())
            except NmeaError as err:
                runtime.reject("udp_nmea", str(err), line[:200])
                continue
            runtime.input_health.accept("udp_nmea")
            if fix is not None:
                runtime.ingest_nowait(fix)

    return handle


async def open_inputs(runtime: Any, assembler: NmeaAssembler) -> list[asyncio.DatagramTransport]:
    """Bind the configured UDP inputs (port 0 = off); returns the transports to close."""
    cfg = runtime.settings.server
    loop = asyncio.get_running_loop()
    specs = [
        (cfg.acoustic_udp_port, json_handler(runtime, "udp_acoustic", parse_acoustic)),
        (cfg.vhf_udp_port, json_handler(runtime, "udp_vhf", parse_vhf)),
        (cfg.nmea_udp_port, nmea_handler(runtime, assembler)),
    ]
    transports = []
    for port, handler in specs:
        if port:
            sock = _bind(cfg.udp_host, port)
            tr, _ = await loop.create_datagram_endpoint(_factory(handler), sock=sock)
            transports.append(tr)
    return transports


def _factory(handler: Callable[[bytes], None]) -> Callable[[], _Protocol]:
    return lambda: _Protocol(handler)


def _bind(host: str, port: int) -> socket.socket:
    """A UDP socket with a large receive buffer, so bursts are queued rather than dropped by the kernel."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_DGRAM)
    for opt in (getattr(socket, "SO_RCVBUFFORCE", None), socket.SO_RCVBUF):
        if opt is None:
            continue
        try:
            sock.setsockopt(socket.SOL_SOCKET, opt, UDP_RCVBUF)
            break
        except OSError:
            continue
    sock.bind((host, port))
    sock.setblocking(False)
    return sock
