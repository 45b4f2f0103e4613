"""The single check point: who may ask, link, safety limits; every outcome logged."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from rendezvous.app.checkpoint import CheckPoint
from rendezvous.app.clock import ManualClock
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.runtime import Runtime
from tests.app.server_fixtures import NOW, make_settings

BOAT = {"t": NOW, "lat": 15.30, "lon": -61.40, "heading_deg": 0.0, "cog_deg": 0.0, "sog_mps": 3.0}


class FakeVehicle:
    """A vehicle that records what reaches it and answers ok."""

    def __init__(self, airborne: bool = True, link: str = "ok", remaining_s: float = 600.0) -> None:
        self.sent: list[tuple[str, dict[str, Any], str]] = []
        self.st = {
            "link": link,
            "airborne": airborne,
            "remaining_flight_s": remaining_s,
            "battery": {"pct": 60.0},
            "position": {"lat": 15.30, "lon": -61.40, "alt_m": 30.0 if airborne else 0.0},
        }

    def execute(
        self, kind: str, params: dict[str, Any], *, origin: str = "operator", command_id: str | None = None
    ) -> Any:
        self.sent.append((kind, params, origin))
        if kind == "takeoff":  # the real vehicle reports airborne shortly after it starts climbing
            self.st = {**self.st, "airborne": True}
        return type("R", (), {"ok": True, "stage": "acked", "reason": None})()

    def state(self) -> dict[str, Any]:
        return self.st


@pytest.fixture
def runtime(tmp_path: Path) -> Any:
    rt = Runtime(make_settings(tmp_path), [], clock=ManualClock(NOW), encounter="cp", ticks=False)
    rt.start()
    rt.view.apply(StoredEvent(1, "boat_fix", NOW, BOAT, "cp"))
    yield rt
    rt.stop()


def _records(rt: Any) -> list[dict[str, Any]]:
    rt.drain()
    return [e.payload for e in rt.store.query(types=["uav_command"])]


def test_operator_goto_nearby_reaches_the_vehicle(runtime: Any) -> None:
    v = FakeVehicle()
    out = CheckPoint(runtime, v).submit("operator", "goto", {"lat": 15.303, "lon": -61.40, "alt_m": 30.0}, "operator")
    assert out.accepted and v.sent == [("goto", {"lat": 15.303, "lon": -61.40, "alt_m": 30.0}, "operator")]
    assert [r["stage"] for r in _records(runtime)] == ["checked"]


def test_goto_beyond_the_battery_is_refused_with_reason(runtime: Any) -> None:
    v = FakeVehicle(remaining_s=300.0)
    out = CheckPoint(runtime, v).submit("operator", "goto", {"lat": 15.33, "lon": -61.40, "alt_m": 30.0}, "operator")
    assert not out.accepted and out.stage == "refused" and "reserve" in (out.reason or "")
    assert v.sent == []
    rec = _records(runtime)
    assert rec[-1]["stage"] == "refused" and "reserve" in rec[-1]["reason"]


def test_non_operator_and_unapproved_origins_never_reach_the_vehicle(runtime: Any) -> None:
    v = FakeVehicle()
    cp = CheckPoint(runtime, v)
    for origin, role in (
        ("operator", "observer"),
        ("operator", "science"),
        ("proposal", "observer"),
        ("bogus", "operator"),
    ):
        assert not cp.submit(origin, "rtl", {}, role).accepted
    assert v.sent == []


def test_autonomy_needs_the_decision_kind_in_autonomous_mode(runtime: Any) -> None:
    v = FakeVehicle(airborne=False)
    cp = CheckPoint(runtime, v)
    out = cp.submit("autonomy", "takeoff", {}, "system")
    assert not out.accepted and "not autonomous" in (out.reason or "")
    runtime.view.modes["takeoff"] = "autonomous"
    assert cp.submit("autonomy", "takeoff", {}, "system").accepted
    assert v.sent[-1][0] == "takeoff" and v.sent[-1][1]["alt_m"] == runtime.settings.safety.takeoff_alt_m
    runtime.view.autonomy_suspended = {"to": "LOITER"}
    out = cp.submit("autonomy", "takeoff", {}, "system")
    assert not out.accepted and "autonomy suspended" in (out.reason or "")
    assert cp.submit("autonomy", "stop", {}, "system").accepted, "stop is always allowed"


def test_no_vehicle_or_lost_link_refuses(runtime: Any) -> None:
    assert "no UAV connected" in (CheckPoint(runtime, None).submit("operator", "rtl", {}, "operator").reason or "")
    lost = FakeVehicle(link="lost")
    out = CheckPoint(runtime, lost).submit("operator", "goto", {"lat": 15.3, "lon": -61.4}, "operator")
    assert not out.accepted and "link" in (out.reason or "") and lost.sent == []


def test_rtl_always_allowed_even_on_low_battery(runtime: Any) -> None:
    v = FakeVehicle(remaining_s=5.0)
    assert CheckPoint(runtime, v).submit("operator", "rtl", {}, "operator").accepted
