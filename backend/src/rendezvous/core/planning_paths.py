"""UAV flight paths as straight segments, and the first time a path meets a surfaced whale.

A path is a list of constant-velocity segments (hover = zero velocity; an orbit = a few chords), positions ENU
metres, times in seconds relative to the path's launch (its own t = 0). `first_contact` evaluates, for N whale
particles at once, the earliest time the UAV is within radius R of the particle's whale while that whale is at the
surface: per segment the in-range interval is a quadratic inequality in time, intersected with each surface window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.planning_types import BoatState, PlannerParams

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
Point = tuple[float, float]

BOAT_EXTRAPOLATION_S = 300.0
"""The boat's velocity is extrapolated at most this far ahead (s); beyond, it is held where it then is."""


def intercept_s(p: Point, boat: Point, boat_v: Point, speed: float) -> float:
    """Time (s) for a UAV at `p` flying at `speed` (m/s) to meet a boat moving at constant velocity (m/s)."""
    dx, dy = boat[0] - p[0], boat[1] - p[1]
    vx, vy = boat_v
    a = vx * vx + vy * vy - speed * speed
    b = 2.0 * (dx * vx + dy * vy)
    c = dx * dx + dy * dy
    if c <= 1e-9:
        return 0.0
    if a >= -1e-9:  # boat as fast as the UAV: fall back to a pursuit bound
        return math.sqrt(c) / max(speed - math.hypot(vx, vy), 0.1 * speed)
    disc = max(b * b - 4.0 * a * c, 0.0)
    return max((-b - math.sqrt(disc)) / (2.0 * a), 0.0)


def boat_at(boat: BoatState, dt: float) -> Point:
    """Boat position (ENU m) after dt seconds, velocity extrapolated at most BOAT_EXTRAPOLATION_S."""
    h = min(max(dt, 0.0), BOAT_EXTRAPOLATION_S)
    return boat.east + boat.v_east * h, boat.north + boat.v_north * h


def pursuit_s(p: Point, boat: Point, boat_v: Point, speed: float) -> float:
    """Time (s) for a UAV at p chasing the boat by pure pursuit (always heading for its current position), as an
    RTL to a home that follows the boat does; never shorter than an intercept. Large if the boat is as fast."""
    rx, ry = boat[0] - p[0], boat[1] - p[1]
    r0 = math.hypot(rx, ry)
    u = math.hypot(*boat_v)
    if r0 < 1e-9:
        return 0.0
    if speed <= u * 1.05:
        return r0 / max(0.05 * speed, 1e-3)
    cos_a = (boat_v[0] * rx + boat_v[1] * ry) / (u * r0) if u > 1e-12 else 0.0
    return r0 * (speed + u * cos_a) / (speed * speed - u * u)


def return_s(p: Point, dt: float, boat: BoatState, params: PlannerParams) -> float:
    """Flight time (s) from `p`, dt seconds from now, back onto the moving boat (pure pursuit) and landed, with
    the margin. The boat keeps its velocity for at most BOAT_EXTRAPOLATION_S."""
    bx, by = boat_at(boat, dt)
    fly = pursuit_s(p, (bx, by), (boat.v_east, boat.v_north), params.speed_mps)
    return (1.0 + params.return_margin) * fly + params.cruise_alt_m / params.descent_mps


