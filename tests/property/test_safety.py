"""Property: no go-to (or orbit) the check point allows eats into the battery reserve.

For every allowed command we fly the mission in an independent, time-stepped simulation (straight out,
dwell/orbit ending at an arbitrary point of the circle, climb, pure pursuit of the boat's latest position
as RTL does, descent) and check that the flight plus the reserve fits in the remaining flight time.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from rendezvous.core import safety
from rendezvous.core.safety import BoatState, Limits, Target, UavState

LAT0, LON0 = 15.3, -61.4
DT = 0.05


def offset(e: float, n: float) -> tuple[float, float]:
    lat = LAT0 + math.degrees(n / safety.EARTH_R)
    lon = LON0 + math.degrees(e / (safety.EARTH_R * math.cos(math.radians(LAT0))))
    return lat, lon


def simulate(
    p0: tuple[float, float],
    alt0: float,
    tgt: tuple[float, float],
    alt: float,
    radius: float,
    end_angle: float,
    dwell: float,
    vel: tuple[float, float],
    lim: Limits,
) -> float:
    """Seconds the whole flight takes, time-stepped (boat starts at the origin)."""
    t = abs(alt - alt0) / (lim.climb_mps if alt > alt0 else lim.descent_mps)
    t += math.hypot(tgt[0] - p0[0], tgt[1] - p0[1]) / lim.cruise_mps
    t += dwell
    ret = max(alt, lim.return_alt_m)
    t += (ret - alt) / lim.climb_mps
    x, y = tgt[0] + radius * math.cos(end_angle), tgt[1] + radius * math.sin(end_angle)
    bx, by = vel[0] * t, vel[1] * t
    for _ in range(200_000):
        dx, dy = bx - x, by - y
        d = math.hypot(dx, dy)
        if d <= lim.cruise_mps * DT:
            break
        x, y = x + dx / d * lim.cruise_mps * DT, y + dy / d * lim.cruise_mps * DT
        bx, by = bx + vel[0] * DT, by + vel[1] * DT
        t += DT
    else:
        return math.inf
    return t + ret / lim.descent_mps


coord = st.floats(-3000.0, 3000.0)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(
    ue=coord,
    un=coord,
    te=coord,
    tn=coord,
    alt0=st.floats(2.0, 100.0),
    alt=st.floats(2.0, 120.0),
    speed=st.floats(0.0, 8.0),
    heading=st.floats(0.0, 2 * math.pi),
    slack=st.floats(-5.0, 10.0),
    reserve=st.floats(0.0, 300.0),
    cruise=st.floats(5.0, 15.0),
    orbit=st.booleans(),
    radius=st.floats(0.0, 150.0),
    dwell=st.floats(0.0, 120.0),
    end_angle=st.floats(0.0, 2 * math.pi),
)
def test_no_allowed_goto_violates_the_reserve(
    ue: float,
    un: float,
    te: float,
    tn: float,
    alt0: float,
    alt: float,
    speed: float,
    heading: float,
    slack: float,
    reserve: float,
    cruise: float,
    orbit: bool,
    radius: float,
    dwell: float,
    end_angle: float,
) -> None:
    lim = Limits(reserve_s=reserve, cruise_mps=cruise)
    vel = (speed * math.sin(heading), speed * math.cos(heading))
    boat = BoatState(LAT0, LON0, vel_east_mps=vel[0], vel_north_mps=vel[1])
    ulat, ulon = offset(ue, un)
    tlat, tlon = offset(te, tn)
    r = radius if orbit else 0.0
    target = Target(tlat, tlon, alt, radius_m=r, dwell_s=dwell)
    probe = UavState(ulat, ulon, alt0, 50.0, 0.0, link_ok=True, airborne=True)
    # hug the boundary: a battery just above or below what the check point's estimate needs
    remaining = max(0.0, safety.mission_time_s(target, probe, boat, lim) + reserve + slack)
    if not math.isfinite(remaining):
        return
    uav = UavState(ulat, ulon, alt0, 50.0, remaining, link_ok=True, airborne=True)
    verdict = safety.check("orbit" if orbit else "goto", target, uav, boat, lim)
    if not verdict.allowed:
        return
    flown = simulate((ue, un), alt0, (te, tn), alt, r, end_angle, dwell, vel, lim)
    # the flat-earth round trip through lat/lon and the time step cost well under a second
    assert flown + reserve <= remaining + 1.0 + 1e-3 * flown


@settings(max_examples=200, deadline=None, derandomize=True)
@given(te=coord, tn=coord, remaining=st.floats(0.0, 2400.0), extra=st.floats(0.0, 1000.0), speed=st.floats(0.0, 8.0))
def test_more_battery_never_turns_an_allowed_goto_into_a_refusal(
    te: float, tn: float, remaining: float, extra: float, speed: float
) -> None:
    boat = BoatState(LAT0, LON0, vel_north_mps=speed)
    target = Target(*offset(te, tn), alt_m=30.0)
    lo = safety.check("goto", target, UavState(LAT0, LON0, 30.0, 50.0, remaining, True, True), boat, Limits())
    hi = safety.check("goto", target, UavState(LAT0, LON0, 30.0, 50.0, remaining + extra, True, True), boat, Limits())
    assert hi.allowed or not lo.allowed


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    ue=coord,
    un=coord,
    alt=st.floats(2.0, 120.0),
    speed=st.floats(0.0, 8.0),
    heading=st.floats(0.0, 2 * math.pi),
    remaining=st.floats(0.0, 2400.0),
    lead=st.floats(0.0, 60.0),
)
def test_the_reserve_guard_never_waits_past_what_the_check_point_allows(
    ue: float, un: float, alt: float, speed: float, heading: float, remaining: float, lead: float
) -> None:
    """While the guard keeps quiet, staying where the UAV is (a go-to to its own position) is still allowed, and
    its flown way home (the time-stepped simulation) fits the flight left with the reserve: the guard never lets
    inaction spend the reserve that the check point protects from commands."""
    lim = Limits()
    lat, lon = offset(ue, un)
    uav = UavState(lat, lon, alt, 50.0, remaining, True, True)
    boat = BoatState(LAT0, LON0, speed * math.sin(heading), speed * math.cos(heading))
    if safety.must_return(uav, "GUIDED", boat, lim, lead) is not None:
        return
    assert safety.check("goto", Target(lat=lat, lon=lon, alt_m=alt), uav, boat, lim).allowed
    flown = simulate((ue, un), alt, (ue, un), alt, 0.0, 0.0, 0.0, (boat.vel_east_mps, boat.vel_north_mps), lim)
    assert flown + lim.reserve_s + lead <= remaining + 1.0
