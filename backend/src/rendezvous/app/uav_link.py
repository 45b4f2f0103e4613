"""The server's UAV link: the MAVLink bridge wired to the event log, and home kept on the moving boat.

Telemetry and every command send/ack become events (through `runtime.ingest_nowait`);
a pilot's mode change on the RC becomes an `autonomy_suspended` operator action, which
makes the check point refuse autonomous commands until an operator resumes. The
vehicle's home (where RTL goes) follows the boat's fixes: set_home is sent when the
boat has moved `min_move_m` or every `max_age_s`, from its own thread (never the
dispatcher's), and is not a flight command, so it does not pass the check point.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from rendezvous.adapters.mavlink.bridge import MavlinkBridge
from rendezvous.app.poller import EventTimePoller
from rendezvous.contracts.events import OperatorAction
from rendezvous.core.geo import lon_delta_deg


def open_bridge(runtime: Any) -> MavlinkBridge | None:
    """A bridge to settings.mavlink.url (None when no URL is configured)."""
    cfg = runtime.settings.mavlink
    if not cfg.url:
        return None
    tlog_dir = Path(runtime.settings.server.data_dir) / "tlogs"
    tlog_dir.mkdir(parents=True, exist_ok=True)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in runtime.encounter)

    def suspended(info: dict[str, Any]) -> None:
        runtime.ingest_nowait(
            OperatorAction(t=runtime.clock.now(), role="system", action="autonomy_suspended", detail=_plain(info))
        )

    return MavlinkBridge(
        cfg.url,
        runtime.ingest_nowait,
        forward=cfg.forward,
        tlog_path=tlog_dir / f"{safe}.tlog",
        clock=runtime.clock.now,
        on_pilot_override=suspended,
        heartbeat_timeout_s=cfg.heartbeat_timeout_s,
    )


def _plain(info: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in info.items() if isinstance(v, (str, int, float)) or v is None}


class HomeFollower(EventTimePoller):
    """Keeps the vehicle's home on the boat (see module docstring). It looks every 2 s of event time: a replay at 20x
    moves the boat 20 times farther per wall second, and a home updated every 2 wall seconds left the deck 100 m
    behind it (the vehicle looked down at sea)."""

    every_s = 2.0
    name = "home-follower"

    def __init__(self, runtime: Any, bridge: MavlinkBridge, min_move_m: float = 10.0, max_age_s: float = 30.0) -> None:
        super().__init__(runtime)
        self.bridge = bridge
        self.min_move_m, self.max_age_s = min_move_m, max_age_s
        self._last: tuple[float, float, float] | None = None

    def due(self, lat: float, lon: float, now: float) -> bool:
        if self._last is None:
            return True
        la, lo, t = self._last
        moved = math.hypot((lat - la) * 111_320.0, lon_delta_deg(lon, lo) * 111_320.0 * math.cos(math.radians(lat)))
        return moved >= self.min_move_m or now - t >= self.max_age_s

    def step(self) -> None:
        boat = self.runtime.view.boat
        if not boat or self.bridge.state().get("link") != "ok":
            return
        now = self.runtime.clock.now()
        if self.due(boat["lat"], boat["lon"], now):
            try:
                res = self.bridge.execute("set_home", {"lat": boat["lat"], "lon": boat["lon"]}, origin="autonomy")
            except Exception:  # noqa: BLE001 - a bad fix or link trouble: try again next time
                return
            if getattr(res, "ok", False):
                self._last = (boat["lat"], boat["lon"], now)