@dataclass
class PathBuilder:
    """Builds a battery-feasible path from (t0, pos) with `battery_s` of flight left; every addition keeps a
    return to the boat (plus the reserve) possible, else it is refused and the path goes home."""

    params: PlannerParams
    boat: BoatState
    t0: float
    pos: Point
    battery_s: float
    t_offset: float = 0.0
    starts: list[float] = field(default_factory=list)
    durs: list[float] = field(default_factory=list)
    p0s: list[Point] = field(default_factory=list)
    vels: list[Point] = field(default_factory=list)
    landed_t: float | None = None
    used_s: float = 0.0

    @property
    def t(self) -> float:
        """Current path time (s, relative to launch)."""
        return self.t0 + self.used_s

    def _feasible(self, end: Point, dur: float) -> bool:
        left = self.battery_s - self.used_s - dur
        return left >= return_s(end, self.t_offset + self.t + dur, self.boat, self.params) + self.params.reserve_s

    def _add(self, end: Point, dur: float) -> None:
        if dur <= 0.0:
            self.pos = end
            return
        self.starts.append(self.t)
        self.p0s.append(self.pos)
        self.vels.append(((end[0] - self.pos[0]) / dur, (end[1] - self.pos[1]) / dur))
        self.durs.append(dur)
        self.used_s += dur
        self.pos = end

    def hover(self, dur: float) -> bool:
        """Stay in place for dur seconds (takeoff climb, waiting); refused if the battery would not allow it."""
        if self.landed_t is not None or not self._feasible(self.pos, dur):
            return False
        self._add(self.pos, dur)
        return True

    def fly_to(self, target: Point) -> bool:
        """Straight flight at cruise speed to target; refused if the return from there would not fit."""
        if self.landed_t is not None:
            return False
        dur = math.hypot(target[0] - self.pos[0], target[1] - self.pos[1]) / self.params.speed_mps
        if not self._feasible(target, dur):
            return False
        self._add(target, dur)
        return True

    def orbit(self, center: Point, dur: float) -> bool:
        """Fly to the orbit circle around center, then orbit clockwise for dur seconds (chords); partial orbits
        are kept when the battery runs short. False if not even the entry point fits."""
        r = self.params.orbit_radius_m
        dx, dy = self.pos[0] - center[0], self.pos[1] - center[1]
        d = math.hypot(dx, dy)
        if r <= 1.0:
            return self.fly_to(center) and (self.hover(dur) or True)
        ang = math.atan2(dy, dx) if d > 1e-6 else 0.0
        if not self.fly_to((center[0] + r * math.cos(ang), center[1] + r * math.sin(ang))):
            return False
        step = 2.0 * math.pi / self.params.orbit_chords
        chord_s = 2.0 * r * math.sin(step / 2.0) / self.params.speed_mps
        left = dur
        sure = self._orbit_fits(center, dur)
        while left > 1e-6:
            frac = min(1.0, left / chord_s)
            ang -= step * frac  # clockwise seen from above in ENU
            end = (center[0] + r * math.cos(ang), center[1] + r * math.sin(ang))
            if not sure and not self._feasible(end, chord_s * frac):
                break
            self._add(end, chord_s * frac)
            left -= chord_s * frac
        return True

    def _orbit_fits(self, center: Point, dur: float) -> bool:
        """True when every chord of a dur-second orbit about center, starting now, certainly passes `_feasible`:
        the battery left after the whole orbit covers the slowest return from anywhere on the circle (pursuit
        from range r0 takes at most r0 / (speed - boat speed); the boat moves at most its speed times dur)."""
        p, boat = self.params, self.boat
        u = math.hypot(boat.v_east, boat.v_north)
        if p.speed_mps <= u * 1.05:
            return False
        bx, by = boat_at(boat, self.t_offset + self.t)
        r0 = math.hypot(center[0] - bx, center[1] - by) + p.orbit_radius_m + u * (dur + 1.0) + 1.0
        worst = (1.0 + p.return_margin) * r0 / (p.speed_mps - u) + p.cruise_alt_m / p.descent_mps
        return self.battery_s - self.used_s - dur - 1e-3 >= worst + p.reserve_s

    def go_home(self) -> float:
        """Fly onto the moving boat and land; returns the landing time (s, path time)."""
        if self.landed_t is not None:
            return self.landed_t
        bx, by = boat_at(self.boat, self.t_offset + self.t)
        fly = intercept_s(self.pos, (bx, by), (self.boat.v_east, self.boat.v_north), self.params.speed_mps)
        meet = boat_at(self.boat, self.t_offset + self.t + fly)
        self._add(meet, fly)
        self._add(meet, self.params.cruise_alt_m / self.params.descent_mps)
        self.landed_t = self.t
        return self.landed_t

    def segments(self) -> Segments:
        """The path as arrays."""
        n = len(self.durs)
        return Segments(
            np.asarray(self.starts, dtype=np.float64).reshape(n),
            np.asarray(self.durs, dtype=np.float64).reshape(n),
            np.asarray(self.p0s, dtype=np.float64).reshape(n, 2),
            np.asarray(self.vels, dtype=np.float64).reshape(n, 2),
        )


