"""A fast in-process multirotor for studies: kinematics, battery, landing on the moving boat, battery swap.

ENU metres in the simulator's local frame, altitude metres above the boat deck, times seconds. It flies at most
`speed_mps` horizontally, climbs/descends at fixed rates, drains one second of battery per airborne second, and
after landing needs `swap_s` for a fresh battery (none while the battery holds READY_BATTERY_FRAC of a full one,
as the planner assumes). Like a real autopilot it answers commands with accept/refuse,
and it has a battery failsafe: when what is left only just covers the way back to the boat (no reserve), it
returns by itself (counted in `failsafe_rtl`). Airborne with an empty battery sets `battery_empty_airborne`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from rendezvous.core.planning_types import READY_BATTERY_FRAC

Mode = Literal["grounded", "takeoff", "goto", "orbit", "rtl", "land"]


@dataclass
class UavConfig:
    """Vehicle limits (m/s, m, s)."""

    speed_mps: float = 10.0
    climb_mps: float = 3.0
    descent_mps: float = 2.0
    cruise_alt_m: float = 30.0
    flight_time_s: float = 600.0
    swap_s: float = 180.0
    land_radius_m: float = 3.0


@dataclass
class FastUav:
    """The vehicle state; call `step(t, dt, boat, boat_v)` every simulator tick."""

    cfg: UavConfig
    east: float = 0.0
    north: float = 0.0
    alt_m: float = 0.0
    mode: Mode = "grounded"
    battery_s: float = 0.0
    swap_until: float = -math.inf
    target: tuple[float, float] | None = None
    orbit_r: float = 0.0
    orbit_dir: float = -1.0
    flights: int = 0
    failsafe_rtl: int = 0
    battery_empty_airborne: bool = False
    queue: list[tuple[str, dict[str, Any]]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.battery_s = self.cfg.flight_time_s

    @property
    def airborne(self) -> bool:
        return self.mode != "grounded"

    def ready(self, t: float) -> bool:
        """Grounded with a full battery."""
        return self.mode == "grounded" and t >= self.swap_until

    # ------------------------------------------------------------------ commands

    def command(self, t: float, kind: str, p: dict[str, Any]) -> tuple[bool, str]:
        """Apply a command now: takeoff | goto | orbit | rtl | land (positions ENU). (accepted, reason)."""
        if kind == "takeoff":
            if not self.ready(t):
                return False, "not ready: battery swap in progress" if self.mode == "grounded" else "already airborne"
            self.mode, self.flights, self.target = "takeoff", self.flights + 1, None
            self.battery_s = self.cfg.flight_time_s
            return True, "ok"
        if not self.airborne:
            return False, "not airborne"
        if kind in ("goto", "orbit"):
            if self.mode in ("rtl", "land"):
                return False, "returning"
            self.target = (float(p["east"]), float(p["north"]))
            self.orbit_r = float(p.get("radius_m") or 0.0) if kind == "orbit" else 0.0
            if self.mode != "takeoff":
                self.mode = kind  # type: ignore[assignment]
            else:
                self.queue = [(kind, dict(p))]  # flown while climbing; the mode follows at altitude
            return True, "ok"
        if kind == "rtl":
            self.mode, self.queue = "rtl", []
            return True, "ok"
        if kind == "land":
            self.mode, self.queue = "land", []
            return True, "ok"
        return False, f"unknown command {kind}"

    # ------------------------------------------------------------------ physics

    def step(self, t: float, dt: float, boat: tuple[float, float], boat_v: tuple[float, float]) -> None:
        """Advance dt seconds; `boat` is the deck position (ENU m) at the end of the step."""
        c = self.cfg
        if self.mode == "grounded":
            self.east, self.north, self.alt_m = boat[0], boat[1], 0.0
            if t >= self.swap_until:
                self.battery_s = c.flight_time_s  # the swap is done: a full battery
            return
        self.battery_s -= dt
        if self.battery_s <= 0.0:
            self.battery_empty_airborne = True
        if self.mode not in ("rtl", "land") and self.battery_s <= self._return_need(boat, boat_v):
            self.mode, self.queue = "rtl", []
            self.failsafe_rtl += 1
        if self.mode == "takeoff":
            self.alt_m = min(c.cruise_alt_m, self.alt_m + c.climb_mps * dt)
            if self.queue and self.target is not None:  # heading out while climbing, as GUIDED does
                if self.queue[0][0] == "orbit":
                    self._orbit(dt)
                else:
                    self._move_to(self.target, c.speed_mps * dt)
            if self.alt_m >= c.cruise_alt_m - 1e-9:
                self.mode, self.target, self.orbit_r = "orbit", (self.east, self.north), 0.0  # hold position
                pending, self.queue = self.queue, []
                for kind, p in pending:
                    self.command(t, kind, p)
        elif self.mode == "goto" and self.target is not None:
            self._move_to(self.target, c.speed_mps * dt)
        elif self.mode == "orbit" and self.target is not None:
            self._orbit(dt)
        elif self.mode == "rtl":
            self._climb_to(c.cruise_alt_m, dt)
            self._move_to(boat, c.speed_mps * dt)
            if math.hypot(boat[0] - self.east, boat[1] - self.north) <= c.land_radius_m:
                self.mode = "land"
        elif self.mode == "land":
            self._move_to(boat, c.speed_mps * dt)
            self.alt_m = max(0.0, self.alt_m - c.descent_mps * dt)
            if self.alt_m <= 0.0:
                self._landed(t, boat)

    def _landed(self, t: float, boat: tuple[float, float]) -> None:
        on_deck = math.hypot(boat[0] - self.east, boat[1] - self.north) <= 2 * self.cfg.land_radius_m + 1.0
        self.mode, self.target, self.queue = "grounded", None, []
        self.east, self.north = boat if on_deck else (self.east, self.north)
        # the crew swaps a used battery; one still nearly full flies again at once (as the planner assumes)
        full = self.battery_s >= READY_BATTERY_FRAC * self.cfg.flight_time_s
        self.swap_until = t if full else t + self.cfg.swap_s

    def _return_need(self, boat: tuple[float, float], boat_v: tuple[float, float]) -> float:
        """Battery (s) to chase the boat (pure pursuit) and descend onto it."""
        rx, ry = boat[0] - self.east, boat[1] - self.north
        r = math.hypot(rx, ry)
        u = math.hypot(*boat_v)
        s = self.cfg.speed_mps
        if r < 1e-6:
            chase = 0.0
        else:
            cos_a = (boat_v[0] * rx + boat_v[1] * ry) / (u * r) if u > 1e-9 else 0.0
            chase = r * (s + u * cos_a) / max(s * s - u * u, 1e-6)
        return chase + self.alt_m / self.cfg.descent_mps + 2.0

    def _climb_to(self, alt: float, dt: float) -> None:
        if self.alt_m < alt:
            self.alt_m = min(alt, self.alt_m + self.cfg.climb_mps * dt)

    def _move_to(self, p: tuple[float, float], max_d: float) -> None:
        dx, dy = p[0] - self.east, p[1] - self.north
        d = math.hypot(dx, dy)
        if d <= max_d:
            self.east, self.north = p
        else:
            self.east += dx / d * max_d
            self.north += dy / d * max_d

    def _orbit(self, dt: float) -> None:
        """Reach the circle around the target, then fly it clockwise at cruise speed (a hover if radius 0)."""
        assert self.target is not None
        cx, cy = self.target
        r = self.orbit_r
        step = self.cfg.speed_mps * dt
        dx, dy = self.east - cx, self.north - cy
        d = math.hypot(dx, dy)
        if r <= 1.0 or abs(d - r) > step:
            if r <= 1.0 or d < 1e-6:
                goal = (cx, cy) if r <= 1.0 else (cx + r, cy)
            else:
                goal = (cx + dx / d * r, cy + dy / d * r)
            self._move_to(goal, step)
            return
        ang = math.atan2(dy, dx) + self.orbit_dir * step / r
        self.east, self.north = cx + r * math.cos(ang), cy + r * math.sin(ang)

    def telemetry(self) -> dict[str, Any]:
        """Fields of a UavTelemetry event (position filled in by the caller)."""
        landed = {"grounded": "on_ground", "takeoff": "taking_off", "land": "landing"}.get(self.mode, "in_air")
        return {
            "alt_m": round(self.alt_m, 2),
            "landed": landed,
            "armed": self.airborne,
            "mode": self.mode.upper(),
            "remaining_flight_s": max(self.battery_s, 0.0),
            "battery_pct": max(0.0, min(100.0, 100.0 * self.battery_s / self.cfg.flight_time_s)),
        }
