"""The simulated vehicle's model and command rules, stepped on a manual clock (no sockets)."""

from __future__ import annotations

import math

import pytest

from rendezvous.sim import vehicle_commands as vc
from rendezvous.sim.vehicle import SimVehicle, VehicleConfig

NAN = math.nan


def cmd(command: int, *p: float, frame: int | None = None, is_int: bool = False) -> vc.Command:
    full = tuple(float(x) for x in p) + (0.0,) * (7 - len(p))
    return vc.Command(command, full, frame=frame, is_int=is_int)  # type: ignore[arg-type]


def fly(v: SimVehicle, seconds: float, dt: float = 0.05) -> None:
    for _ in range(round(seconds / dt)):
        v.step(dt)


def airborne(personality: str, alt: float = 10.0, **cfg: object) -> SimVehicle:
    v = SimVehicle(VehicleConfig(personality=personality, max_speed_mps=10.0, **cfg))  # type: ignore[arg-type]
    if personality == "arducopter":
        assert vc.set_mode(v, v.mode_number("GUIDED"))[0] == vc.ACCEPTED
    assert vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1))[0] == vc.ACCEPTED
    z = alt if personality == "arducopter" else v.state.home.alt + alt
    assert vc.handle(v, cmd(vc.CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, z)) == (vc.ACCEPTED, None)
    fly(v, alt / 2.5 + 1.0)
    return v


def test_arducopter_takeoff_needs_guided_and_climbs_at_the_climb_limit() -> None:
    v = SimVehicle(VehicleConfig(personality="arducopter"))
    assert v.mode == "STABILIZE"
    assert vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1))[0] == vc.ACCEPTED
    result, text = vc.handle(v, cmd(vc.CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, 10))
    assert result == vc.DENIED and text is not None and "GUIDED" in text
    vc.set_mode(v, v.mode_number("GUIDED"))
    assert vc.handle(v, cmd(vc.CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, 10))[0] == vc.ACCEPTED
    fly(v, 2.0)
    assert v.rel_alt == pytest.approx(5.0, abs=0.2)  # 2.5 m/s
    assert v.landed_state == 3
    fly(v, 3.0)
    assert v.rel_alt == pytest.approx(10.0, abs=0.01) and v.landed_state == 2


def test_px4_takeoff_altitude_is_amsl_and_ends_in_hold() -> None:
    v = airborne("px4", alt=8.0)
    assert v.mode == "AUTO.LOITER"
    assert v.rel_alt == pytest.approx(8.0, abs=0.01)


def test_arm_refused_in_rtl_mode_with_a_reason() -> None:
    v = SimVehicle(VehicleConfig(personality="arducopter"))
    vc.set_mode(v, v.mode_number("RTL"))
    result, text = vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1))
    assert result == vc.DENIED and text == "Arm: Mode not armable (RTL)"
    assert not v.state.armed


def test_reposition_rules_per_autopilot() -> None:
    v = airborne("arducopter")
    vc.set_mode(v, v.mode_number("LOITER"))
    lat, lon = v.to_global(100.0, 0.0)
    long_form = cmd(vc.CMD_DO_REPOSITION, -1, 0, 0, NAN, lat, lon, 10)
    assert vc.handle(v, long_form)[0] == vc.UNSUPPORTED  # ArduCopter: COMMAND_INT only
    as_int = cmd(vc.CMD_DO_REPOSITION, -1, 0, 0, NAN, lat, lon, 10, frame=6, is_int=True)
    result, text = vc.handle(v, as_int)
    assert result == vc.DENIED and text == "Reposition: mode is LOITER, needs GUIDED"
    vc.set_mode(v, v.mode_number("GUIDED"))
    assert vc.handle(v, as_int)[0] == vc.ACCEPTED
    fly(v, 5.0)
    assert v.state.pos.x == pytest.approx(50.0, abs=0.6)  # 10 m/s
    fly(v, 6.0)
    assert (v.state.pos.x, v.state.pos.y) == pytest.approx((100.0, 0.0), abs=0.01)
    p = airborne("px4")
    result, _ = vc.handle(p, cmd(vc.CMD_DO_REPOSITION, -1, 1, 0, NAN, lat, lon, p.state.home.alt + 10))
    assert result == vc.ACCEPTED and p.mode == "AUTO.LOITER"