@dataclass(frozen=True, slots=True)
class Segments:
    """Path segments: start times (S,), durations (S,), start points (S, 2) and velocities (S, 2)."""

    t0: FloatArray
    dur: FloatArray
    p0: FloatArray
    vel: FloatArray


@dataclass(frozen=True, slots=True)
class Contacts:
    """Where a path comes within the radius of N drifting whale particles, whatever their surface windows: one
    in-range interval per particle and run of consecutive segments it stays in range over, in particle order. An
    interval runs from lo_t0 + lo to hi_t0 + hi (s after the path's launch), lo_t0 and hi_t0 the start times of its
    first and last segment (kept apart so that shifting by a launch time rounds as on a single segment)."""

    n: int
    row: IntArray  # (P,) particle index, non-decreasing
    lo_t0: FloatArray  # (P,)
    lo: FloatArray
    hi_t0: FloatArray
    hi: FloatArray

    def subset(self, rows: IntArray) -> Contacts:
        """The contacts of particles `rows` (increasing indices), renumbered 0..len(rows)-1."""
        at = np.full(self.n, -1, dtype=np.intp)
        at[rows] = np.arange(rows.size)
        new = at[self.row]
        keep = new >= 0
        return Contacts(rows.size, new[keep], self.lo_t0[keep], self.lo[keep], self.hi_t0[keep], self.hi[keep])

    def union(self, other: Contacts) -> Contacts:
        """The contacts of two disjoint sets of particles of the same N, in particle order."""
        order = np.argsort(np.concatenate([self.row, other.row]), kind="stable")  # keeps each particle's order

        def cat(a: FloatArray, b: FloatArray) -> FloatArray:
            return np.concatenate([a, b])[order]

        row: IntArray = np.concatenate([self.row, other.row])[order]
        return Contacts(
            self.n,
            row,
            cat(self.lo_t0, other.lo_t0),
            cat(self.lo, other.lo),
            cat(self.hi_t0, other.hi_t0),
            cat(self.hi, other.hi),
        )

    def renumbered(self, rows: IntArray, n: int) -> Contacts:
        """These contacts, computed for particles `rows` (increasing) of a set of n, numbered in that set."""
        return Contacts(n, rows[self.row], self.lo_t0, self.lo, self.hi_t0, self.hi)


