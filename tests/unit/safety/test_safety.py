"""The check point's pure rules, on hand-computed cases."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from rendezvous.core import safety
from rendezvous.core.safety import BoatState, Limits, OperatingArea, Target, UavState

BOAT = BoatState(lat=15.3, lon=-61.4)
LIMITS = Limits(reserve_s=120.0, cruise_mps=10.0, climb_mps=2.5, descent_mps=1.5, return_alt_m=15.0)


def north_of(lat: float, lon: float, metres: float) -> tuple[float, float]:
    return lat + math.degrees(metres / safety.EARTH_R), lon


def uav(remaining: float | None = 600.0, airborne: bool = True, link_ok: bool = True, alt: float = 10.0) -> UavState:
    return UavState(
        lat=BOAT.lat,
        lon=BOAT.lon,
        alt_m=alt,
        battery_pct=50.0,
        remaining_flight_s=remaining,
        link_ok=link_ok,
        airborne=airborne,
    )


def test_pursuit_time_matches_the_straight_chase_cases() -> None:
    assert safety.pursuit_time_s((0, 0), (0, 100), (0, 5), 10.0) == pytest.approx(20.0)  # boat flees: 100 / 5
    assert safety.pursuit_time_s((0, 0), (0, 100), (0, -5), 10.0) == pytest.approx(100 / 15)
    assert safety.pursuit_time_s((0, 0), (0, 100), (0, 0), 10.0) == pytest.approx(10.0)
    assert math.isinf(safety.pursuit_time_s((0, 0), (0, 100), (0, 10), 10.0))


def test_goto_budget_boundary_on_a_stationary_boat() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 1000.0)
    # out 100 s, climb 10->15 m 2 s, back 100 s, descend 15 m 10 s, reserve 120 s = 332 s
    target = Target(lat=lat, lon=lon, alt_m=10.0)
    refused = safety.check("goto", target, uav(331.0), BOAT, LIMITS)
    assert not refused.allowed and refused.needed_s == pytest.approx(332.0, abs=0.05)
    assert refused.reason == "would eat into the battery reserve: 332 s needed (incl. 120 s reserve), 331 s left"
    assert safety.check("goto", target, uav(333.0), BOAT, LIMITS).allowed


def test_a_boat_steaming_away_costs_return_time() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 1000.0)
    target = Target(lat=lat, lon=lon, alt_m=15.0)
    away = BoatState(BOAT.lat, BOAT.lon, vel_east_mps=0.0, vel_north_mps=-5.0)
    still = safety.mission_time_s(target, uav(), BOAT, LIMITS)
    moving = safety.mission_time_s(target, uav(), away, LIMITS)
    # out 2 s climb + 100 s; the boat is then 510 m further south: 1510 m at closing speed 5 m/s = 302 s
    assert moving == pytest.approx(2.0 + 100.0 + 302.0 + 10.0, abs=0.05) and moving > still
    fast = BoatState(BOAT.lat, BOAT.lon, vel_north_mps=-12.0)
    verdict = safety.check("goto", target, uav(5000.0), fast, LIMITS)
    assert not verdict.allowed and verdict.reason == "the boat outruns the UAV: it could not get back"


def test_orbit_radius_and_dwell_are_charged() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 500.0)
    plain = safety.mission_time_s(Target(lat, lon, 15.0), uav(), BOAT, LIMITS)
    orbit = safety.mission_time_s(Target(lat, lon, 15.0, radius_m=50.0, dwell_s=60.0), uav(), BOAT, LIMITS)
    assert orbit - plain == pytest.approx(60.0 + 5.0)


def test_operating_area_circle_and_polygon() -> None:
    area = OperatingArea(centre_lat=BOAT.lat, centre_lon=BOAT.lon, radius_m=800.0)
    limits = Limits(area=area)
    inside = Target(*north_of(BOAT.lat, BOAT.lon, 700.0), alt_m=20.0)
    outside = Target(*north_of(BOAT.lat, BOAT.lon, 900.0), alt_m=20.0)
    assert safety.check("goto", inside, uav(3000.0), BOAT, limits).allowed
    verdict = safety.check("goto", outside, uav(3000.0), BOAT, limits)
    assert not verdict.allowed and verdict.reason.startswith("outside the operating area: target 900 m")
    wide_orbit = Target(inside.lat, inside.lon, 20.0, radius_m=150.0)
    assert not safety.check("orbit", wide_orbit, uav(3000.0), BOAT, limits).allowed
    d = math.degrees(1000.0 / safety.EARTH_R)
    square = (
        (BOAT.lat - d, BOAT.lon - d),
        (BOAT.lat - d, BOAT.lon + d),
        (BOAT.lat + d, BOAT.lon + d),
        (BOAT.lat + d, BOAT.lon - d),
    )
    limits_poly = Limits(area=OperatingArea(polygon=square))
    assert safety.check("goto", inside, uav(3000.0), BOAT, limits_poly).allowed
    far = Target(*north_of(BOAT.lat, BOAT.lon, 1200.0), alt_m=20.0)
    assert safety.check("goto", far, uav(3000.0), BOAT, limits_poly).reason == (
        "outside the operating area: target outside the operating polygon"
    )
    edge_orbit = Target(inside.lat, inside.lon, 20.0, radius_m=400.0)
    assert "edge" in safety.check("orbit", edge_orbit, uav(3000.0), BOAT, limits_poly).reason


def test_rtl_land_stop_always_allowed_even_without_link_or_battery() -> None:
    dead = uav(remaining=0.0, link_ok=False)
    for kind in ("rtl", "land", "stop"):
        assert safety.check(kind, None, dead, None, LIMITS).allowed


def test_refusals_for_link_state_altitude_and_airborne() -> None:
    target = Target(*north_of(BOAT.lat, BOAT.lon, 100.0), alt_m=20.0)
    assert safety.check("goto", target, uav(link_ok=False), BOAT, LIMITS).reason == "MAVLink link lost"
    assert safety.check("goto", target, uav(airborne=False), BOAT, LIMITS).reason == "UAV not airborne: take off first"
    high = Target(target.lat, target.lon, alt_m=500.0)
    assert safety.check("goto", high, uav(), BOAT, LIMITS).reason == "altitude 500 m outside 2..120 m"
    assert safety.check("goto", target, uav(remaining=None), BOAT, LIMITS).reason == "battery state unknown"
    assert safety.check("goto", target, uav(), None, LIMITS).reason == "boat position unknown"
    assert not safety.check("dance", target, uav(), BOAT, LIMITS).allowed


def test_takeoff_needs_a_minimal_flight() -> None:
    # reserve 120 + minimal flight 60 + climb 20/2.5 = 8 + descent 20/1.5 = 13.3 -> 201.3 s
    ground = uav(remaining=200.0, airborne=False, alt=0.0)
    verdict = safety.check("takeoff", Target(alt_m=20.0), ground, BOAT, LIMITS)
    assert not verdict.allowed and verdict.reason.startswith("battery too low for a minimal flight: 200 s left")
    assert safety.check("takeoff", Target(alt_m=20.0), uav(202.0, airborne=False, alt=0.0), BOAT, LIMITS).allowed
    assert safety.check("takeoff", Target(alt_m=20.0), uav(900.0), BOAT, LIMITS).reason == "already airborne"


def test_a_flight_across_the_antimeridian_is_judged_as_anywhere_else() -> None:
    """Boat 300 m west of 180 deg, target 700 m east of it: the same 1000 m go-to as off Dominica."""
    lat = -16.8
    k = math.degrees(1.0 / (safety.EARTH_R * math.cos(math.radians(lat))))
    boat = BoatState(lat=lat, lon=180.0 - 300.0 * k)
    drone = replace(uav(600.0), lat=boat.lat, lon=boat.lon)
    across = Target(lat=lat, lon=-180.0 + 700.0 * k, alt_m=10.0)
    here = Target(lat=lat, lon=boat.lon - 1000.0 * k, alt_m=10.0)  # the same distance, due west, not across
    assert safety.to_enu(across.lat, across.lon, boat.lat, boat.lon)[0] == pytest.approx(1000.0, abs=0.01)
    t_across = safety.mission_time_s(across, drone, boat, LIMITS)
    assert t_across == pytest.approx(safety.mission_time_s(here, drone, boat, LIMITS), abs=1e-6)
    assert safety.check("goto", across, drone, boat, LIMITS).allowed
    area = OperatingArea(centre_lat=lat, centre_lon=-180.0 + 100.0 * k, radius_m=1500.0)
    assert safety.check("goto", across, drone, boat, Limits(area=area)).allowed


def test_no_takeoff_for_a_uav_down_off_the_deck() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 2400.0)
    at_sea = replace(uav(900.0, airborne=False, alt=0.0), lat=lat, lon=lon)
    verdict = safety.check("takeoff", Target(alt_m=20.0), at_sea, BOAT, LIMITS)
    assert not verdict.allowed and verdict.reason.startswith("the UAV is 2400 m from the boat")
    lat, lon = north_of(BOAT.lat, BOAT.lon, 60.0)  # GPS error and a long deck: still on the boat
    assert safety.check("takeoff", Target(alt_m=20.0), replace(at_sea, lat=lat, lon=lon), BOAT, LIMITS).allowed
    assert safety.check("rtl", None, at_sea, BOAT, LIMITS).allowed


def test_must_return_at_the_point_of_no_return_and_not_before() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 2000.0)
    far = replace(uav(), lat=lat, lon=lon, alt_m=30.0)
    home = safety.home_time_s(far, BOAT, LIMITS)
    assert home == pytest.approx(2000.0 / 10.0 + 30.0 / 1.5, abs=0.5)  # cruise back, then down from 30 m
    due = home + LIMITS.reserve_s + 10.0
    assert safety.must_return(replace(far, remaining_flight_s=due + 1.0), "GUIDED", BOAT, LIMITS, 10.0) is None
    said = safety.must_return(replace(far, remaining_flight_s=due - 1.0), "GUIDED", BOAT, LIMITS, 10.0)
    assert said is not None
    reason, home_s, left_s = said
    assert home_s == pytest.approx(home) and left_s == pytest.approx(due - 1.0)
    assert "the way home needs 220 s and the reserve is 120 s" in reason


def test_must_return_says_nothing_when_there_is_nothing_to_do() -> None:
    low = uav(remaining=100.0)
    assert safety.must_return(low, "GUIDED", BOAT, LIMITS, 10.0) is not None
    assert safety.must_return(replace(low, airborne=False), "GUIDED", BOAT, LIMITS, 10.0) is None
    assert safety.must_return(replace(low, link_ok=False), "GUIDED", BOAT, LIMITS, 10.0) is None
    for mode in ("RTL", "LAND", "rtl", "AUTO.RTL", "AUTO.LAND"):  # ArduPilot's and PX4's
        assert safety.must_return(low, mode, BOAT, LIMITS, 10.0) is None
    assert safety.must_return(replace(low, remaining_flight_s=None), "GUIDED", BOAT, LIMITS, 10.0) is None
    assert safety.must_return(low, "GUIDED", None, LIMITS, 10.0) is None


def test_must_return_when_the_boat_outruns_the_uav() -> None:
    lat, lon = north_of(BOAT.lat, BOAT.lon, 500.0)
    racing = BoatState(lat=BOAT.lat, lon=BOAT.lon, vel_east_mps=12.0)
    said = safety.must_return(replace(uav(remaining=3000.0), lat=lat, lon=lon), "GUIDED", racing, LIMITS, 10.0)
    assert said is not None and math.isinf(said[1]) and "outruns" in said[0]
