"""The pure part of the single check point every UAV command passes.

`check(kind, target, uav, boat, limits)` says whether a command may go to the UAV, and why not.
Frames and units: WGS84 degrees in, local ENU metres about the boat inside (flat earth: fine over the
few km a multirotor flies), altitudes metres above home (the boat deck), speeds m/s, times seconds.

Energy rule for go-to and orbit: flying out to the target (climb or descend to the target altitude,
then cruise), dwelling there, climbing to the return altitude, chasing the moving boat and descending
onto it must leave at least `reserve_s` of flight. The chase assumes pure pursuit (the UAV always
heads for the boat's latest position, as RTL to a home that follows the boat does), which is never
quicker than an intercept course, so the estimate is conservative for either guidance law. The boat is
assumed to keep its current velocity. rtl, land and stop are always allowed: they only ever shorten
a flight. A takeoff needs the UAV on the deck: grounded more than `deck_m` from the boat it came down
at sea (a battery failsafe landing in place, say), and nothing may launch it from there.

`must_return(uav, mode, boat, limits, lead_s)` is the same energy rule applied to doing nothing: the moment
(`lead_s` early) at which the way home from where the UAV is, plus the reserve, takes all the flight left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from rendezvous.core.geo import lon_delta_deg

EARTH_R = 6378137.0
Kind = Literal["takeoff", "goto", "orbit", "rtl", "land", "stop"]
ALWAYS_ALLOWED = ("rtl", "land", "stop")


@dataclass(frozen=True)
class Target:
    """Where a command sends the UAV: degrees, metres above home; orbit radius and dwell time if any."""

    lat: float | None = None
    lon: float | None = None
    alt_m: float | None = None
    radius_m: float = 0.0
    dwell_s: float = 0.0


@dataclass(frozen=True)
class UavState:
    """The UAV as the check point sees it. remaining_flight_s: seconds to an empty battery."""

    lat: float | None
    lon: float | None
    alt_m: float
    battery_pct: float | None
    remaining_flight_s: float | None
    link_ok: bool
    airborne: bool


@dataclass(frozen=True)
class BoatState:
    """Boat position (degrees) and velocity (m/s east, north)."""

    lat: float
    lon: float
    vel_east_mps: float = 0.0
    vel_north_mps: float = 0.0


@dataclass(frozen=True)
class OperatingArea:
    """A circle (centre + radius, metres) or a polygon of (lat, lon) vertices; either may be used, both must hold."""

    centre_lat: float | None = None
    centre_lon: float | None = None
    radius_m: float | None = None
    polygon: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True)
class Limits:
    """Safety limits. reserve_s: flight time that must be left on landing back on the boat."""

    reserve_s: float = 120.0
    cruise_mps: float = 10.0
    climb_mps: float = 2.5
    descent_mps: float = 1.5
    return_alt_m: float = 15.0
    max_alt_m: float = 120.0
    min_alt_m: float = 2.0
    min_flight_s: float = 60.0
    deck_m: float = 100.0
    area: OperatingArea = field(default_factory=OperatingArea)


@dataclass(frozen=True)
class Verdict:
    """allowed, the reason (always set), and the time budget behind it (seconds) when one was computed."""

    allowed: bool
    reason: str
    needed_s: float | None = None
    available_s: float | None = None


def to_enu(lat: float, lon: float, lat0: float, lon0: float) -> tuple[float, float]:
    """(east, north) metres of (lat, lon) from (lat0, lon0), flat earth (the short way across the antimeridian)."""
    north = math.radians(lat - lat0) * EARTH_R
    east = math.radians(lon_delta_deg(lon, lon0)) * EARTH_R * math.cos(math.radians(lat0))
    return east, north


def pursuit_time_s(
    pursuer: tuple[float, float], boat: tuple[float, float], boat_vel: tuple[float, float], speed_mps: float
) -> float:
    """Time for a pure-pursuit chaser at speed_mps to reach a boat moving at constant velocity (inf if never).

    Classic result: T = r0 (s + u cos a) / (s^2 - u^2), a the angle between the boat's velocity and the
    line from chaser to boat, u the boat's speed, s the chaser's.
    """
    rx, ry = boat[0] - pursuer[0], boat[1] - pursuer[1]
    r0 = math.hypot(rx, ry)
    u = math.hypot(*boat_vel)
    if r0 < 1e-9:
        return 0.0
    if speed_mps <= u:
        return math.inf
    cos_a = (boat_vel[0] * rx + boat_vel[1] * ry) / (u * r0) if u > 1e-12 else 0.0
    return r0 * (speed_mps + u * cos_a) / (speed_mps**2 - u**2)


def _vertical_s(from_m: float, to_m: float, limits: Limits) -> float:
    rate = limits.climb_mps if to_m > from_m else limits.descent_mps
    return abs(to_m - from_m) / rate


def mission_time_s(target: Target, uav: UavState, boat: BoatState, limits: Limits) -> float:
    """Seconds to fly out to target, dwell, and come back onto the moving boat (see module docstring)."""
    assert uav.lat is not None and uav.lon is not None and target.lat is not None and target.lon is not None
    alt = target.alt_m if target.alt_m is not None else uav.alt_m
    p0 = to_enu(uav.lat, uav.lon, boat.lat, boat.lon)
    tgt = to_enu(target.lat, target.lon, boat.lat, boat.lon)
    t_out = _vertical_s(uav.alt_m, alt, limits) + math.hypot(tgt[0] - p0[0], tgt[1] - p0[1]) / limits.cruise_mps
    t_dwell = target.dwell_s
    ret_alt = max(alt, limits.return_alt_m)
    t_climb = _vertical_s(alt, ret_alt, limits)
    t_depart = t_out + t_dwell + t_climb
    vel = (boat.vel_east_mps, boat.vel_north_mps)
    boat_then = (vel[0] * t_depart, vel[1] * t_depart)
    t_back = pursuit_time_s(tgt, boat_then, vel, limits.cruise_mps)
    if target.radius_m > 0:
        # the orbit may end anywhere on its circle; pursuit time grows by at most radius / (s - u) from the centre
        t_back += target.radius_m / max(limits.cruise_mps - math.hypot(*vel), 1e-9)
    return t_depart + t_back + ret_alt / limits.descent_mps


def inside_area(lat: float, lon: float, radius_m: float, area: OperatingArea) -> str | None:
    """None if a circle of radius_m about (lat, lon) lies in the area, else why not."""
    if area.centre_lat is not None and area.centre_lon is not None and area.radius_m is not None:
        e, n = to_enu(lat, lon, area.centre_lat, area.centre_lon)
        d = math.hypot(e, n)
        if d + radius_m > area.radius_m:
            return f"target {d + radius_m:.0f} m from the area centre, limit {area.radius_m:.0f} m"
    if len(area.polygon) >= 3:
        pts = [to_enu(la, lo, lat, lon) for la, lo in area.polygon]
        if not _point_in_polygon((0.0, 0.0), pts):
            return "target outside the operating polygon"
        if radius_m > 0 and _distance_to_edges((0.0, 0.0), pts) < radius_m:
            return "orbit crosses the operating polygon's edge"
    return None


def _point_in_polygon(p: tuple[float, float], pts: list[tuple[float, float]]) -> bool:
    inside = False
    j = len(pts) - 1
    for i in range(len(pts)):
        (xi, yi), (xj, yj) = pts[i], pts[j]
        if (yi > p[1]) != (yj > p[1]) and p[0] < (xj - xi) * (p[1] - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


def _distance_to_edges(p: tuple[float, float], pts: list[tuple[float, float]]) -> float:
    best = math.inf
    for i in range(len(pts)):
        (ax, ay), (bx, by) = pts[i - 1], pts[i]
        dx, dy = bx - ax, by - ay
        seg2 = dx * dx + dy * dy
        t = 0.0 if seg2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / seg2))
        best = min(best, math.hypot(ax + t * dx - p[0], ay + t * dy - p[1]))
    return best


def _available(uav: UavState) -> float | None:
    if uav.remaining_flight_s is not None and math.isfinite(uav.remaining_flight_s):
        return max(0.0, uav.remaining_flight_s)
    return None


def _check_takeoff(target: Target, uav: UavState, boat: BoatState | None, limits: Limits) -> Verdict:
    if uav.airborne:
        return Verdict(False, "already airborne")
    if boat is not None and uav.lat is not None and uav.lon is not None:
        east, north = to_enu(uav.lat, uav.lon, boat.lat, boat.lon)
        off = math.hypot(east, north)
        if off > limits.deck_m:
            return Verdict(False, f"the UAV is {off:.0f} m from the boat: it came down off the deck; recover it first")
    alt = target.alt_m if target.alt_m is not None else limits.return_alt_m
    if not limits.min_alt_m <= alt <= limits.max_alt_m:
        return Verdict(False, f"takeoff altitude {alt:.0f} m outside {limits.min_alt_m:.0f}..{limits.max_alt_m:.0f} m")
    available = _available(uav)
    if available is None:
        return Verdict(False, "battery state unknown")
    needed = limits.reserve_s + limits.min_flight_s + alt / limits.climb_mps + alt / limits.descent_mps
    if needed > available:
        return Verdict(
            False,
            f"battery too low for a minimal flight: {available:.0f} s left, {needed:.0f} s needed",
            needed,
            available,
        )
    return Verdict(True, "ok", needed, available)


def check(kind: str, target: Target | None, uav: UavState, boat: BoatState | None, limits: Limits) -> Verdict:
    """Allowed or refused, with the reason. See the module docstring for the rules."""
    if kind in ALWAYS_ALLOWED:
        return Verdict(True, f"{kind} is always allowed")
    if kind not in ("takeoff", "goto", "orbit"):
        return Verdict(False, f"unknown command kind {kind!r}")
    if not uav.link_ok:
        return Verdict(False, "MAVLink link lost")
    target = target or Target()
    if kind == "takeoff":
        return _check_takeoff(target, uav, boat, limits)
    if not uav.airborne:
        return Verdict(False, "UAV not airborne: take off first")
    if target.lat is None or target.lon is None or not all(map(math.isfinite, (target.lat, target.lon))):
        return Verdict(False, "target position missing")
    alt = target.alt_m if target.alt_m is not None else uav.alt_m
    if not limits.min_alt_m <= alt <= limits.max_alt_m:
        return Verdict(False, f"altitude {alt:.0f} m outside {limits.min_alt_m:.0f}..{limits.max_alt_m:.0f} m")
    outside = inside_area(target.lat, target.lon, target.radius_m if kind == "orbit" else 0.0, limits.area)
    if outside:
        return Verdict(False, f"outside the operating area: {outside}")
    if boat is None:
        return Verdict(False, "boat position unknown")
    if uav.lat is None or uav.lon is None:
        return Verdict(False, "UAV position unknown")
    available = _available(uav)
    if available is None:
        return Verdict(False, "battery state unknown")
    needed = mission_time_s(target, uav, boat, limits) + limits.reserve_s
    if not math.isfinite(needed):
        return Verdict(False, "the boat outruns the UAV: it could not get back", needed, available)
    if needed > available:
        return Verdict(
            False,
            f"would eat into the battery reserve: {needed:.0f} s needed "
            f"(incl. {limits.reserve_s:.0f} s reserve), {available:.0f} s left",
            needed,
            available,
        )
    return Verdict(True, "ok", needed, available)


#: Flight modes that already bring the UAV down: ArduPilot's and PX4's (as the bridge names them).
RETURNING_MODES = ("RTL", "LAND", "SMART_RTL", "QRTL", "QLAND", "AUTO.RTL", "AUTO.LAND", "AUTO.PRECLAND")


def home_time_s(uav: UavState, boat: BoatState, limits: Limits) -> float:
    """Seconds to come home from where the UAV is: climb to the return altitude, chase the boat, descend onto it."""
    return mission_time_s(Target(lat=uav.lat, lon=uav.lon, alt_m=uav.alt_m), uav, boat, limits)


def must_return(
    uav: UavState, mode: str | None, boat: BoatState | None, limits: Limits, lead_s: float
) -> tuple[str, float, float] | None:
    """(reason, seconds home, seconds left) when the UAV must head home now to land with the reserve, else None.

    Now means: the flight left is at most the way home plus `reserve_s` plus `lead_s` (the time for the next
    telemetry, the command and the turn). Nothing to say for a UAV on the ground, already in a returning or
    landing mode, out of link, or with its position, battery or the boat unknown."""
    if not uav.airborne or not uav.link_ok or (mode or "").upper() in RETURNING_MODES:
        return None
    left = _available(uav)
    if left is None or boat is None or uav.lat is None or uav.lon is None:
        return None
    home = home_time_s(uav, boat, limits)
    if left > home + limits.reserve_s + lead_s:
        return None
    reason = (
        f"{left:.0f} s of flight left, the way home needs {home:.0f} s and the reserve is {limits.reserve_s:.0f} s"
        if math.isfinite(home)
        else f"{left:.0f} s of flight left and the boat outruns the UAV: the sooner home the better"
    )
    return reason, home, left