def test_px4_orbit_keeps_radius_and_speed() -> None:
    v = airborne("px4")
    lat, lon = v.to_global(0.0, 40.0)
    r = vc.handle(v, cmd(vc.CMD_DO_ORBIT, 20, 5, 0, 0, lat, lon, v.state.home.alt + 10, frame=5, is_int=True))
    assert r == (vc.ACCEPTED, None) and v.mode == "ORBIT"
    fly(v, 6.0)
    radii = []
    for _ in range(40):
        fly(v, 0.25)
        radii.append(math.hypot(v.state.pos.x - 0.0, v.state.pos.y - 40.0))
    assert min(radii) == pytest.approx(20.0, abs=0.05) and max(radii) == pytest.approx(20.0, abs=0.05)
    assert math.hypot(v.state.vel[0], v.state.vel[1]) == pytest.approx(5.0, rel=0.02)


def test_arducopter_circle_about_the_current_position_with_option_bit_2() -> None:
    v = airborne("arducopter")
    v.state.params.update(CIRCLE_RADIUS=1500.0, CIRCLE_RATE=20.0, CIRCLE_OPTIONS=4.0)
    vc.set_mode(v, v.mode_number("CIRCLE"))
    fly(v, 10.0)
    assert math.hypot(v.state.pos.x, v.state.pos.y) == pytest.approx(15.0, abs=0.05)
    assert vc.handle(v, cmd(vc.CMD_DO_ORBIT, 20, 5))[0] == vc.UNSUPPORTED


def test_rtl_follows_a_moving_home_and_lands_on_it() -> None:
    v = airborne("arducopter", alt=10.0, rtl_alt_m=10.0)
    vc.set_mode(v, v.mode_number("GUIDED"))
    lat, lon = v.to_global(0.0, 150.0)
    vc.handle(v, cmd(vc.CMD_DO_REPOSITION, -1, 0, 0, NAN, lat, lon, 10, frame=6, is_int=True))
    fly(v, 16.0)
    vc.set_mode(v, v.mode_number("RTL"))
    boat_x = 0.0
    for _ in range(800):  # the boat steams east at 3 m/s; home follows it every second
        boat_x += 3.0 * 0.05
        v.step(0.05)
        if round(v.time_s * 20) % 20 == 0:
            blat, blon = v.to_global(boat_x, 0.0)
            assert vc.handle(v, cmd(vc.CMD_DO_SET_HOME, 0, 0, 0, NAN, blat, blon, 2.0))[0] == vc.ACCEPTED
        if not v.airborne:
            break
    assert not v.airborne and not v.state.armed
    assert math.hypot(v.state.pos.x - boat_x, v.state.pos.y) < 4.0


def test_battery_drains_with_flight_time_and_critical_battery_lands() -> None:
    v = airborne("px4", alt=5.0, flight_time_min=1.0)
    pct0 = v.state.battery_pct
    fly(v, 6.0)
    assert pct0 - v.state.battery_pct == pytest.approx(10.0, abs=0.2)  # 100 % per 60 s
    assert v.remaining_flight_s == pytest.approx(v.state.battery_pct / 100.0 * 60.0)
    fly(v, 60.0)
    assert not v.airborne and v.state.critical
    texts = [t for _, t in v.statustexts]
    assert "Battery critical: landing" in texts and v.mode == "AUTO.LAND"


def test_auto_disarm_on_deck_and_disarm_refused_in_flight() -> None:
    v = SimVehicle(VehicleConfig(personality="px4"))
    vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1))
    fly(v, 9.0)
    assert v.state.armed
    fly(v, 1.1)
    assert not v.state.armed
    f = airborne("px4")
    assert vc.handle(f, cmd(vc.CMD_ARM_DISARM, 0)) == (vc.DENIED, "Disarm: vehicle is flying")


def test_forced_refusals_and_unknown_commands() -> None:
    v = SimVehicle(VehicleConfig(personality="arducopter", refuse=frozenset({"arm"})))
    result, text = vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1))
    assert result == vc.DENIED and text is not None and text.startswith("PreArm")
    assert vc.handle(v, cmd(31000)) == (vc.UNSUPPORTED, None)
    assert vc.set_mode(v, v.mode_number("AUTO"))[0] == vc.DENIED


def test_nan_params_never_crash_the_vehicle() -> None:
    """MAVSDK sends NaN for unused params (found by the conformance test): treat them as unset."""
    v = SimVehicle(VehicleConfig(personality="px4"))
    assert vc.handle(v, cmd(vc.CMD_ARM_DISARM, 1, NAN, NAN, NAN, NAN, NAN, NAN)) == (vc.ACCEPTED, None)
    assert vc.handle(v, cmd(vc.CMD_DO_SET_MODE, NAN, NAN, NAN))[0] == vc.DENIED
    assert vc.handle(v, cmd(vc.CMD_DO_SET_HOME, NAN, NAN, NAN, NAN, NAN, NAN, NAN))[0] == vc.DENIED
    assert vc.handle(v, cmd(vc.CMD_DO_CHANGE_SPEED, NAN, NAN))[0] == vc.ACCEPTED


