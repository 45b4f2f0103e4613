"""A simulated multirotor: flight modes, simple kinematics and a battery, driven by an injected clock.

The model knows nothing of sockets: `rendezvous.sim.vehicle_link` speaks MAVLink for it and
`rendezvous.sim.vehicle_commands` turns MAVLink commands into calls on it. Positions are kept in a
local ENU frame (metres east/north of the first home) and altitudes in metres AMSL. Time only moves
through `step(dt)`, so tests can fly it faster than real time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from rendezvous.adapters.mavlink import modes
from rendezvous.core.geo import lon_delta_deg, wrap_lon_deg

EARTH_R = 6378137.0
Personality = Literal["arducopter", "px4"]
Nav = Literal["ground", "takeoff", "hold", "goto", "orbit", "rtl", "land"]

CLIMB_MPS = 2.5  # ArduCopter WPNAV_SPEED_UP default; PX4 MPC_Z_VEL_MAX_UP is 3
DESCENT_MPS = 1.5  # WPNAV_SPEED_DN / MPC_Z_VEL_MAX_DN
LAND_MPS = 1.0  # final descent
ARRIVE_M = 1.0
FLARE_M = 3.0  # below this height above home an RTL waits to be over the deck before touching down
DECK_RADIUS_M = 30.0  # on the ground this close to home: on the boat's deck; farther: in the water, no battery swap
RTL_TRACK_M = 80.0  # a final descent keeps tracking a home that jumped by up to this much
LOW_PCT, CRITICAL_PCT = 25.0, 10.0
GROUND_DISARM_S = 10.0  # DISARM_DELAY / COM_DISARM_PRFLT


@dataclass
class Point:
    """A local ENU position: metres east, north of the sim origin, altitude metres AMSL."""

    x: float
    y: float
    alt: float


@dataclass
class VehicleConfig:
    """What a vehicle is: personality, limits, start position."""

    personality: Personality = "arducopter"
    home_lat: float = 15.30
    home_lon: float = -61.40
    home_alt_amsl: float = 2.0
    max_speed_mps: float = 10.0
    flight_time_min: float = 15.0
    rtl_alt_m: float = 15.0
    battery_swap_s: float = 180.0
    refuse: frozenset[str] = frozenset()


@dataclass
class VehicleState:
    """Mutable state of the vehicle (ENU metres, AMSL metres, compass degrees)."""

    pos: Point
    home: Point
    heading: float = 0.0
    vel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    armed: bool = False
    custom_mode: int = 0
    nav: Nav = "ground"
    target: Point | None = None
    speed_mps: float = 0.0
    orbit_centre: Point | None = None
    orbit_radius: float = 0.0
    orbit_speed: float = 0.0
    rtl_descending: bool = False  # final descent of an RTL under way: it tracks the (moving) home down
    battery_pct: float = 100.0
    armed_on_ground_s: float = 0.0
    disarmed_on_ground_s: float = 0.0
    low_warned: bool = False
    critical: bool = False
    params: dict[str, float] = field(default_factory=dict)


class SimVehicle:
    """The vehicle: `step(dt)` flies it; `statustexts` collects what it wants to say (severity, text)."""

    def __init__(self, config: VehicleConfig) -> None:
        self.config = config
        self.autopilot = modes.AUTOPILOT_PX4 if config.personality == "px4" else modes.AUTOPILOT_ARDUPILOT
        self.lat0, self.lon0 = config.home_lat, config.home_lon
        home = Point(0.0, 0.0, config.home_alt_amsl)
        self.state = VehicleState(pos=Point(0.0, 0.0, config.home_alt_amsl), home=home, speed_mps=config.max_speed_mps)
        self.state.custom_mode = self.mode_number("AUTO.LOITER" if self.is_px4 else "STABILIZE")
        self.state.params = {
            "CIRCLE_RADIUS": 1000.0,
            "CIRCLE_RATE": 20.0,
            "CIRCLE_OPTIONS": 1.0,
            "RTL_ALT": config.rtl_alt_m * 100.0,
            "MIS_TAKEOFF_ALT": 2.5,
            "RTL_RETURN_ALT": config.rtl_alt_m,
        }
        self.statustexts: list[tuple[int, str]] = []
        self.time_s = 0.0

    # ------------------------------------------------------------ frames and names

    @property
    def is_px4(self) -> bool:
        return self.config.personality == "px4"

    def to_local(self, lat: float, lon: float) -> tuple[float, float]:
        """WGS84 degrees to local ENU metres (flat earth about the sim origin)."""
        y = math.radians(lat - self.lat0) * EARTH_R
        x = math.radians(lon_delta_deg(lon, self.lon0)) * EARTH_R * math.cos(math.radians(self.lat0))
        return x, y

    def to_global(self, x: float, y: float) -> tuple[float, float]:
        """Local ENU metres to WGS84 degrees."""
        lat = self.lat0 + math.degrees(y / EARTH_R)
        lon = float(wrap_lon_deg(self.lon0 + math.degrees(x / (EARTH_R * math.cos(math.radians(self.lat0))))))
        return lat, lon

    def mode_number(self, name: str) -> int:
        if self.is_px4:
            return modes.px4_encode(*modes.PX4_MODES[name])
        return modes.ARDUCOPTER_MODES[name]

    @property
    def mode(self) -> str:
        return modes.mode_name(self.autopilot, self.state.custom_mode)

    @property
    def airborne(self) -> bool:
        return self.state.nav != "ground"

    @property
    def rel_alt(self) -> float:
        """Altitude above home, metres."""
        return self.state.pos.alt - self.state.home.alt

    @property
    def landed_state(self) -> int:
        """MAV_LANDED_STATE: 1 on ground, 2 in air, 3 taking off, 4 landing."""
        nav = self.state.nav
        if nav == "ground":
            return 1
        if nav == "takeoff":
            return 3
        if nav == "land" or (nav == "rtl" and self._rtl_phase() == "descend"):
            return 4
        return 2

    @property
    def remaining_flight_s(self) -> float:
        """Seconds of flight to an empty battery at the airborne drain rate."""
        return max(0.0, self.state.battery_pct) / 100.0 * self.config.flight_time_min * 60.0

    @property
    def battery_v(self) -> float:
        """4S pack: 16.8 V full, 14.0 V empty, linear in charge."""
        return 14.0 + 2.8 * max(0.0, self.state.battery_pct) / 100.0

    def say(self, severity: int, text: str) -> None:
        self.statustexts.append((severity, text[:50]))

    # ------------------------------------------------------------ behaviours

    def set_nav_for_mode(self) -> None:
        """Pick the behaviour a freshly entered mode implies."""
        s, name = self.state, self.mode
        s.rtl_descending = False
        if not self.airborne:
            if name == "AUTO.TAKEOFF" and s.armed:  # PX4 takes off on entering the mode while armed
                s.nav, s.target = "takeoff", Point(s.pos.x, s.pos.y, s.home.alt + s.params["MIS_TAKEOFF_ALT"])
            return
        if name in ("RTL", "SMART_RTL", "AUTO.RTL"):
            s.nav = "rtl"
        elif name in ("LAND", "AUTO.LAND"):
            s.nav, s.target = "land", None
        elif name == "CIRCLE":
            self._enter_circle()
        else:
            self.hold_here()

    def hold_here(self) -> None:
        s = self.state
        s.nav, s.target = "hold", Point(s.pos.x, s.pos.y, s.pos.alt)

    def _enter_circle(self) -> None:
        s, p = self.state, self.state.params
        radius = max(0.0, p["CIRCLE_RADIUS"] / 100.0)
        rate = math.radians(p["CIRCLE_RATE"])
        if int(p["CIRCLE_OPTIONS"]) & 4:
            centre = Point(s.pos.x, s.pos.y, s.pos.alt)
        else:
            h = math.radians(s.heading)
            centre = Point(s.pos.x + radius * math.sin(h), s.pos.y + radius * math.cos(h), s.pos.alt)
        speed = min(abs(rate) * radius, self.config.max_speed_mps)
        self.start_orbit(centre, radius if rate >= 0 else -radius, speed)

    def start_orbit(self, centre: Point, radius: float, speed: float) -> None:
        """Orbit `centre` at |radius| metres; positive radius is clockwise seen from above."""
        s = self.state
        s.nav, s.orbit_centre, s.orbit_radius = "orbit", centre, radius
        s.orbit_speed = max(0.5, min(speed, self.config.max_speed_mps))

    def _rtl_phase(self) -> str:
        s = self.state
        d = math.hypot(s.home.x - s.pos.x, s.home.y - s.pos.y)
        if s.rtl_descending and d <= RTL_TRACK_M:
            return "descend"  # the deck moved (home updates come in steps): keep tracking it down, do not climb again
        if d > ARRIVE_M * 2:
            return "climb" if s.pos.alt < s.home.alt + self.config.rtl_alt_m - 0.2 and d > 5.0 else "return"
        return "descend"

    # ------------------------------------------------------------ the clock

    def step(self, dt: float) -> None:
        """Advance the simulation by dt seconds."""
        if dt <= 0:
            return
        self.time_s += dt
        self._battery(dt)
        self._fly(dt)
        self._ground_timers(dt)

    def _battery(self, dt: float) -> None:
        s = self.state
        rate = 100.0 / (self.config.flight_time_min * 60.0)
        if self.airborne:
            s.battery_pct -= rate * dt
        elif s.armed:
            s.battery_pct -= 0.1 * rate * dt
        s.battery_pct = max(0.0, s.battery_pct)
        if self.airborne and s.battery_pct <= LOW_PCT and not s.low_warned:
            s.low_warned = True
            self.say(4, f"Battery low: {s.battery_pct:.0f}%")
        if self.airborne and s.battery_pct <= CRITICAL_PCT and not s.critical:
            s.critical = True
            self.say(2, "Battery critical: landing")
            s.custom_mode = self.mode_number("AUTO.LAND" if self.is_px4 else "LAND")
            s.nav, s.target = "land", None

    def _ground_timers(self, dt: float) -> None:
        s = self.state
        if self.airborne:
            s.armed_on_ground_s = s.disarmed_on_ground_s = 0.0
            return
        if s.armed:
            s.armed_on_ground_s += dt
            if s.armed_on_ground_s >= GROUND_DISARM_S:
                self.disarm("Disarming: no takeoff")
        else:
            s.disarmed_on_ground_s += dt
            if self.off_deck_m() > DECK_RADIUS_M:
                return
            if s.disarmed_on_ground_s >= self.config.battery_swap_s and s.battery_pct < 100.0:
                s.battery_pct, s.low_warned, s.critical = 100.0, False, False
                self.say(6, "Battery replaced: 100%")

    def disarm(self, text: str) -> None:
        s = self.state
        s.armed, s.armed_on_ground_s, s.disarmed_on_ground_s = False, 0.0, 0.0
        self.say(6, text)

    def _fly(self, dt: float) -> None:
        s = self.state
        x0, y0, z0 = s.pos.x, s.pos.y, s.pos.alt
        if s.nav == "takeoff" and s.target is not None:
            self._vertical_to(s.target.alt, dt)
            if abs(s.pos.alt - s.target.alt) < 0.05:
                self.hold_here()
                if self.is_px4:
                    s.custom_mode = self.mode_number("AUTO.LOITER")
        elif s.nav in ("hold", "goto") and s.target is not None:
            self._move_to(s.target, s.speed_mps, dt)
        elif s.nav == "orbit" and s.orbit_centre is not None:
            self._orbit(dt)
        elif s.nav == "rtl":
            self._rtl(dt)
        elif s.nav == "land":
            self._descend(dt)
        s.vel = ((s.pos.x - x0) / dt, (s.pos.y - y0) / dt, (s.pos.alt - z0) / dt)
        if math.hypot(s.vel[0], s.vel[1]) > 0.3:
            s.heading = math.degrees(math.atan2(s.vel[0], s.vel[1])) % 360.0

    def _vertical_to(self, alt: float, dt: float) -> None:
        s = self.state
        rate = CLIMB_MPS if alt > s.pos.alt else DESCENT_MPS
        s.pos.alt += max(-rate * dt, min(rate * dt, alt - s.pos.alt))

    def _horizontal_to(self, x: float, y: float, speed: float, dt: float) -> float:
        """Move toward (x, y) at most speed*dt; returns the remaining distance."""
        s = self.state
        dx, dy = x - s.pos.x, y - s.pos.y
        d = math.hypot(dx, dy)
        step = min(d, max(0.0, min(speed, self.config.max_speed_mps)) * dt)
        if d > 1e-9:
            s.pos.x += dx / d * step
            s.pos.y += dy / d * step
        return d - step

    def _move_to(self, target: Point, speed: float, dt: float) -> None:
        self._horizontal_to(target.x, target.y, speed, dt)
        self._vertical_to(target.alt, dt)

    def _orbit(self, dt: float) -> None:
        s = self.state
        c = s.orbit_centre
        assert c is not None
        r = abs(s.orbit_radius)
        self._vertical_to(c.alt, dt)
        dx, dy = s.pos.x - c.x, s.pos.y - c.y
        d = math.hypot(dx, dy)
        if r < 0.5:
            self._horizontal_to(c.x, c.y, s.speed_mps, dt)
            return
        if abs(d - r) > 2.0:
            ux, uy = (dx / d, dy / d) if d > 1e-6 else (0.0, 1.0)
            self._horizontal_to(c.x + ux * r, c.y + uy * r, s.speed_mps, dt)
            return
        ang = math.atan2(dy, dx) - math.copysign(s.orbit_speed * dt / r, s.orbit_radius)
        s.pos.x, s.pos.y = c.x + r * math.cos(ang), c.y + r * math.sin(ang)

    def _rtl(self, dt: float) -> None:
        s = self.state
        phase = self._rtl_phase()
        if phase == "climb":
            self._vertical_to(s.home.alt + self.config.rtl_alt_m, dt)
        elif phase == "return":
            self._horizontal_to(s.home.x, s.home.y, s.speed_mps, dt)
        else:
            s.rtl_descending = True
            self._horizontal_to(s.home.x, s.home.y, s.speed_mps, dt)
            off_deck = math.hypot(s.home.x - s.pos.x, s.home.y - s.pos.y) > 2 * ARRIVE_M
            if not (off_deck and s.pos.alt - s.home.alt <= FLARE_M):  # touch down only over the deck
                self._descend(dt, track_home=True)

    def _descend(self, dt: float, track_home: bool = False) -> None:
        s = self.state
        ground = s.home.alt
        rate = DESCENT_MPS if s.pos.alt - ground > 5.0 else LAND_MPS
        s.pos.alt = max(ground, s.pos.alt - rate * dt)
        if s.pos.alt <= ground + 0.01:
            s.pos.alt = ground
            s.nav, s.target, s.orbit_centre = "ground", None, None
            s.armed_on_ground_s = 0.0
            self.disarm("Landed: disarmed")
            off = self.off_deck_m()
            if off > DECK_RADIUS_M:
                self.say(2, f"Landed {off:.0f} m from home: not on the deck")

    def off_deck_m(self) -> float:
        """Horizontal distance (m) from home, the deck of the boat."""
        s = self.state
        return math.hypot(s.pos.x - s.home.x, s.pos.y - s.home.y)
