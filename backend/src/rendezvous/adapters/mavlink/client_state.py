"""What the ground station knows about the vehicle, decoded from its MAVLink messages.

Units: degrees WGS84, metres (altitude above home unless named `_amsl`), m/s, compass degrees,
seconds (UTC epoch from the client's clock).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from rendezvous.adapters.mavlink import modes

LANDED = {0: "unknown", 1: "on_ground", 2: "in_air", 3: "taking_off", 4: "landing"}
Autopilot = Literal["ardupilot", "px4", "generic"]


@dataclass
class VehicleView:
    """The latest decoded state of one vehicle."""

    autopilot: Autopilot | None = None
    autopilot_id: int | None = None
    mav_type: int | None = None
    mode: str | None = None
    custom_mode: int | None = None
    armed: bool | None = None
    landed: str | None = None
    lat: float | None = None
    lon: float | None = None
    alt_m: float | None = None
    alt_amsl: float | None = None
    heading_deg: float | None = None
    groundspeed_mps: float | None = None
    climb_mps: float | None = None
    battery_pct: float | None = None
    battery_v: float | None = None
    remaining_flight_s: float | None = None
    home_lat: float | None = None
    home_lon: float | None = None
    home_alt_amsl: float | None = None
    last_heartbeat_t: float | None = None
    last_position_t: float | None = None
    statustexts: list[tuple[float, int, str]] = field(default_factory=list)

    @property
    def airborne(self) -> bool:
        return self.landed in ("in_air", "taking_off", "landing") or (
            self.alt_m is not None and self.alt_m > 1.0 and bool(self.armed)
        )

    def home_alt(self) -> float | None:
        """Home altitude AMSL: HOME_POSITION, else derived from GLOBAL_POSITION_INT (alt - relative_alt)."""
        if self.home_alt_amsl is not None:
            return self.home_alt_amsl
        if self.alt_amsl is not None and self.alt_m is not None:
            return self.alt_amsl - self.alt_m
        return None


def autopilot_kind(autopilot_id: int) -> Autopilot:
    if autopilot_id == modes.AUTOPILOT_ARDUPILOT:
        return "ardupilot"
    if autopilot_id == modes.AUTOPILOT_PX4:
        return "px4"
    return "generic"


def _valid(value: float, lo: float, hi: float) -> float | None:
    return value if math.isfinite(value) and lo <= value <= hi else None


def apply(view: VehicleView, msg: Any, now: float) -> str | None:
    """Update `view` from one vehicle message; returns the new mode name when the mode changed."""
    mtype = msg.get_type()
    changed: str | None = None
    if mtype == "HEARTBEAT":
        view.autopilot_id = int(msg.autopilot)
        view.autopilot = autopilot_kind(view.autopilot_id)
        view.mav_type = int(msg.type)
        view.armed = bool(msg.base_mode & modes.MODE_FLAG_ARMED)
        name = modes.mode_name(view.autopilot_id, int(msg.custom_mode))
        if name != view.mode:
            changed = name
        view.mode, view.custom_mode = name, int(msg.custom_mode)
        view.last_heartbeat_t = now
    elif mtype == "GLOBAL_POSITION_INT":
        view.lat, view.lon = msg.lat / 1e7, msg.lon / 1e7
        view.alt_m, view.alt_amsl = msg.relative_alt / 1000.0, msg.alt / 1000.0
        view.groundspeed_mps = math.hypot(msg.vx, msg.vy) / 100.0
        view.climb_mps = -msg.vz / 100.0
        view.heading_deg = (msg.hdg / 100.0) % 360.0 if msg.hdg != 65535 else None
        view.last_position_t = now
    elif mtype == "BATTERY_STATUS":
        if msg.battery_remaining >= 0:
            view.battery_pct = float(msg.battery_remaining)
        cells = [c for c in msg.voltages if c != 65535]
        if cells:
            view.battery_v = sum(cells) / 1000.0
        remaining = getattr(msg, "time_remaining", 0)
        view.remaining_flight_s = float(remaining) if remaining > 0 else view.remaining_flight_s
    elif mtype == "SYS_STATUS":
        if msg.battery_remaining >= 0 and view.battery_pct is None:
            view.battery_pct = float(msg.battery_remaining)
        if msg.voltage_battery not in (0, 65535) and view.battery_v is None:
            view.battery_v = msg.voltage_battery / 1000.0
    elif mtype == "EXTENDED_SYS_STATE":
        view.landed = LANDED.get(int(msg.landed_state), "unknown")
    elif mtype == "HOME_POSITION":
        view.home_lat, view.home_lon = msg.latitude / 1e7, msg.longitude / 1e7
        view.home_alt_amsl = msg.altitude / 1000.0
    elif mtype == "STATUSTEXT":
        text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
        view.statustexts.append((now, int(msg.severity), text.rstrip("\x00")))
        del view.statustexts[:-50]
    return changed


def telemetry_fields(view: VehicleView) -> dict[str, Any]:
    """The `UavTelemetry` fields of a view, with out-of-range values dropped rather than raised."""
    return {
        "lat": _valid(view.lat, -90, 90) if view.lat is not None else None,
        "lon": _valid(view.lon, -180, 180) if view.lon is not None else None,
        "alt_m": _valid(view.alt_m, -500, 10_000) if view.alt_m is not None else None,
        "alt_frame": "relative_home",
        "heading_deg": view.heading_deg % 360.0 if view.heading_deg is not None else None,
        "groundspeed_mps": _valid(view.groundspeed_mps, 0, 100) if view.groundspeed_mps is not None else None,
        "battery_pct": _valid(view.battery_pct, 0, 100) if view.battery_pct is not None else None,
        "battery_v": _valid(view.battery_v, 0, 100) if view.battery_v is not None else None,
        "remaining_flight_s": view.remaining_flight_s,
        "mode": view.mode[:32] if view.mode else None,
        "armed": view.armed,
        "landed": view.landed if view.landed in LANDED.values() else None,
    }