def test_vehicle_on_deck_rides_with_the_boat_but_not_one_landed_elsewhere() -> None:
    v = SimVehicle(VehicleConfig(personality="arducopter"))
    for k in range(1, 11):  # the boat steams 500 m north; home follows it
        blat, blon = v.to_global(0.0, 50.0 * k)
        assert vc.handle(v, cmd(vc.CMD_DO_SET_HOME, 0, 0, 0, NAN, blat, blon, 2.0))[0] == vc.ACCEPTED
    assert math.hypot(v.state.pos.x, v.state.pos.y - 500.0) < 1e-6, "on deck: carried to the new home"
    far = SimVehicle(VehicleConfig(personality="arducopter"))
    far.state.pos = type(far.state.pos)(400.0, 0.0, far.state.pos.alt)  # landed in the sea, 400 m off
    blat, blon = far.to_global(0.0, 50.0)
    vc.handle(far, cmd(vc.CMD_DO_SET_HOME, 0, 0, 0, NAN, blat, blon, 2.0))
    assert far.state.pos.x == 400.0 and far.state.pos.y == 0.0


def test_rtl_lands_on_a_boat_whose_home_updates_in_steps() -> None:
    """Home follows the boat in 30 m steps (as from a follower every few seconds): the UAV must not climb back."""
    v = airborne("arducopter", alt=20.0, rtl_alt_m=15.0)
    vc.set_mode(v, v.mode_number("RTL"))
    boat_y, climbed, last_alt, descending = 0.0, 0.0, math.inf, False
    for step in range(4000):
        boat_y += 4.0 * 0.05  # 4 m/s north
        v.step(0.05)
        if step % 150 == 0:  # every 7.5 s: a 30 m jump of home
            blat, blon = v.to_global(0.0, boat_y)
            vc.handle(v, cmd(vc.CMD_DO_SET_HOME, 0, 0, 0, NAN, blat, blon, 2.0))
        descending = descending or v.state.rtl_descending
        if descending:
            climbed = max(climbed, v.rel_alt - last_alt)
            last_alt = min(last_alt, v.rel_alt)
        if not v.airborne:
            break
    assert not v.airborne
    assert math.hypot(v.state.pos.x - v.state.home.x, v.state.pos.y - v.state.home.y) <= 2.5, "landed on the deck"
    assert climbed <= 0.01, "never climbed back after the final descent began"


def test_local_frame_round_trips_across_the_antimeridian() -> None:
    v = SimVehicle(VehicleConfig(personality="arducopter", home_lat=-16.8, home_lon=179.9995))
    lat, lon = v.to_global(200.0, 50.0)
    assert -180.0 <= lon < -179.99  # 200 m east of 179.9995 deg is over the line
    x, y = v.to_local(lat, lon)
    assert (x, y) == pytest.approx((200.0, 50.0), abs=1e-6)


def test_a_vehicle_down_off_the_deck_says_so_and_gets_no_battery_swap() -> None:
    """A battery failsafe lands where the vehicle is: in the water, unless that is the deck. Nobody swaps its battery
    there (the demo showed a ditched UAV back at 100 % and ready to fly)."""
    v = airborne("arducopter", alt=5.0, flight_time_min=1.0, battery_swap_s=5.0)
    assert vc.handle(v, cmd(vc.CMD_DO_REPOSITION, -1, 0, 0, NAN, *v.to_global(0.0, 300.0), 5.0, is_int=True))[0] == (
        vc.ACCEPTED
    )
    fly(v, 70.0)  # out 300 m, then the critical battery lands it there
    assert not v.airborne and v.off_deck_m() > 250.0
    assert any(sev == 2 and text.startswith("Landed ") and "not on the deck" in text for sev, text in v.statustexts)
    fly(v, 10.0)
    assert v.state.battery_pct < 15.0, "no battery swap in the water"
    on_deck = airborne("arducopter", alt=5.0, flight_time_min=1.0, battery_swap_s=5.0)
    fly(on_deck, 70.0)  # lands where it took off
    fly(on_deck, 10.0)
    assert on_deck.state.battery_pct == 100.0 and not any("not on the deck" in t for _, t in on_deck.statustexts)
