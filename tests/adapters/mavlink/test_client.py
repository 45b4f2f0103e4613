"""The ground-station client against the simulated vehicle on a thread, over loopback UDP (ports 14620-14639)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import pytest
from tests.adapters.mavlink.inproc import on_loop, vehicle_thread

from rendezvous.adapters.mavlink.client import GroundStation
from rendezvous.sim import vehicle_commands
from rendezvous.sim.vehicle import SimVehicle


def connect(port: int, **kw: object) -> GroundStation:
    gs = GroundStation(f"udpin:127.0.0.1:{port}", **kw).start()  # type: ignore[arg-type]
    assert gs.wait_connected(5.0)
    return gs


def test_detects_autopilot_and_sets_message_intervals() -> None:
    with vehicle_thread(14620, "px4") as link:
        gs = connect(14620, rates_hz={33: 8.0, 147: 2.0})
        try:
            assert gs.view.autopilot == "px4" and gs.view.mode == "AUTO.LOITER" and gs.view.mav_type == 2
            assert gs.wait_for(lambda v: v.home_alt_amsl is not None and v.battery_pct is not None, 3.0)
            deadline = time.monotonic() + 3.0
            while time.monotonic() < deadline and (link.intervals[33] != 0.125 or link.intervals[147] != 0.5):
                time.sleep(0.05)
            assert link.intervals[33] == 0.125 and link.intervals[147] == 0.5
            v = gs.snapshot()
            assert v.battery_pct == 100.0 and v.home_alt_amsl == pytest.approx(2.0)
            assert v.remaining_flight_s == pytest.approx(900.0, abs=1.0)
        finally:
            gs.close()


def test_a_dropped_ack_is_retried_and_reported() -> None:
    with vehicle_thread(14621, "arducopter") as link:
        gs = connect(14621, rates_hz={}, ack_timeout_s=0.5)
        try:
            time.sleep(0.5)  # let the connection-time requests finish
            link.post(lambda lk: lk.faults.drop_next.update({77: 1}))  # the next COMMAND_ACK is lost
            on_loop(link)
            r = gs.command(511, (33.0, 200000.0), step="interval")  # no state to confirm it: must retry
            assert r.ok and r.attempts == 2
            assert [(e.stage, e.attempt) for e in r.steps] == [("sent", 1), ("sent", 2), ("acked", 2)]
        finally:
            gs.close()


def test_lost_ack_settled_by_the_vehicle_state() -> None:
    with vehicle_thread(14622, "arducopter") as link:
        gs = connect(14622, rates_hz={}, ack_timeout_s=1.5)
        try:
            time.sleep(0.5)
            link.post(lambda lk: lk.faults.drop_next.update({77: 1}))
            on_loop(link)
            r = gs.set_mode("GUIDED")
            assert r.ok and r.attempts == 1 and r.reason == "ACK lost; vehicle state confirms it"
        finally:
            gs.close()


def test_refusals_carry_the_autopilot_reason() -> None:
    with vehicle_thread(14623, "arducopter") as link:
        gs = connect(14623, rates_hz={})
        try:
            assert gs.takeoff(5.0).ok
            assert gs.wait_for(lambda v: (v.alt_m or 0) > 4.9, 6.0)
            assert gs.set_mode("LOITER").ok
            r = gs.command(192, (-1, 0, 0, math.nan, 15.301, -61.4, 5.0), frame=6, step="reposition")
            assert not r.ok and r.stage == "denied" and r.result == 2
            assert r.reason == "reposition: DENIED (Reposition: mode is LOITER, needs GUIDED)"
            link.post(lambda lk: setattr(lk.vehicle.config, "refuse", frozenset({"orbit"})))
            on_loop(link)
            r2 = gs.command(34, (20, 3, 0, 0, 15.301, -61.4, 7.0), frame=5, step="orbit")
            assert r2.stage == "failed" and r2.result == 3  # ArduCopter has no DO_ORBIT
            r3 = gs.command(31010, (), step="unknown")
            assert r3.stage == "failed" and "UNSUPPORTED" in (r3.reason or "")
        finally:
            gs.close()


def test_link_cut_is_alarmed_within_3_s_and_recovers_without_restart() -> None:
    with vehicle_thread(14624, "px4") as link:
        gs = connect(14624, rates_hz={}, reopen_after_s=1.0, ack_timeout_s=0.5, retries=1)
        changes: list[tuple[str, float]] = []
        gs.on_link.append(lambda state: changes.append((state, time.monotonic())))
        try:
            link.post(lambda lk: setattr(lk.faults, "cut", True))
            on_loop(link)
            cut_at = time.monotonic()
            assert gs.wait_for(lambda v: gs.link == "lost", 4.0)
            lost_at = changes[0][1]
            assert changes[0][0] == "lost" and lost_at - cut_at <= 3.0
            refused = gs.arm()  # nothing answers while the link is cut
            assert refused.stage == "timeout" and refused.reason == "arm: no COMMAND_ACK after 2 attempts"
            link.post(lambda lk: setattr(lk.faults, "cut", False))
            assert gs.wait_for(lambda v: gs.link == "ok", 5.0)
            assert gs.arm().ok and gs.wait_for(lambda v: bool(v.armed), 3.0)
        finally:
            gs.close()


def test_set_mode_message_is_applied_and_acked_like_ardupilot() -> None:
    with vehicle_thread(14625, "arducopter"):
        gs = connect(14625, rates_hz={})
        acks: list[int] = []
        gs.on_message.append(lambda m: acks.append(m.command) if m.get_type() == "COMMAND_ACK" else None)
        try:
            gs.send(lambda mav: mav.set_mode_send(1, 1, 4))  # legacy SET_MODE message: base mode custom, GUIDED
            assert gs.wait_for(lambda v: v.mode == "GUIDED", 3.0)
            assert 11 in acks
        finally:
            gs.close()


def test_latency_both_ways_still_gets_acks() -> None:
    from rendezvous.sim.vehicle_link import Faults

    with vehicle_thread(14626, "px4", faults=Faults(delay_s=0.3)) as link:
        gs = connect(14626, rates_hz={}, ack_timeout_s=1.0)
        try:
            sent = time.monotonic()
            r = gs.command(511, (33.0, 100000.0), step="interval")
            assert r.ok and r.attempts == 1 and time.monotonic() - sent >= 0.5  # 0.3 s out + 0.3 s back
            assert link.intervals[33] == 0.1
        finally:
            gs.close()


def _before_takeoff(monkeypatch: pytest.MonkeyPatch, act: Callable[[SimVehicle, int], None]) -> list[bool]:
    """Run act(vehicle, k) as the k-th NAV_TAKEOFF (0, 1, ...) reaches the vehicle, before it is handled; returns
    the list of whether the vehicle was armed then, one entry per NAV_TAKEOFF."""
    original = vehicle_commands.HANDLERS[22]
    armed: list[bool] = []

    def handler(v: SimVehicle, c: vehicle_commands.Command) -> vehicle_commands.Result:
        act(v, len(armed))
        armed.append(v.state.armed)
        return original(v, c)

    monkeypatch.setitem(vehicle_commands.HANDLERS, 22, handler)
    return armed


def test_takeoff_rearms_once_when_the_vehicle_disarmed_after_arming(monkeypatch: pytest.MonkeyPatch) -> None:
    """Lost ACKs can outlast the autopilot's on-deck disarm delay: the takeoff arms again and retries once."""

    def disarm_first(v: SimVehicle, k: int) -> None:
        if k == 0:
            v.disarm("Disarming: auto disarm")  # the disarm delay ran out before this NAV_TAKEOFF arrived

    calls = _before_takeoff(monkeypatch, disarm_first)
    with vehicle_thread(14627, "arducopter"):
        gs = connect(14627, rates_hz={})
        try:
            r = gs.takeoff(5.0)
            assert r.ok and calls == [False, True]
            stages = [(e.step, e.stage) for e in r.steps if e.stage != "sent"]
            assert stages == [
                ("mode GUIDED", "acked"),
                ("arm", "acked"),
                ("takeoff", "denied"),
                ("arm", "acked"),
                ("takeoff", "acked"),
            ]
            assert gs.wait_for(lambda v: (v.alt_m or 0) > 4.0, 6.0)
        finally:
            gs.close()


