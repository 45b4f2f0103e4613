"""The reserve guard (app/reserve_guard.py): RTL at the point of no return, once a flight, never over a pilot."""

from __future__ import annotations

import math
from typing import Any

from rendezvous.app.checkpoint import CheckPoint, boat_state, uav_state_for_safety
from rendezvous.app.reserve_guard import ReserveGuard
from rendezvous.core import safety
from tests.app.test_checkpoint import FakeVehicle, runtime  # noqa: F401 - the runtime fixture

LEAD_S = 10.0
NORTH_2KM = 15.30 + math.degrees(2000.0 / safety.EARTH_R)  # the boat is at 15.30 N, 61.40 W, 3 m/s north


def _guard(rt: Any, remaining_s: float, mode: str = "GUIDED") -> tuple[ReserveGuard, FakeVehicle]:
    v = FakeVehicle(remaining_s=remaining_s)
    v.st = {**v.st, "mode": mode, "position": {"lat": NORTH_2KM, "lon": -61.40, "alt_m": 30.0}}
    return ReserveGuard(rt, CheckPoint(rt, v), LEAD_S), v


def _due_s(g: ReserveGuard, v: FakeVehicle, rt: Any) -> float:
    """Flight left at which the guard must act: the way home, the reserve and the lead."""
    boat = boat_state(rt.view.boat)
    assert boat is not None
    home = safety.home_time_s(uav_state_for_safety(v.st), boat, g.checkpoint.limits)
    return home + g.checkpoint.limits.reserve_s + LEAD_S


def _logged(rt: Any, type_: str) -> list[dict[str, Any]]:
    rt.drain()
    return [e.payload for e in rt.store.query(types=[type_])]


def test_the_guard_sends_the_uav_home_at_the_point_of_no_return_once_a_flight(runtime: Any) -> None:  # noqa: F811
    g, v = _guard(runtime, 2400.0)
    due = _due_s(g, v, runtime)
    assert g.step() is None and v.sent == []  # plenty left
    v.st = {**v.st, "remaining_flight_s": due + 1.0}
    assert g.step() is None
    v.st = {**v.st, "remaining_flight_s": due - 1.0}
    out = g.step()
    assert out is not None and out["accepted"] and v.sent == [("rtl", {}, "safety")]
    said = _logged(runtime, "operator_action")[-1]
    assert said["action"] == "safety_return" and said["role"] == "system"
    assert said["detail"]["left_s"] == round(due - 1.0, 1) and "reserve is 120 s" in said["detail"]["reason"]
    assert [(r["kind"], r["origin"], r["stage"]) for r in _logged(runtime, "uav_command")] == [
        ("rtl", "safety", "checked")
    ]
    # An operator who stops the return keeps the UAV: the guard does not fight them in the same flight.
    v.st = {**v.st, "mode": "BRAKE", "remaining_flight_s": due - 30.0}
    assert g.step() is None and len(v.sent) == 1
    # A new flight is guarded again.
    v.st = {**v.st, "airborne": False}
    assert g.step() is None
    v.st = {**v.st, "airborne": True}
    assert g.step() is not None and len(v.sent) == 2


def test_the_guard_leaves_a_returning_uav_and_a_pilot_alone(runtime: Any) -> None:  # noqa: F811
    g, v = _guard(runtime, 100.0, mode="RTL")
    assert g.step() is None
    v.st = {**v.st, "mode": "LOITER"}
    runtime.view.autonomy_suspended = {"from": "GUIDED", "to": "LOITER"}  # a pilot took over: in command
    assert g.step() is None and v.sent == []
    runtime.view.autonomy_suspended = None
    assert g.step() is not None and v.sent == [("rtl", {}, "safety")]


def test_the_guard_may_only_send_the_uav_home(runtime: Any) -> None:  # noqa: F811
    cp = CheckPoint(runtime, FakeVehicle())
    out = cp.submit("safety", "goto", {"lat": 15.301, "lon": -61.40}, "system")
    assert not out.accepted and "only send rtl" in (out.reason or "")
    assert cp.submit("safety", "rtl", {}, "system").accepted


class _NoAck(FakeVehicle):
    """A vehicle whose RTL gets no ACK the first `misses` times."""

    def __init__(self, misses: int, **kw: Any) -> None:
        super().__init__(**kw)
        self.misses = misses

    def execute(
        self, kind: str, params: dict[str, Any], *, origin: str = "operator", command_id: str | None = None
    ) -> Any:
        if kind == "rtl" and self.misses > 0:
            self.misses -= 1
            self.sent.append((kind, params, origin))
            return type("R", (), {"ok": False, "stage": "timeout", "reason": "no COMMAND_ACK"})()
        return super().execute(kind, params, origin=origin, command_id=command_id)


def test_an_rtl_that_did_not_go_through_is_tried_again_and_announced_once(runtime: Any) -> None:  # noqa: F811
    v = _NoAck(2, remaining_s=100.0)
    v.st = {**v.st, "mode": "GUIDED"}
    g = ReserveGuard(runtime, CheckPoint(runtime, v), LEAD_S)
    assert [g.step()["accepted"] for _ in range(3)] == [False, False, True]  # type: ignore[index]
    assert g.step() is None and len(v.sent) == 3
    assert [a["action"] for a in _logged(runtime, "operator_action")] == ["safety_return"]
