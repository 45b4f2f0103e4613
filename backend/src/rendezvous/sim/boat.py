"""The simulated tracking boat and its crew: 2-6 m/s, rate-limited turns, a maneuver decision every 5 minutes.

The crew sees only what the console shows: the estimator's beliefs (with each group's received level) and the
maneuver advice, never the truth. Between decisions it follows the group it hears, as crews do, by sound: it
steers for the group's heaviest candidate, and sets its speed from the received level (loud = near: slowest;
every `db_per_mps` dB quieter than `near_db`, one m/s faster). Louder than `too_close_db` it turns tangent (it
circles rather than drive onto the whale), which also swings the array axis. It never turns tighter than
`min_turn_radius_m` (towing an array). While the group is silent (no
recent level) the crew keeps station where it is, circling slowly (`hold_turn_dps`), and waits to hear it again.
At each decision the crew obeys the latest maneuver advice (a sharp turn to the advised heading, held for the
advice's `hold_s`, else `advice_hold_s`). While the UAV is coming back the crew slows down and heads for it.
ENU metres, compass degrees, m/s, dB, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass
class BoatConfig:
    """Boat and crew behaviour."""

    min_speed_mps: float = 2.0
    max_speed_mps: float = 6.0
    turn_rate_dps: float = 4.0
    min_turn_radius_m: float = 100.0
    decision_s: float = 300.0
    advice_hold_s: float = 120.0
    near_db: float = 140.0
    too_close_db: float = 146.0
    db_per_mps: float = 3.0
    hold_turn_dps: float = 2.0


def _wrap180(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def _compass(dx: float, dy: float) -> float:
    return math.degrees(math.atan2(dx, dy)) % 360.0


def advised_heading(advice: dict[str, Any] | None) -> float | None:
    """The heading a maneuver_advice payload asks for, or None for "keep going" / unreadable advice."""
    if not advice:
        return None
    action = str(advice.get("action", advice.get("kind", ""))).lower()
    if action in ("keep", "keep_heading", "hold", "none"):
        return None
    for key in ("heading_deg", "turn_to_deg", "recommended_heading_deg", "new_heading_deg", "target_heading_deg"):
        v = advice.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v):
            return float(v) % 360.0
    return None


@dataclass
class Boat:
    """Boat state; `decide` at every decision tick, `step` every simulator tick."""

    cfg: BoatConfig
    east: float
    north: float
    heading_deg: float
    speed_mps: float = 4.0
    advice_heading: float | None = None
    advice_until: float = -math.inf
    next_decision_t: float = -math.inf
    maneuvers: int = 0

    @property
    def velocity(self) -> tuple[float, float]:
        r = math.radians(self.heading_deg)
        return self.speed_mps * math.sin(r), self.speed_mps * math.cos(r)

    def decide(self, t: float, advice: dict[str, Any] | None) -> None:
        """The 5-minute maneuver decision: obey the advice if it asks for a turn."""
        if t < self.next_decision_t:
            return
        self.next_decision_t = t + self.cfg.decision_s
        h = advised_heading(advice)
        if h is not None:
            hold = advice.get("hold_s") if advice else None
            hold_s = float(hold) if isinstance(hold, (int, float)) and 0.0 < hold < math.inf else self.cfg.advice_hold_s
            self.advice_heading, self.advice_until = h, t + hold_s
            self.maneuvers += 1

    def step(
        self,
        t: float,
        dt: float,
        estimate: tuple[float, float] | None,
        recover: tuple[float, float] | None,
        level_db: float | None = None,
    ) -> None:
        """Advance dt seconds. estimate: the heaviest candidate of the group followed (ENU m); level_db: its
        received level while it clicks; recover: the UAV when it is returning."""
        c = self.cfg
        if recover is not None:
            want, speed = _compass(recover[0] - self.east, recover[1] - self.north), c.min_speed_mps
        elif self.advice_heading is not None and t < self.advice_until:
            want, speed = self.advice_heading, 0.5 * (c.min_speed_mps + c.max_speed_mps)
        elif estimate is not None:
            want, speed = self._follow(estimate, level_db)
        else:
            want, speed = self.heading_deg, c.min_speed_mps
        self.speed_mps = max(c.min_speed_mps, min(c.max_speed_mps, speed))
        # a boat towing an array turns no tighter than min_turn_radius_m (the array must stay on a gentle wake)
        rate = min(c.turn_rate_dps, math.degrees(self.speed_mps / c.min_turn_radius_m))
        turn = max(-rate * dt, min(rate * dt, _wrap180(want - self.heading_deg)))
        self.heading_deg = (self.heading_deg + turn) % 360.0
        ve, vn = self.velocity
        self.east += ve * dt
        self.north += vn * dt

    def _follow(self, est: tuple[float, float], level_db: float | None) -> tuple[float, float]:
        c = self.cfg
        to = _compass(est[0] - self.east, est[1] - self.north)
        if level_db is None:
            return (self.heading_deg + c.hold_turn_dps) % 360.0, c.min_speed_mps
        if level_db < c.too_close_db:
            return to, c.min_speed_mps + max(0.0, c.near_db - level_db) / c.db_per_mps
        left, right = (to - 90.0) % 360.0, (to + 90.0) % 360.0
        side = left if abs(_wrap180(left - self.heading_deg)) < abs(_wrap180(right - self.heading_deg)) else right
        return side, c.min_speed_mps
