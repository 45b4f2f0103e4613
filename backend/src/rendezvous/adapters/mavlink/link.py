"""Opening a pymavlink connection that speaks MAVLink 2 with the ardupilotmega dialect.

pymavlink picks MAVLink 1 or 2 from a process-wide environment variable read at
import time; we do not rely on it. Every connection opened here gets its own
MAVLink 2 encoder/decoder (ardupilotmega, a superset of common), whatever the
rest of the process imported first.
"""

from __future__ import annotations

import struct
import threading
import time
from pathlib import Path
from typing import Any, BinaryIO

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from rendezvous.errors import InputError

URL_PREFIXES = ("udpin:", "udpout:", "udp:", "udpbcast:", "tcp:", "tcpin:")


def check_url(url: str) -> str:
    """Validate a pymavlink URL (udpin:/udpout:/tcp:HOST:PORT or a serial device path[,baud])."""
    if url.startswith(URL_PREFIXES):
        hostport = url.split(":", 1)[1]
        host, sep, port = hostport.rpartition(":")
        if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise InputError(f"bad MAVLink URL {url!r}: expected PREFIX:HOST:PORT")
        return url
    if url.startswith("/dev/") or url.upper().startswith("COM"):
        return url
    raise InputError(f"bad MAVLink URL {url!r}: use udpin:, udpout:, tcp: or a serial device")


def open_link(url: str, sysid: int, compid: int) -> Any:
    """Open `url` as a pymavlink mavfile whose encoder is MAVLink 2 with our ids."""
    check_url(url)
    device, baud = url, 57600
    if not url.startswith(URL_PREFIXES) and "," in url:
        device, baud_text = url.split(",", 1)
        baud = int(baud_text)
    conn = mavutil.mavlink_connection(
        device, baud=baud, source_system=sysid, source_component=compid, autoreconnect=True
    )
    conn.mav = mavlink2.MAVLink(conn, srcSystem=sysid, srcComponent=compid)
    conn.mav.robust_parsing = True
    conn.WIRE_PROTOCOL_VERSION = "2.0"
    conn.first_byte = False
    return conn


def encoder(sysid: int, compid: int) -> Any:
    """A MAVLink 2 encoder not bound to any file (for tests and packing)."""
    return mavlink2.MAVLink(None, srcSystem=sysid, srcComponent=compid)


class TlogWriter:
    """Append-only .tlog: each record is a big-endian uint64 UTC microsecond stamp then the raw packet.

    This is the layout MAVProxy and QGroundControl write and `mavutil.mavlink_connection(path)` replays.
    """

    def __init__(self, path: str | Path, clock: Any = time.time) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: BinaryIO | None = open(self.path, "ab")
        self._clock = clock
        self._lock = threading.Lock()

    def write(self, packet: bytes) -> None:
        """Record one raw MAVLink packet (either direction)."""
        with self._lock:
            if self._file is None:
                return
            self._file.write(struct.pack(">Q", int(self._clock() * 1e6)) + bytes(packet))

    def close(self) -> None:
        with self._lock:
            if self._file is not None:
                self._file.close()
                self._file = None
