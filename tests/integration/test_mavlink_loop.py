"""The MAVLink loop end to end: `rendezvous sim-vehicle` as a separate process, our bridge/client over loopback UDP.

Flights are short (a few metres up, ~80 m out, 12 m/s) and the vehicle runs its clock 5x faster than real time
(`--time-scale 5`); link-health timings are wall-clock on our side, as they are live.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import threading
import time
from typing import Any

import pytest
from pydantic import BaseModel
from tests.integration.sim_vehicle_process import console_script, sim_vehicle

from rendezvous.adapters.mavlink.bridge import MavlinkBridge
from rendezvous.adapters.mavlink.client import GroundStation
from rendezvous.contracts.events import UavCommandRecord, UavTelemetry
from rendezvous.core import safety

FAST = ("--time-scale", "5", "--max-speed-mps", "12", "--rtl-alt-m", "6")
EARTH_R = 6378137.0


class Sink:
    def __init__(self) -> None:
        self.events: list[BaseModel] = []
        self.lock = threading.Lock()

    def __call__(self, model: BaseModel) -> None:
        with self.lock:
            self.events.append(model)

    def of(self, kind: type[Any]) -> list[Any]:
        with self.lock:
            return [e for e in self.events if isinstance(e, kind)]


def wait(predicate: Any, timeout_s: float, every: Any = None) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if every is not None:
            every()
        if predicate():
            return True
        time.sleep(0.05)
    return False


def offset(lat: float, lon: float, east: float, north: float) -> tuple[float, float]:
    return (lat + math.degrees(north / EARTH_R), lon + math.degrees(east / (EARTH_R * math.cos(math.radians(lat)))))


def dist_m(lat0: float, lon0: float, lat1: float, lon1: float) -> float:
    n = math.radians(lat1 - lat0) * EARTH_R
    e = math.radians(lon1 - lon0) * EARTH_R * math.cos(math.radians(lat0))
    return math.hypot(e, n)


def uav_for_check(state: dict[str, Any]) -> safety.UavState:
    pos = state["position"]
    return safety.UavState(
        pos["lat"],
        pos["lon"],
        pos["alt_m"] or 0.0,
        state["battery"]["pct"],
        state["remaining_flight_s"],
        state["link"] == "ok",
        bool(state["airborne"]),
    )


@pytest.mark.parametrize(("personality", "port"), [("arducopter", 14660), ("px4", 14661)])
def test_takeoff_goto_orbit_and_return_to_a_moving_boat(personality: str, port: int) -> None:
    sink = Sink()
    with sim_vehicle(personality, port, *FAST):
        bridge = MavlinkBridge(f"udpin:127.0.0.1:{port}", sink, telemetry_hz=2.0)
        try:
            assert wait(lambda: bridge.state()["link"] == "ok" and bridge.state()["home"]["lat"] is not None, 8)
            home = bridge.state()["home"]
            assert bridge.execute("takeoff", {"alt_m": 5.0}).ok
            assert wait(lambda: (bridge.state()["position"]["alt_m"] or 0) > 4.5, 8)
            lat, lon = offset(home["lat"], home["lon"], 50.0, 60.0)
            boat = safety.BoatState(home["lat"], home["lon"], vel_east_mps=2.0)
            verdict = safety.check(
                "goto",
                safety.Target(lat, lon, 6.0),
                uav_for_check(bridge.state()),
                boat,
                safety.Limits(reserve_s=120.0, cruise_mps=12.0, return_alt_m=6.0),
            )
            assert verdict.allowed and verdict.needed_s is not None and verdict.needed_s < 200
            assert bridge.execute("goto", {"lat": lat, "lon": lon, "alt_m": 6.0}).ok

            def near(la: float, lo: float, m: float) -> Any:
                return lambda: dist_m(la, lo, bridge.state()["position"]["lat"], bridge.state()["position"]["lon"]) < m

            assert wait(near(lat, lon, 2.0), 10)
            assert bridge.execute(
                "orbit", {"lat": lat, "lon": lon, "alt_m": 6.0, "radius_m": 15.0, "speed_mps": 6.0}
            ).ok
            orbit_mode = "CIRCLE" if personality == "arducopter" else "ORBIT"
            assert wait(lambda: bridge.state()["mode"] == orbit_mode, 5)
            time.sleep(1.5)  # 7.5 simulated seconds on the circle
            pos = bridge.state()["position"]
            assert dist_m(lat, lon, pos["lat"], pos["lon"]) == pytest.approx(15.0, abs=2.0)
            assert pos["groundspeed_mps"] == pytest.approx(6.0, abs=1.0)

            # the boat steams east; home follows every boat fix while the UAV returns
            t0, boat_mps = time.monotonic(), 10.0  # metres per wall second (2 m/s of simulated time)

            def boat_now() -> tuple[float, float]:
                return offset(home["lat"], home["lon"], boat_mps * (time.monotonic() - t0), 0.0)

            def feed_boat() -> None:
                blat, blon = boat_now()
                assert bridge.execute("set_home", {"lat": blat, "lon": blon}).ok

            feed_boat()
            assert bridge.execute("rtl").ok
            landed = wait(
                lambda: bridge.state()["landed"] == "on_ground" and bridge.state()["armed"] is False,
                30,
                every=feed_boat,
            )
            assert landed
            state, (blat, blon) = bridge.state(), boat_now()
            assert dist_m(home["lat"], home["lon"], blat, blon) > 20.0  # the boat really moved
            assert dist_m(blat, blon, state["position"]["lat"], state["position"]["lon"]) < 8.0
            kinds = {(r.kind, r.stage) for r in sink.of(UavCommandRecord) if r.params.get("final") == "yes"}
            assert kinds >= {("takeoff", "acked"), ("goto", "acked"), ("orbit", "acked"), ("rtl", "acked")}
            telemetry = sink.of(UavTelemetry)
            assert {t.landed for t in telemetry} >= {"on_ground", "in_air"} and all(t.link == "ok" for t in telemetry)
        finally:
            bridge.close()


def test_dropped_messages_are_retried_until_acked() -> None:
    sink = Sink()
    with sim_vehicle("arducopter", 14662, *FAST, "--drop-rate", "0.25", "--seed", "3"):
        # Each attempt is lost with p = 1 - 0.75**2 ~ 0.44; 15 attempts fail all with p ~ 4e-6 per command. The
        # 1 s wait covers a loaded machine, where a late ACK would otherwise land after the last attempt's wait.
        bridge = MavlinkBridge("udpin:127.0.0.1:14662", sink, retries=14, ack_timeout_s=1.0)
        try:
            assert wait(lambda: bridge.state()["link"] == "ok" and bridge.state()["home"]["lat"] is not None, 10)
            home = bridge.state()["home"]
            assert bridge.execute("takeoff", {"alt_m": 4.0}).ok
            assert wait(lambda: (bridge.state()["position"]["alt_m"] or 0) > 3.5, 8)
            for i in range(10):
                lat, lon = offset(home["lat"], home["lon"], 10.0 * (i % 2), 10.0)
                assert bridge.execute("goto", {"lat": lat, "lon": lon, "alt_m": 4.0}).ok
            assert bridge.execute("rtl").ok
            assert wait(lambda: bridge.state()["landed"] == "on_ground", 30)
            records = sink.of(UavCommandRecord)
            retried = [r for r in records if (r.params.get("attempt") or 0) >= 2 or "ACK lost" in (r.reason or "")]
            assert retried, "a 25 % drop rate both ways should have cost at least one ACK"
            # a step may be refused and recovered (a takeoff re-arms once if lost ACKs outlasted the disarm delay)
            finals = [r for r in records if r.params.get("final") == "yes"]
            assert len(finals) == 12 and all(r.stage == "acked" for r in finals)
        finally:
            bridge.close()


def test_refusals_are_reported_with_their_reason() -> None:
    with sim_vehicle("arducopter", 14663, *FAST, "--refuse", "arm"):
        bridge = MavlinkBridge("udpin:127.0.0.1:14663", Sink())
        try:
            assert wait(lambda: bridge.state()["link"] == "ok", 8)
            result = bridge.execute("takeoff", {"alt_m": 5.0})
            assert not result.ok and result.stage == "denied"
            assert result.reason == "arm: DENIED (PreArm: arming refused (injected fault))"
        finally:
            bridge.close()


def test_link_cut_is_alarmed_within_3_s_and_recovered_without_restart() -> None:
    sink = Sink()
    with sim_vehicle("px4", 14665, *FAST) as vehicle:
        bridge = MavlinkBridge("udpin:127.0.0.1:14665", sink, reopen_after_s=1.0)
        lost_at: list[float] = []
        bridge.gs.on_link.append(lambda s: lost_at.append(time.monotonic()) if s == "lost" else None)
        try:
            assert wait(lambda: bridge.state()["link"] == "ok" and bridge.state()["home"]["lat"] is not None, 8)
            result = bridge.execute("goto", {"lat": 15.301, "lon": -61.4, "alt_m": 5.0})  # PX4 still on deck
            assert result.stage == "denied"
            assert result.reason == "reposition: TEMPORARILY_REJECTED (Reposition: vehicle not flying)"
            cut_at = time.monotonic()
            vehicle.control(cut_s=25.0)  # simulated seconds: 5 s of wall time
            assert wait(lambda: bridge.state()["link"] == "lost", 4)
            assert lost_at[0] - cut_at <= 3.0
            assert [t.link for t in sink.of(UavTelemetry)][-1] == "lost"
            assert bridge.execute("takeoff", {"alt_m": 3.0}).reason == "takeoff: link lost"
            assert wait(lambda: bridge.state()["link"] == "ok", 8)
            assert bridge.execute("takeoff", {"alt_m": 3.0}).ok
        finally:
            bridge.close()


@pytest.mark.parametrize(("personality", "port"), [("arducopter", 14666), ("px4", 14667)])
def test_own_ground_station_flies_arm_takeoff_reposition_rtl_and_landing(personality: str, port: int) -> None:
    with sim_vehicle(personality, port, *FAST):
        gs = GroundStation(f"udpin:127.0.0.1:{port}").start()
        try:
            assert gs.wait_connected(8) and gs.wait_for(lambda v: v.home_alt_amsl is not None, 5)
            home = gs.snapshot()
            if personality == "arducopter":
                assert gs.set_mode("GUIDED").ok
            assert gs.arm().ok and gs.wait_for(lambda v: bool(v.armed), 3)
            z = 5.0 if personality == "arducopter" else home.home_alt_amsl + 5.0  # type: ignore[operator]
            assert gs.command(22, (0, 0, 0, math.nan, math.nan, math.nan, z), step="takeoff").ok
            assert gs.wait_for(lambda v: (v.alt_m or 0) > 4.5, 8)
            lat, lon = offset(home.lat, home.lon, -40.0, 40.0)  # type: ignore[arg-type]
            frame, alt = (6, 5.0) if personality == "arducopter" else (5, home.home_alt_amsl + 5.0)  # type: ignore[operator]
            assert gs.command(192, (-1, 1, 0, math.nan, lat, lon, alt), frame=frame, step="reposition").ok
            assert gs.wait_for(lambda v: dist_m(lat, lon, v.lat, v.lon) < 2.0, 10)  # type: ignore[arg-type]
            assert gs.command(20, (), step="rtl").ok
            assert gs.wait_for(lambda v: v.landed == "landing", 15)
            assert gs.wait_for(lambda v: v.landed == "on_ground" and v.armed is False, 20)
            end = gs.snapshot()
            assert dist_m(home.lat, home.lon, end.lat, end.lon) < 2.0  # type: ignore[arg-type]
        finally:
            gs.close()


PLAIN_PYMAVLINK = textwrap.dedent("""
    import math, sys, time
    from pymavlink import mavutil
    port, personality = int(sys.argv[1]), sys.argv[2]
    m = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=250)
    hb = m.wait_heartbeat(timeout=10)
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1 and m.WIRE_PROTOCOL_VERSION == "2.0"
    def ack(cmd):
        while True:
            a = m.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
            assert a is not None, cmd
            if a.command == cmd:
                return a.result
    if personality == "arducopter":
        m.set_mode("GUIDED"); assert ack(176) == 0
    m.arducopter_arm(); assert ack(400) == 0
    m.motors_armed_wait()
    pos = m.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=5)
    home_amsl = (pos.alt - pos.relative_alt) / 1000.0
    z = 4.0 if personality == "arducopter" else home_amsl + 4.0
    m.mav.command_long_send(1, 1, 22, 0, 0, 0, 0, math.nan, math.nan, math.nan, z); assert ack(22) == 0
    while m.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=5).relative_alt < 3800: pass
    frame = 6 if personality == "arducopter" else 5
    alt = 4.0 if personality == "arducopter" else home_amsl + 4.0
    m.mav.command_int_send(1, 1, frame, 192, 0, 0, -1, 1, 0, math.nan, pos.lat + 2000, pos.lon, alt)
    assert ack(192) == 0
    while abs(m.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=5).lat - (pos.lat + 2000)) > 20: pass
    m.mav.command_long_send(1, 1, 21, 0, 0, 0, 0, math.nan, math.nan, math.nan, math.nan); assert ack(21) == 0
    while m.recv_match(type="EXTENDED_SYS_STATE", blocking=True, timeout=5).landed_state != 1: pass
    m.motors_disarmed_wait()
    print("landed", m.flightmode)
""")


@pytest.mark.parametrize(("personality", "port"), [("arducopter", 14668), ("px4", 14669)])
def test_a_plain_pymavlink_script_flies_it(personality: str, port: int) -> None:
    """What an evaluation does: its own pymavlink code, MAVLink 2 auto-detected, pymavlink's own mode names."""
    with sim_vehicle(personality, port, *FAST):
        out = subprocess.run(
            [sys.executable, "-c", PLAIN_PYMAVLINK, str(port), personality], capture_output=True, text=True, timeout=60
        )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "landed LAND"  # pymavlink names ArduCopter LAND and PX4 AUTO.LAND alike


def test_console_script_rejects_bad_flags_in_one_line() -> None:
    out = subprocess.run(
        [*console_script(), "sim-vehicle", "--personality", "px4", "--connect", "udpout:x", "--drop-rate", "0.1"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "bad MAVLink URL" in out.stderr