def test_takeoff_does_not_rearm_twice(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = _before_takeoff(monkeypatch, lambda v, k: v.disarm("Disarming: auto disarm"))
    with vehicle_thread(14628, "arducopter"):
        gs = connect(14628, rates_hz={})
        try:
            r = gs.takeoff(5.0)
            assert not r.ok and r.stage == "denied" and len(calls) == 2
            assert (r.reason or "").startswith("takeoff: TEMPORARILY_REJECTED")
        finally:
            gs.close()


def test_takeoff_does_not_rearm_after_a_takeover(monkeypatch: pytest.MonkeyPatch) -> None:
    """The pilot switched to LOITER and disarmed between arm and takeoff: the refusal stands, nothing re-arms."""

    def taken_over(v: SimVehicle, k: int) -> None:
        v.state.custom_mode = v.mode_number("LOITER")
        v.set_nav_for_mode()
        v.disarm("Disarmed by pilot")

    calls = _before_takeoff(monkeypatch, taken_over)
    with vehicle_thread(14629, "arducopter"):
        gs = connect(14629, rates_hz={})
        try:
            r = gs.takeoff(5.0)
            assert not r.ok and len(calls) == 1
            time.sleep(1.0)
            assert gs.snapshot().armed is False and gs.snapshot().mode == "LOITER"
        finally:
            gs.close()


def test_a_late_heartbeat_of_a_mode_we_asked_for_is_not_a_takeover() -> None:
    """Found in the demo: an orbit's switch to CIRCLE was acked, the next go-to set its expectations to GUIDED before
    the CIRCLE heartbeat came, and that heartbeat suspended autonomy as a pilot's takeover."""
    with vehicle_thread(14651, "arducopter"):
        gs = connect(14651, rates_hz={})
        changes: list[tuple[str | None, str, bool]] = []
        gs.on_mode_change.append(lambda old, new, commanded: changes.append((old, new, commanded)))
        try:
            assert gs.set_mode("GUIDED").ok and gs.wait_for(lambda v: v.mode == "GUIDED", 3.0)
            gs.commanded_modes["CIRCLE"] = time.monotonic()  # asked for; its heartbeat not seen yet
            gs.expected_modes = {"GUIDED"}  # the next go-to's expectations
            assert gs.other_mode_in_flight("GUIDED"), "a go-to now must set GUIDED again, whatever the cache says"
            gs.send(lambda mav: mav.set_mode_send(1, 1, 7))  # the vehicle switches to CIRCLE
            assert gs.wait_for(lambda v: v.mode == "CIRCLE", 3.0)
            gs.send(lambda mav: mav.set_mode_send(1, 1, 5))  # LOITER, which nobody asked for
            assert gs.wait_for(lambda v: v.mode == "LOITER", 3.0)
            assert [c for c in changes if c[1] in ("CIRCLE", "LOITER")] == [
                ("GUIDED", "CIRCLE", True),
                ("CIRCLE", "LOITER", False),
            ]
        finally:
            gs.close()