def contacts(seg: Segments, whale: FloatArray, whale_v: FloatArray, radius_m: float) -> Contacts:
    """The in-range intervals of path `seg` and N whale particles: whale (N, 2) at the launch (m), drifting at
    whale_v (N, 2) m/s from the launch on; per segment the in-range interval is a quadratic inequality in time."""
    n = whale.shape[0]
    if seg.t0.size == 0 or n == 0:
        empty = np.zeros(0)
        return Contacts(n, np.zeros(0, dtype=np.intp), empty, empty, empty, empty)
    t_drift = seg.t0[None, :]
    # relative position at each segment's start (dx, dy), relative velocity (rx, ry); in place, few temporaries
    dx = whale_v[:, 0:1] * t_drift
    dx += whale[:, 0:1]
    np.subtract(seg.p0[None, :, 0], dx, out=dx)
    dy = whale_v[:, 1:2] * t_drift
    dy += whale[:, 1:2]
    np.subtract(seg.p0[None, :, 1], dy, out=dy)
    rx = seg.vel[None, :, 0] - whale_v[:, 0:1]
    ry = seg.vel[None, :, 1] - whale_v[:, 1:2]
    a = rx * rx
    a += ry * ry
    hb = dx * rx  # half of b
    hb += dy * ry
    c = dx * dx
    c += dy * dy
    c -= radius_m * radius_m
    disc = hb * hb
    disc -= a * c  # quarter discriminant
    moving = a > 1e-12
    # a pair at rest relative to its whale is in range throughout or never (rare: a hover over a still particle)
    still = None if moving.all() else ~moving
    ok = disc >= 0.0 if still is None else np.where(moving, disc >= 0.0, c <= 0.0)
    # the in-range interval within each segment, for every pair at once (dense beats gathering the many pairs)
    if still is not None:
        np.copyto(a, 1.0, where=still)
    np.maximum(disc, 0.0, out=disc)
    sq = np.sqrt(disc, out=disc)
    np.negative(hb, out=hb)
    lo = hb - sq
    lo /= a
    if still is not None:
        np.copyto(lo, 0.0, where=still)
    np.maximum(lo, 0.0, out=lo)
    hi = np.add(hb, sq, out=hb)
    hi /= a
    if still is not None:
        np.copyto(hi, np.inf, where=still)
    np.minimum(hi, seg.dur[None, :], out=hi)
    keep = lo <= hi
    keep &= ok
    # one interval per particle and run of consecutive segments it stays in range over (an orbit's chords): the
    # earliest contact in any window is the same, and later steps handle a few times fewer intervals
    joins = keep[:, 1:] & keep[:, :-1]
    joins &= hi[:, :-1] == seg.dur[None, :-1]
    joins &= lo[:, 1:] == 0.0
    head = keep.copy()
    head[:, 1:] &= ~joins
    tail = keep
    tail[:, :-1] &= ~joins
    h, t = np.flatnonzero(head), np.flatnonzero(tail)
    s_n = seg.t0.size
    return Contacts(n, h // s_n, seg.t0[h % s_n], lo.ravel()[h], seg.t0[t % s_n], hi.ravel()[t])


def earliest_contact(c: Contacts, starts: FloatArray, ends: FloatArray, launch: FloatArray | None = None) -> FloatArray:
    """Earliest time (s, the caller's clock) each of c.n particles is met at the surface; inf if never.
    starts/ends (N, K): its surface windows; launch (N,): when the path's t = 0 happens (default 0)."""
    out: FloatArray = np.full(c.n, np.inf)
    if c.row.size == 0:
        return out
    lo_base = c.lo_t0 if launch is None else launch[c.row] + c.lo_t0
    hi_base = c.hi_t0 if launch is None else launch[c.row] + c.hi_t0
    c_lo = np.maximum((lo_base + c.lo)[:, None], starts[c.row])
    c_hi = np.minimum((hi_base + c.hi)[:, None], ends[c.row])
    hit = np.where(c_lo <= c_hi, c_lo, np.inf).min(axis=1)
    first = np.empty(c.row.size, dtype=bool)  # each particle's pairs are one run: where each run begins
    first[0] = True
    np.not_equal(c.row[1:], c.row[:-1], out=first[1:])
    heads = np.flatnonzero(first)
    out[c.row[heads]] = np.minimum.reduceat(hit, heads)
    return out


def first_contact(
    seg: Segments,
    whale: FloatArray,
    whale_v: FloatArray,
    starts: FloatArray,
    ends: FloatArray,
    radius_m: float,
    launch: FloatArray | None = None,
) -> FloatArray:
    """Earliest time (s, caller's relative clock) each of N particles is met; inf if never.

    whale (N, 2): particle whale position at the path's launch; whale_v (N, 2): its drift (m/s) from the launch
    on; starts/ends (N, K): its surface windows; launch (N,): per-particle time at which the path's t = 0
    happens (default 0). Only particles with a window overlapping the flight get their geometry computed.
    """
    n = whale.shape[0]
    out: FloatArray = np.full(n, np.inf)
    if seg.t0.size == 0 or n == 0:
        return out
    lt = np.zeros(n) if launch is None else launch
    t_end = float(seg.t0[-1] + seg.dur[-1])
    live = np.any((starts <= (lt + t_end)[:, None]) & (ends >= (lt + float(seg.t0[0]))[:, None]), axis=1)
    rows = np.flatnonzero(live)
    if rows.size:
        c = contacts(seg, whale[rows], whale_v[rows], radius_m)
        out[rows] = earliest_contact(c, starts[rows], ends[rows], None if launch is None else launch[rows])
    return out
