"""MAVLink commands (COMMAND_LONG / COMMAND_INT / SET_MODE) applied to a `SimVehicle`.

Each handler returns (MAV_RESULT, STATUSTEXT or None). Refusals are DENIED (never allowed in this
state) or TEMPORARILY_REJECTED (try again later), always with a reason, as the contract asks.
The rules follow what ArduCopter and PX4 do: ArduCopter takes off and repositions only in GUIDED and
only accepts DO_REPOSITION as COMMAND_INT; PX4 switches modes itself on NAV_TAKEOFF, DO_REPOSITION
(AUTO.LOITER) and DO_ORBIT (ORBIT).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from rendezvous.adapters.mavlink import modes
from rendezvous.sim.vehicle import DECK_RADIUS_M, Point, SimVehicle

ACCEPTED, TEMP_REJECTED, DENIED, UNSUPPORTED, FAILED = 0, 1, 2, 3, 4
Result = tuple[int, str | None]

CMD_NAV_RETURN_TO_LAUNCH, CMD_NAV_LAND, CMD_NAV_TAKEOFF = 20, 21, 22
CMD_DO_ORBIT, CMD_DO_SET_MODE, CMD_DO_CHANGE_SPEED, CMD_DO_SET_HOME = 34, 176, 178, 179
CMD_DO_REPOSITION, CMD_ARM_DISARM = 192, 400
FRAMES_RELATIVE = {3, 6, 10, 11}  # GLOBAL_RELATIVE_ALT(_INT), GLOBAL_TERRAIN_ALT(_INT): treated as above home
FRAMES_AMSL = {0, 5}  # GLOBAL, GLOBAL_INT

ARDU_ARMABLE = {"STABILIZE", "ACRO", "ALT_HOLD", "GUIDED", "LOITER", "POSHOLD", "DRIFT", "SPORT", "THROW"}
PX4_ARMABLE = {
    "MANUAL",
    "ALTCTL",
    "POSCTL",
    "AUTO.LOITER",
    "AUTO.TAKEOFF",
    "AUTO.MISSION",
    "ACRO",
    "STABILIZED",
    "OFFBOARD",
}
ARDU_REFUSED_MODES = {"AUTO": "no mission loaded", "GUIDED_NOGPS": "not supported by sim", "THROW": "not supported"}
PX4_REFUSED_MODES = {
    "AUTO.MISSION": "no mission",
    "OFFBOARD": "no offboard setpoints",
    "AUTO.FOLLOW_TARGET": "no target",
    "AUTO.PRECLAND": "no landing target",
}


@dataclass(frozen=True)
class Command:
    """A decoded command: id, params 1-7 (5/6 already in degrees for COMMAND_INT), frame, wire form."""

    command: int
    p: tuple[float, float, float, float, float, float, float]
    frame: int | None = None
    is_int: bool = False


def _int(x: float) -> int:
    """Integer value of a float param; NaN / inf (\"unset\") count as 0."""
    return int(x) if math.isfinite(x) else 0


def _flying(v: SimVehicle) -> bool:
    return v.airborne and v.state.nav not in ("land",)


def _alt_amsl(v: SimVehicle, z: float, frame: int | None, default_relative: bool) -> float:
    """Altitude AMSL from a command's z in its frame (COMMAND_LONG: the autopilot's convention)."""
    if math.isnan(z):
        return v.state.pos.alt
    relative = frame in FRAMES_RELATIVE if frame is not None else default_relative
    return v.state.home.alt + z if relative else z


def _latlon(v: SimVehicle, lat: float, lon: float) -> tuple[float, float]:
    """Local ENU of (lat, lon); NaN or 0/0 means 'where the vehicle is'."""
    if math.isnan(lat) or math.isnan(lon) or (lat == 0.0 and lon == 0.0):
        return v.state.pos.x, v.state.pos.y
    return v.to_local(lat, lon)


def set_mode(v: SimVehicle, custom_mode: int) -> Result:
    """Enter a mode by its HEARTBEAT.custom_mode number."""
    name = modes.mode_name(v.autopilot, custom_mode)
    known = modes.PX4_MODES if v.is_px4 else modes.ARDUCOPTER_MODES
    if name not in known:
        return DENIED, f"Mode change failed: unknown mode {custom_mode}"
    refused = (PX4_REFUSED_MODES if v.is_px4 else ARDU_REFUSED_MODES).get(name)
    if refused:
        return DENIED, f"Mode change to {name} failed: {refused}"
    if "mode" in v.config.refuse:
        return TEMP_REJECTED, f"Mode change to {name} refused (injected fault)"
    if v.state.custom_mode == custom_mode:
        return ACCEPTED, None
    v.state.custom_mode = custom_mode
    v.set_nav_for_mode()
    return ACCEPTED, None


def _arm(v: SimVehicle, c: Command) -> Result:
    force = _int(c.p[1]) == 21196
    if not c.p[0] >= 0.5:
        if v.airborne and not force:
            return DENIED, "Disarm: vehicle is flying"
        if v.state.armed:
            v.disarm("Disarmed by command")
        return ACCEPTED, None
    if v.state.armed:
        return ACCEPTED, None
    if "arm" in v.config.refuse:
        return DENIED, "PreArm: arming refused (injected fault)"
    allowed = PX4_ARMABLE if v.is_px4 else ARDU_ARMABLE
    if v.mode not in allowed and not force:
        return DENIED, f"Arm: Mode not armable ({v.mode})"
    if v.state.battery_pct <= min_arm_pct(v) and not force:
        return DENIED, f"PreArm: Battery {v.state.battery_pct:.0f}% below minimum"
    v.state.armed, v.state.armed_on_ground_s = True, 0.0
    v.say(6, "Arming motors")
    return ACCEPTED, None


def min_arm_pct(v: SimVehicle) -> float:
    """Below this charge the vehicle refuses to arm (ArduCopter BATT_ARM_MAH-like)."""
    return 30.0


def _takeoff(v: SimVehicle, c: Command) -> Result:
    if "takeoff" in v.config.refuse:
        return DENIED, "Takeoff refused (injected fault)"
    if not v.state.armed:
        return TEMP_REJECTED, "Takeoff: vehicle not armed"
    if v.airborne:
        return DENIED, "Takeoff: already flying"
    s = v.state
    if v.is_px4:
        alt = c.p[6] if not math.isnan(c.p[6]) else s.home.alt + s.params["MIS_TAKEOFF_ALT"]
        if c.frame in FRAMES_RELATIVE:
            alt = s.home.alt + c.p[6]
        s.custom_mode = v.mode_number("AUTO.TAKEOFF")
    else:
        if v.mode != "GUIDED":
            return DENIED, f"Takeoff: mode is {v.mode}, needs GUIDED"
        alt = s.home.alt + (c.p[6] if not math.isnan(c.p[6]) else 2.5)
    if alt - s.home.alt < 1.0:
        return DENIED, "Takeoff: altitude below 1 m"
    s.nav, s.target = "takeoff", Point(s.pos.x, s.pos.y, alt)
    return ACCEPTED, None


def _reposition(v: SimVehicle, c: Command) -> Result:
    if not v.is_px4 and not c.is_int:
        return UNSUPPORTED, "DO_REPOSITION needs COMMAND_INT"
    if "goto" in v.config.refuse:
        return DENIED, "Reposition refused (injected fault)"
    if not _flying(v):
        return TEMP_REJECTED, "Reposition: vehicle not flying"
    if not v.is_px4 and v.mode != "GUIDED":
        if not _int(c.p[1]) & 1:
            return DENIED, f"Reposition: mode is {v.mode}, needs GUIDED"
        v.state.custom_mode = v.mode_number("GUIDED")
    if v.is_px4:
        v.state.custom_mode = v.mode_number("AUTO.LOITER")
    x, y = _latlon(v, c.p[4], c.p[5])
    v.state.nav, v.state.target = "goto", Point(x, y, _alt_amsl(v, c.p[6], c.frame, default_relative=False))
    if math.isfinite(c.p[0]) and c.p[0] > 0:
        v.state.speed_mps = min(c.p[0], v.config.max_speed_mps)
    return ACCEPTED, None


def _orbit(v: SimVehicle, c: Command) -> Result:
    if not v.is_px4:
        return UNSUPPORTED, "DO_ORBIT not supported: use CIRCLE mode"
    if "orbit" in v.config.refuse:
        return DENIED, "Orbit refused (injected fault)"
    if not _flying(v):
        return TEMP_REJECTED, "Orbit: vehicle not flying"
    radius = c.p[0] if not math.isnan(c.p[0]) else 30.0
    if abs(radius) > 1000.0:
        return DENIED, "Orbit: radius over 1000 m"
    speed = c.p[1] if not math.isnan(c.p[1]) and c.p[1] != 0 else 3.0
    x, y = _latlon(v, c.p[4], c.p[5])
    alt = _alt_amsl(v, c.p[6], c.frame, default_relative=False)
    v.state.custom_mode = v.mode_number("ORBIT")
    v.start_orbit(Point(x, y, alt), radius if speed >= 0 else -radius, abs(speed))
    return ACCEPTED, None


def _set_home(v: SimVehicle, c: Command) -> Result:
    s = v.state
    if math.isfinite(c.p[0]) and c.p[0] >= 0.5:
        s.home = Point(s.pos.x, s.pos.y, s.pos.alt)
        return ACCEPTED, None
    if math.isnan(c.p[4]) or math.isnan(c.p[5]) or not (-90 <= c.p[4] <= 90 and -180 <= c.p[5] <= 180):
        return DENIED, "Set home: invalid location"
    x, y = v.to_local(c.p[4], c.p[5])
    if math.hypot(x - s.pos.x, y - s.pos.y) > 50_000.0:
        return DENIED, "Set home: more than 50 km away"
    old = s.home
    s.home = Point(x, y, c.p[6] if not math.isnan(c.p[6]) else s.home.alt)
    if not v.airborne and math.hypot(s.pos.x - old.x, s.pos.y - old.y) <= DECK_RADIUS_M:
        # On the deck of the moving boat: the boat carries the vehicle to the new home.
        s.pos = Point(s.pos.x + s.home.x - old.x, s.pos.y + s.home.y - old.y, s.pos.alt)
    return ACCEPTED, None


def _rtl(v: SimVehicle, c: Command) -> Result:
    return set_mode(v, v.mode_number("AUTO.RTL" if v.is_px4 else "RTL"))


def _land(v: SimVehicle, c: Command) -> Result:
    return set_mode(v, v.mode_number("AUTO.LAND" if v.is_px4 else "LAND"))


def _do_set_mode(v: SimVehicle, c: Command) -> Result:
    if not _int(c.p[0]) & modes.MODE_FLAG_CUSTOM:
        return DENIED, "Mode change: only custom modes supported"
    return set_mode(v, modes.custom_mode_from_set_mode(v.autopilot, _int(c.p[1]), _int(c.p[2])))


def _change_speed(v: SimVehicle, c: Command) -> Result:
    if math.isfinite(c.p[1]) and c.p[1] > 0:
        v.state.speed_mps = min(c.p[1], v.config.max_speed_mps)
    return ACCEPTED, None


HANDLERS: dict[int, Callable[[SimVehicle, Command], Result]] = {
    CMD_ARM_DISARM: _arm,
    CMD_NAV_TAKEOFF: _takeoff,
    CMD_DO_REPOSITION: _reposition,
    CMD_DO_ORBIT: _orbit,
    CMD_DO_SET_HOME: _set_home,
    CMD_NAV_RETURN_TO_LAUNCH: _rtl,
    CMD_NAV_LAND: _land,
    CMD_DO_SET_MODE: _do_set_mode,
    CMD_DO_CHANGE_SPEED: _change_speed,
}


def handle(v: SimVehicle, c: Command) -> Result:
    """Apply one command; unknown commands are UNSUPPORTED (as both autopilots answer)."""
    handler = HANDLERS.get(c.command)
    if handler is None:
        return UNSUPPORTED, None
    try:
        return handler(v, c)
    except (ValueError, ArithmeticError, KeyError) as err:  # malformed params never crash the vehicle
        return FAILED, f"Command {c.command} failed: {type(err).__name__}"
